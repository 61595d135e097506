//! ReliefF on seed 000's width: 1,000 samples x 35,100 features, binary labels, 1 and 2
//! threads. `CARGO_TARGET_DIR=... cargo bench -p afford-core --bench relief`
//!
//! Data (the recipe of the skrebate comparison in BENCHMARKS.md, drawn with ChaCha8 here):
//! labels positive with probability 0.3; feature `f`: `f % 5` in {0, 1} continuous uniform on
//! [0, 1) (every 7th shifted by 0.5 x label), {2, 3} discrete with 2-8 levels `level / 144`
//! (every 7th equal to label / 144 70 % of the time), 4 constant 0 (an empty histogram bin).

use afford_core::relief::{relieff, ReliefFConfig};
use criterion::{criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 1000;
const P: usize = 35_100;

fn data() -> (Vec<f32>, Vec<i64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let y: Vec<i64> = (0..N).map(|_| i64::from(rng.random_bool(0.3))).collect();
    let mut x = vec![0.0f32; N * P];
    for f in 0..P {
        let levels = rng.random_range(2..=8u32);
        for i in 0..N {
            let label = y[i] as f32;
            x[i * P + f] = match f % 5 {
                0 | 1 => rng.random_range(0.0..1.0f32) + if f % 7 == 0 { 0.5 * label } else { 0.0 },
                2 | 3 => {
                    if f % 7 == 0 && rng.random_bool(0.7) {
                        label / 144.0
                    } else {
                        rng.random_range(0..levels) as f32 / 144.0
                    }
                }
                _ => 0.0,
            };
        }
    }
    (x, y)
}

fn bench_relieff(c: &mut Criterion) {
    let (x, y) = data();
    let config = ReliefFConfig::default();
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        let mut group = c.benchmark_group(format!("relieff_1000x35100/{threads}_threads"));
        group.sample_size(10);
        group.bench_function("k10", |b| b.iter(|| pool.install(|| relieff(&x, N, P, &y, &config).expect("relieff"))));
        group.finish();
    }
}

mod group {
    // Inside a private module the generated `benches` function needs no documentation.
    criterion::criterion_group!(benches, super::bench_relieff);
}
criterion_main!(group::benches);
