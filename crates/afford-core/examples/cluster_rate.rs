//! Cycles per cluster per update of the on-line clusterer, measurable on a loaded machine:
//! a model is warmed up on 50,000 uniform random 5- and 8-bin histograms (labels by a rule on
//! the texture bins, as `benches/cluster.rs`), then `N` further features are fed to
//! `partial_fit` (or `predict`). Run it under `perf stat -e cycles:u` with `N = 0` and
//! `N = 100000`: the difference in cycles over `N x clusters` is the cost per cluster per update.
//!
//! `cargo run --release -p afford-core --example cluster_rate -- MAX_CLUSTERS N [fit|predict]`

use afford_core::cluster::{ClusterConfig, OnlineClusterer, N_DIMS};

fn stream(n: usize, seed: u64) -> (Vec<f32>, Vec<bool>) {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut x = Vec::with_capacity(n * N_DIMS);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        for bins in [5, 8] {
            let e: Vec<f32> = (0..bins).map(|_| -(1.0 - next()).ln()).collect();
            let total: f32 = e.iter().sum();
            x.extend(e.iter().map(|v| v / total));
        }
        y.push(x[x.len() - 8..x.len() - 4].iter().sum::<f32>() > 0.5);
    }
    (x, y)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let cap: usize = args.get(1).map_or(Ok(1000), |a| a.parse())?;
    let n: usize = args.get(2).map_or(Ok(100_000), |a| a.parse())?;
    let predict = args.get(3).is_some_and(|a| a == "predict");
    let (wx, wy) = stream(50_000, 1);
    let (x, y) = stream(n, 2);
    let mut model = OnlineClusterer::new(ClusterConfig { max_clusters: cap, ..ClusterConfig::default() })?;
    model.partial_fit(&wx, &wy)?;
    let k = model.n_clusters();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let t = std::time::Instant::now();
    if predict {
        let p = pool.install(|| model.predict(&x))?;
        std::hint::black_box(p);
    } else {
        model.partial_fit(&x, &y)?;
    }
    let s = t.elapsed().as_secs_f64();
    println!(
        "cap {cap}: {k} clusters after warm-up, {} at the end; {n} {}: {:.3} s, {:.3} M/s, {:.2} ns per cluster",
        model.n_clusters(),
        if predict { "predictions" } else { "updates" },
        s,
        n as f64 / s / 1e6,
        s * 1e9 / (n as f64 * k as f64).max(1.0)
    );
    Ok(())
}
