//! On-line clusterer speed (seed 003, Algorithm 1): feature updates per second on one core, and
//! prediction. `cargo bench -p afford-core --bench cluster`
//!
//! The stream mimics patch features: six terrain "classes" (a height-histogram and a
//! texture-histogram prototype each), jittered per patch and sampled with 144 pixels per
//! histogram like a real 12 x 12 patch, labelled by class.
//! A second stream is uniform: random 5- and 8-bin histograms (uniform on each simplex), labelled
//! by a rule on the texture bins; it fills the cap. Before timing, the model has seen 50,000 features, so it works
//! at its steady-state size; each iteration then feeds 100,000 further features (or predicts
//! them). Caps 100, 300 and 1,000 (the default); each group's name gives the cap and the
//! clusters the model holds.

use afford_core::cluster::{ClusterConfig, OnlineClusterer, N_DIMS};
use criterion::{criterion_main, Criterion, Throughput};

/// xorshift64: a tiny deterministic generator for the bench data.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }

    /// A histogram of 144 pixels drawn from `p` jittered by a factor in [0.5, 1.5) per bin.
    fn patch_histogram(&mut self, p: &[f32]) -> Vec<f32> {
        let jittered: Vec<f32> = p.iter().map(|&v| v * (0.5 + self.next()) + 0.005).collect();
        let total: f32 = jittered.iter().sum();
        let mut counts = vec![0.0f32; p.len()];
        for _ in 0..144 {
            let mut u = self.next() * total;
            let mut k = 0;
            while k + 1 < p.len() && u >= jittered[k] {
                u -= jittered[k];
                k += 1;
            }
            counts[k] += 1.0;
        }
        counts.iter().map(|c| c / 144.0).collect()
    }
}

fn stream(n: usize, seed: u64) -> (Vec<f32>, Vec<bool>) {
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let prototypes: Vec<([f32; 5], [f32; 8], bool)> = vec![
        ([0.9, 0.1, 0.0, 0.0, 0.0], [0.3, 0.3, 0.1, 0.1, 0.05, 0.05, 0.05, 0.05], true), // ground
        ([0.1, 0.1, 0.2, 0.3, 0.3], [0.05, 0.05, 0.1, 0.3, 0.1, 0.3, 0.05, 0.05], true), // tall grass
        ([0.1, 0.1, 0.2, 0.3, 0.3], [0.05, 0.1, 0.1, 0.25, 0.1, 0.3, 0.05, 0.05], false), // dense grass
        ([0.3, 0.2, 0.5, 0.0, 0.0], [0.4, 0.1, 0.3, 0.05, 0.05, 0.05, 0.03, 0.02], false), // log
        ([0.1, 0.0, 0.1, 0.2, 0.6], [0.1, 0.5, 0.05, 0.2, 0.05, 0.05, 0.03, 0.02], false), // tree
        ([0.6, 0.3, 0.1, 0.0, 0.0], [0.2, 0.2, 0.2, 0.1, 0.1, 0.1, 0.05, 0.05], true),   // rough ground
    ];
    let mut x = Vec::with_capacity(n * N_DIMS);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        let k = ((rng.next() * prototypes.len() as f32) as usize).min(prototypes.len() - 1);
        let (h, t, label) = &prototypes[k];
        x.extend(rng.patch_histogram(h));
        x.extend(rng.patch_histogram(t));
        y.push(*label);
    }
    (x, y)
}

/// A histogram uniform on the simplex of `n` bins (normalised exponential draws).
fn uniform_histogram(rng: &mut Rng, n: usize) -> Vec<f32> {
    let e: Vec<f32> = (0..n).map(|_| -(1.0 - rng.next()).ln()).collect();
    let total: f32 = e.iter().sum();
    e.iter().map(|v| v / total).collect()
}

fn uniform_stream(n: usize, seed: u64) -> (Vec<f32>, Vec<bool>) {
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut x = Vec::with_capacity(n * N_DIMS);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        x.extend(uniform_histogram(&mut rng, 5));
        x.extend(uniform_histogram(&mut rng, 8));
        // Label by a rule of the texture part, so that clusters are mostly label-pure and
        // the model stays at its cap instead of eroding under coin-toss labels.
        y.push(x[x.len() - 8..x.len() - 4].iter().sum::<f32>() > 0.5);
    }
    (x, y)
}

fn bench_cluster(c: &mut Criterion) {
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    for (name, (warm_x, warm_y), (x, y)) in [
        ("patch", stream(50_000, 1), stream(100_000, 2)),
        ("uniform", uniform_stream(50_000, 1), uniform_stream(100_000, 2)),
    ] {
        for max_clusters in [100, 300, 1000] {
            let config = ClusterConfig { max_clusters, ..ClusterConfig::default() };
            let mut warm = OnlineClusterer::new(config).expect("config");
            warm.partial_fit(&warm_x, &warm_y).expect("valid");
            let mut group =
                c.benchmark_group(format!("cluster_{name}/max_clusters_{max_clusters}/{}_clusters", warm.n_clusters()));
            group.throughput(Throughput::Elements(y.len() as u64));
            group.sample_size(10);
            group.bench_function("partial_fit_100k", |b| {
                b.iter_batched(
                    || warm.clone(),
                    |mut m| m.partial_fit(&x, &y).expect("valid"),
                    criterion::BatchSize::LargeInput,
                )
            });
            if max_clusters == 1000 {
                // The search before the one-division bound, in the same run (ratios under load).
                group.bench_function("partial_fit_100k_reference", |b| {
                    b.iter_batched(
                        || warm.clone(),
                        |mut m| m.partial_fit_reference(&x, &y).expect("valid"),
                        criterion::BatchSize::LargeInput,
                    )
                });
            }
            group.bench_function("predict_100k_1_thread", |b| {
                b.iter(|| one.install(|| warm.predict(&x).expect("valid")))
            });
            group.finish();
            eprintln!(
                "max_clusters {max_clusters}: {} clusters after warm-up, radius {}",
                warm.n_clusters(),
                warm.radius()
            );
        }
    }
}

mod group {
    // Inside a private module the generated `benches` function needs no documentation.
    criterion::criterion_group!(benches, super::bench_cluster);
}
criterion_main!(group::benches);
