//! Renders the `camera` bench's frame N times on T threads and prints the median and minimum
//! wall time: a plain loop to profile (`perf record`, `perf stat -e task-clock`) without
//! criterion's analysis in the samples. Variants, each removing one part of the scene to
//! price it: `bare` (no logs and trees), `ground` (bare, and no grass either), `flat` (ground,
//! and no relief either).
//!
//! `cargo run --release -p afford-core --example camera_rate -- N T [full|bare|ground|flat]`

use std::time::Instant;

use afford_core::camera::testing::bench_terrain;
use afford_core::camera::{Camera, CameraConfig};
use afford_core::terrain::SurfaceClass;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(Ok(50), |s| s.parse())?;
    let threads: usize = args.get(2).map_or(Ok(1), |s| s.parse())?;
    if n == 0 {
        return Err("N must be at least 1".into());
    }
    let variant = args.get(3).map_or("full", String::as_str);
    let mut terrain = bench_terrain(variant == "full");
    match variant {
        "full" | "bare" => {}
        "ground" | "flat" => {
            terrain.surface.fill(SurfaceClass::Ground);
            if variant == "flat" {
                terrain.heights_m.fill(0.0);
            }
        }
        other => return Err(format!("unknown variant {other:?}: full, bare, ground or flat").into()),
    }
    let camera = Camera::new(CameraConfig::default())?;
    let pose = [1.0, 8.0, terrain.surface_height_at(1.0, 8.0) + 0.2, 0.1, 0.0, 0.0];
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    let mut times = Vec::with_capacity(n);
    pool.install(|| -> Result<(), afford_core::CoreError> {
        for k in 0..n {
            let start = Instant::now();
            let frame = camera.render(&terrain, pose, k as u64)?;
            times.push(start.elapsed().as_secs_f64() * 1e3);
            std::hint::black_box(frame);
        }
        Ok(())
    })?;
    times.sort_by(f64::total_cmp);
    println!("{variant}: {n} frames on {threads} threads: median {:.2} ms, min {:.2} ms", times[n / 2], times[0]);
    Ok(())
}
