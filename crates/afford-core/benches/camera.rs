//! One 192 x 256 camera frame of a 240 x 160-cell terrain (0.1 m cells, relief, grass patches,
//! 30 logs and trees), on one thread and on all cores.
//!
//! `cargo bench -p afford-core --bench camera`

use std::hint::black_box;

use afford_core::camera::{Camera, CameraConfig};
use afford_core::terrain::{Obstacle, ObstacleKind, SurfaceClass, Terrain};
use criterion::{criterion_main, Criterion};

/// The benchmark terrain: deterministic, no random-number crate needed.
pub fn bench_terrain() -> Terrain {
    let (nx, ny, cell) = (241, 161, 0.1);
    let heights_m = (0..nx * ny)
        .map(|k| {
            let (x, y) = ((k % nx) as f64 * cell, (k / nx) as f64 * cell);
            (0.25 * (0.7 * x).sin() * (0.9 * y + 1.0).cos() + 0.05 * (3.1 * x + 2.3 * y).sin()) as f32
        })
        .collect();
    let surface = (0..(nx - 1) * (ny - 1))
        .map(|k| {
            let (ix, iy) = (k % (nx - 1), k / (nx - 1));
            match ((ix / 30) + 2 * (iy / 40)) % 4 {
                1 => SurfaceClass::TallGrass,
                3 => SurfaceClass::DenseGrass,
                _ => SurfaceClass::Ground,
            }
        })
        .collect();
    let obstacles = (0..30)
        .map(|k| {
            let f = k as f64;
            Obstacle {
                kind: if k % 3 == 0 { ObstacleKind::Log } else { ObstacleKind::Tree },
                x_m: 3.0 + (f * 7.3) % 18.0,
                y_m: 1.0 + (f * 5.1) % 14.0,
                yaw_rad: f * 0.7,
                radius_m: 0.1 + 0.02 * (k % 5) as f64,
                length_m: if k % 3 == 0 { 2.0 } else { 3.0 },
            }
        })
        .collect();
    Terrain { origin_m: [0.0, 0.0], cell_m: cell, nx, ny, heights_m, surface, obstacles, texture_seed: 7 }
}

fn camera(c: &mut Criterion) {
    let terrain = bench_terrain();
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
