//! Traversability features of a 720 x 720 scan of the standard scene, on one thread and on
//! all cores.
//!
//! `cargo bench -p afford-core --bench features`

use std::hint::black_box;

use afford_core::features::traversability::traversability_features;
use afford_core::prelude::*;
use criterion::{criterion_main, Criterion};

fn standard_scan() -> RangeImage {
    let text = include_str!("../../../python/afford/data/standard_scene.json");
    let scene = afford_core::scene::scene_from_json(text).expect("standard scene parses");
    let scanner = Scanner::new(ScannerConfig::default()).expect("default config");
    scanner.scan(&scene, RobotPose::default(), &ScanOptions::default()).expect("scan")
}

fn features(c: &mut Criterion) {
    let image = standard_scan();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("traversability_features_720x720");
    for threads in [1, cores] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
        group.bench_function(format!("{threads}_threads"), |b| {
            pool.install(|| b.iter(|| traversability_features(black_box(&image), None).expect("features")))
        });
    }
    group.finish();
}

mod group {
    // Inside a private module the generated `benches` function needs no documentation.
    criterion::criterion_group!(benches, super::features);
}
criterion_main!(group::benches);
