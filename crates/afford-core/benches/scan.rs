//! Scanner speed on the standard benchmark scene: fast and reference paths, one thread and
//! all cores. `cargo bench -p afford-core --bench scan`

use afford_core::prelude::*;
use criterion::{criterion_main, Criterion};

fn standard_scene() -> Scene {
    let text = include_str!("../../../python/afford/data/standard_scene.json");
    afford_core::scene::scene_from_json(text).expect("the shipped standard scene parses")
}

fn bench_scan(c: &mut Criterion) {
    let scene = standard_scene();
    let scanner = Scanner::new(ScannerConfig::default()).expect("default scanner");
    let fast = ScanOptions::default();
    let reference = ScanOptions { path: ScanPath::Reference, ..ScanOptions::default() };
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    for threads in [1, cores] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        let mut group = c.benchmark_group(format!("scan_720x720/{threads}_threads"));
        group.bench_function("fast", |b| {
            b.iter(|| pool.install(|| scanner.scan(&scene, RobotPose::default(), &fast).expect("scan")))
        });
        // The kernel alone: the 5.2 MB image is reused, so no fresh pages are mapped and zeroed.
        let mut image = scanner.scan(&scene, RobotPose::default(), &fast).expect("scan");
        group.bench_function("fast_reused_image", |b| {
            b.iter(|| {
                pool.install(|| scanner.scan_into(&scene, RobotPose::default(), &fast, &mut image).expect("scan"))
            })
        });
        group.sample_size(10);
        group.bench_function("reference", |b| {
            b.iter(|| pool.install(|| scanner.scan(&scene, RobotPose::default(), &reference).expect("scan")))
        });
        group.finish();
    }
}

mod group {
    // Inside a private module the generated `benches` function needs no documentation.
    criterion::criterion_group!(benches, super::bench_scan);
}
criterion_main!(group::benches);
