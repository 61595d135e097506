//! Scans the standard benchmark scene `N` times and prints the median time per scan.
//!
//! `cargo run --release -p afford-core --example scan_standard_scene -- 50 [reference|empty] [reuse]`

use afford_core::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(20);
    let mode = args.next().unwrap_or_default();
    let path = if mode == "reference" { ScanPath::Reference } else { ScanPath::Fast };
    let text = include_str!("../../../python/afford/data/standard_scene.json");
    // `empty` measures the per-image cost alone: ground plane, no objects.
    let scene = if mode == "empty" { Scene::default() } else { afford_core::scene::scene_from_json(text)? };
    let scanner = Scanner::new(ScannerConfig::default())?;
    let options = ScanOptions { path, ..ScanOptions::default() };
    // `reuse` scans into one image again and again (Scanner::scan_into), as a loop would.
    let reuse = std::env::args().any(|a| a == "reuse");
    let mut times = Vec::with_capacity(n);
    let mut image = scanner.scan(&scene, RobotPose::default(), &options)?;
    for _ in 0..n {
        let start = std::time::Instant::now();
        if reuse {
            scanner.scan_into(&scene, RobotPose::default(), &options, &mut image)?;
        } else {
            image = scanner.scan(&scene, RobotPose::default(), &options)?;
        }
        times.push(start.elapsed().as_secs_f64() * 1e3);
    }
    let hits = image.hit.iter().filter(|&&h| h).count();
    times.sort_by(f64::total_cmp);
    println!("{path:?}: median {:.3} ms over {n} scans ({hits} hit pixels)", times[n / 2]);
    Ok(())
}
