//! VCCS supervoxels and mean shift speed (seed 001's perception, section III).
//! `cargo bench -p afford-core --bench supervoxels`
//!
//! The cloud is a synthetic tabletop frame: a 1.2 x 0.8 m table plane 1 m ahead, three box tops
//! above it, 2 mm apart points (about 300k, like a 640 x 480 Kinect frame), noisy normals; 1 cm
//! voxels, 5 cm seeds (the PCL fixtures' resolutions). Mean shift runs over the supervoxels'
//! 6-D [x, y, z, r, g, b] rows (seed 001 adds 33 FPFH bins; the cost is the same per dimension).

use afford_core::cloud::mean_shift::{mean_shift, MeanShiftParams};
use afford_core::cloud::supervoxels::{supervoxels, SupervoxelParams};
use criterion::{criterion_main, Criterion};

/// xorshift64: a tiny deterministic generator for the bench data.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

type Cloud = (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<[f64; 3]>);

fn tabletop() -> Cloud {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut p, mut c, mut n) = (Vec::new(), Vec::new(), Vec::new());
    let boxes = [
        ([-0.3, -0.1], [0.9, 1.1], 0.12, [220.0, 40.0, 40.0]),
        ([0.0, 0.2], [1.0, 1.2], 0.2, [40.0, 200.0, 40.0]),
        ([0.3, 0.5], [0.8, 0.95], 0.08, [40.0, 40.0, 220.0]),
    ];
    let step = 0.002;
    for i in 0..600 {
        for j in 0..400 {
            let (x, y) = (-0.6 + i as f64 * step, 0.6 + j as f64 * step);
            let mut z = 0.0;
            let mut colour = [180.0, 160.0, 120.0];
            for (bx, by, h, col) in boxes {
                if (bx[0]..bx[1]).contains(&x) && (by[0]..by[1]).contains(&y) {
                    z = h;
                    colour = col;
                }
            }
            p.push([x + 0.0005 * rng.next(), y + 0.0005 * rng.next(), 1.0 - z + 0.001 * rng.next()]);
            c.push(colour.map(|v: f64| (v + 10.0 * rng.next()).min(255.0)));
            n.push([0.05 * (rng.next() - 0.5), 0.05 * (rng.next() - 0.5), -1.0]);
        }
    }
    (p, c, n)
}

fn bench_supervoxels(c: &mut Criterion) {
    let (p, col, n) = tabletop();
    let params = SupervoxelParams { color_importance: 0.2, ..SupervoxelParams::new(0.01, 0.05) };
    let sv = supervoxels(&p, &col, &n, &params).expect("valid cloud");
    let mut group = c.benchmark_group(format!(
        "supervoxels/{}_points/{}_voxels/{}_supervoxels",
        p.len(),
        sv.voxel_labels.len(),
        sv.labels.len()
    ));
    group.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        group.bench_function(format!("vccs_{threads}_threads"), |b| {
            b.iter(|| pool.install(|| supervoxels(&p, &col, &n, &params).expect("valid cloud")))
        });
    }
    group.finish();

    let rows: Vec<f64> = sv
        .centroids
        .iter()
        .zip(&sv.colors)
        .flat_map(|(x, c)| [x[0], x[1], x[2], c[0] / 255.0, c[1] / 255.0, c[2] / 255.0])
        .collect();
    let mut group = c.benchmark_group(format!("mean_shift/{}_rows_6d", sv.labels.len()));
    group.sample_size(10);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        group.bench_function(format!("bandwidth_0.2_{threads}_threads"), |b| {
            b.iter(|| pool.install(|| mean_shift(&rows, 6, &MeanShiftParams::new(0.2)).expect("valid rows")))
        });
    }
    group.finish();
}

mod group {
    #![allow(missing_docs)] // criterion_group! generates an undocumented pub fn
    criterion::criterion_group!(benches, super::bench_supervoxels);
}
criterion_main!(group::benches);
