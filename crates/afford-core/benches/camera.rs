//! One 192 x 256 camera frame of a 240 x 160-cell terrain (0.1 m cells, relief, grass patches,
//! 30 logs and trees), on one thread and on all cores.
//!
//! `cargo bench -p afford-core --bench camera`

use std::hint::black_box;

use afford_core::camera::testing::bench_terrain;
use afford_core::camera::{Camera, CameraConfig};
use criterion::{criterion_main, Criterion};

fn camera(c: &mut Criterion) {
    let terrain = bench_terrain(true);
    let camera = Camera::new(CameraConfig::default()).expect("default config");
    let pose = [1.0, 8.0, terrain.surface_height_at(1.0, 8.0) + 0.2, 0.1, 0.0, 0.0];
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("camera_render_192x256");
    for threads in [1, cores] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
        group.bench_function(format!("{threads}_threads"), |b| {
            pool.install(|| b.iter(|| camera.render(black_box(&terrain), black_box(pose), 0).expect("render")))
        });
    }
    group.finish();
}

mod group {
    // Inside a private module the generated `benches` function needs no documentation.
    criterion::criterion_group!(benches, super::camera);
}
criterion_main!(group::benches);
