//! ReliefF: skrebate's results on fixtures and a checked-in 150 x 600 oracle, hand-computed
//! cases, properties, a naive reference for the tiled kernels, determinism across thread counts,
//! and bad input.

use std::sync::atomic::AtomicBool;

use afford_core::relief::{relieff, relieff_cancellable, relieff_detailed, DataType, ReliefFConfig};
use afford_core::CoreError;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

fn config(k: usize, threshold: usize) -> ReliefFConfig {
    ReliefFConfig { n_neighbors: k, discrete_threshold: threshold }
}

fn parameter(err: CoreError) -> String {
    match err {
        CoreError::InvalidParameter { name, .. } => name,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

/// Random mixed data: continuous columns (some shifted by the label), discrete columns with
/// 2-6 levels (some agreeing with the label), in a shuffled column order.
fn mixed_data(seed: u64, n: usize, p: usize) -> (Vec<f32>, Vec<i64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let y: Vec<i64> = (0..n).map(|i| i64::from(i % 3 == 0)).collect();
    let kinds: Vec<(bool, u32, bool)> =
        (0..p).map(|_| (rng.random_bool(0.5), rng.random_range(2..=6), rng.random_bool(0.2))).collect();
    let mut x = vec![0.0f32; n * p];
    for i in 0..n {
        for (f, &(discrete, levels, relevant)) in kinds.iter().enumerate() {
            x[i * p + f] = if discrete {
                if relevant && rng.random_bool(0.7) {
                    y[i] as f32
                } else {
                    rng.random_range(0..levels) as f32 * 0.5
                }
            } else {
                let v: f32 = rng.random_range(-1.0..1.0);
                if relevant {
                    v + y[i] as f32
                } else {
                    v * 3.0
                }
            };
        }
    }
    (x, y)
}

// ---------------------------------------------------------------------------------------------
// skrebate fixtures (tests/fixtures/make_relieff_fixtures.py)

const FIXTURES: &[(&str, &str)] = &[
    ("continuous", include_str!("fixtures/relieff_continuous.json")),
    ("mixed", include_str!("fixtures/relieff_mixed.json")),
    ("mixed_k3", include_str!("fixtures/relieff_mixed_k3.json")),
    ("mixed_wide", include_str!("fixtures/relieff_mixed_wide.json")),
    ("continuous_plus_constant", include_str!("fixtures/relieff_continuous_plus_constant.json")),
    ("discrete", include_str!("fixtures/relieff_discrete.json")),
    ("threshold_3", include_str!("fixtures/relieff_threshold_3.json")),
    ("multiclass", include_str!("fixtures/relieff_multiclass.json")),
];

fn usize_of(v: &Value) -> usize {
    v.as_u64().expect("unsigned integer") as usize
}

#[test]
fn equals_skrebate_on_every_fixture() {
    for (name, text) in FIXTURES {
        let fx: Value = serde_json::from_str(text).expect("fixture parses");
        let (n, p) = (usize_of(&fx["n_samples"]), usize_of(&fx["n_features"]));
        let x: Vec<f32> = fx["X"]
            .as_array()
            .expect("X")
            .iter()
            .flat_map(|row| row.as_array().expect("row").iter().map(|v| v.as_f64().expect("number")))
            .map(|v| {
                let f = v as f32;
                assert_eq!(f64::from(f), v, "{name}: fixture values are f32");
                f
            })
            .collect();
        let y: Vec<i64> = fx["y"].as_array().expect("y").iter().map(|v| v.as_i64().expect("label")).collect();
        let cfg = config(usize_of(&fx["n_neighbors"]), usize_of(&fx["discrete_threshold"]));
        let out = relieff_detailed(&x, n, p, &y, &cfg).expect("relieff");

        let discrete: Vec<bool> =
            fx["discrete"].as_array().expect("discrete").iter().map(|v| v.as_bool().expect("bool")).collect();
        assert_eq!(out.discrete, discrete, "{name}: feature kinds");
        let data_type = match fx["data_type"].as_str().expect("data_type") {
            "continuous" => DataType::Continuous,
            "categorical" => DataType::Discrete,
            "mixed" => DataType::Mixed,
            other => panic!("{other}"),
        };
        assert_eq!(out.data_type, data_type, "{name}");

        let neighbors = fx["neighbors"].as_array().expect("neighbors");
        for (i, (mine, theirs)) in out.neighbors.iter().zip(neighbors).enumerate() {
            let theirs: Vec<usize> = theirs.as_array().expect("list").iter().map(usize_of).collect();
            // Discrete (Hamming) distances tie inside the lists, where skrebate's unstable
            // argsort and our index order may list the same neighbours differently.
            if data_type != DataType::Discrete {
                assert_eq!(mine, &theirs, "{name}: neighbours of instance {i}");
            }
            let (mut a, mut b) = (mine.clone(), theirs);
            a.sort_unstable();
            b.sort_unstable();
            assert_eq!(a, b, "{name}: neighbours of instance {i}");
        }

        let weights: Vec<f64> =
            fx["weights"].as_array().expect("weights").iter().map(|v| v.as_f64().expect("weight")).collect();
        assert_eq!(out.weights.len(), weights.len());
        let worst = out.weights.iter().zip(&weights).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-6, "{name}: max |w - skrebate| = {worst:e}");
        // In fact they agree to rounding.
        assert!(worst <= 1e-12, "{name}: max |w - skrebate| = {worst:e}");
    }
}

// ---------------------------------------------------------------------------------------------
// Hand-computed cases

/// Two continuous features (threshold 1: any non-constant feature is continuous).
/// z0 = (0, .25, .5, 1), z1 = (0, 1, .25, .5); distances d01 = 1.25, d02 = .75, d03 = 1.5,
/// d12 = 1, d13 = 1.25, d23 = .75. Hits / misses (k = 1): 0: 1 / 2, 1: 0 / 2, 2: 3 / 0 (0 and
/// 3 tie at .75: index order), 3: 2 / 1. Feature 0 gains (-.25 + .5) / 4 from instance 0 and
/// (-.5 + .75) / 4 from instance 3: 0.125. Feature 1: (-1 + .25) / 4 + (-1 + .75) / 4 +
/// 0 + (-.25 + .5) / 4 = -0.1875.
#[test]
fn continuous_case_by_hand() {
    let x = [0.0, 0.0, 1.0, 4.0, 2.0, 1.0, 4.0, 2.0];
    let y = [0, 0, 1, 1];
    let out = relieff_detailed(&x, 4, 2, &y, &config(1, 1)).expect("relieff");
    assert_eq!(out.data_type, DataType::Continuous);
    assert_eq!(out.discrete, vec![false, false]);
    assert_eq!(out.neighbors, vec![vec![2, 1], vec![2, 0], vec![0, 3], vec![2, 1]]);
    assert_eq!(out.weights, vec![0.125, -0.1875]);
}

/// Mixed data (threshold 2): feature 0 = (0, 1, 2, 4) continuous, feature 1 = the label,
/// discrete. Distance = (differing discrete / 1) * 2 + city-block: d01 = .25, d02 = 2.5,
/// d03 = 3, d12 = 2.25, d13 = 2.75, d23 = .5. Hits / misses: 0: 1 / 2, 1: 0 / 2, 2: 3 / 1,
/// 3: 2 / 1. The ramp: std(feature 0) = sqrt(2.1875) = 1.479, so a raw difference of 2 or 3
/// counts 1, of 1 counts .25: feature 0 gets (-.25 + 1) / 4 + 0 + (-1 + .25) / 4 + (-1 + 1) / 4
/// = 0 (without the ramp it would be 0.0625). The label feature: 4 x (0 + 1) / 4 = 1.
#[test]
fn mixed_case_with_the_ramp_by_hand() {
    let x = [0.0, 0.0, 1.0, 0.0, 2.0, 1.0, 4.0, 1.0];
    let y = [0, 0, 1, 1];
    let out = relieff_detailed(&x, 4, 2, &y, &config(1, 2)).expect("relieff");
    assert_eq!(out.data_type, DataType::Mixed);
    assert_eq!(out.discrete, vec![false, true]);
    assert_eq!(out.neighbors, vec![vec![1, 2], vec![0, 2], vec![3, 1], vec![2, 1]]);
    assert_eq!(out.weights, vec![0.0, 1.0]);
}

/// Discrete data: Hamming distance. Feature 0 is the label, feature 1 differs from the
/// nearest hit and agrees with the nearest miss in every instance.
#[test]
fn discrete_case_by_hand() {
    // Rows: (label, f1, f2, f3).
    let rows = [[0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 1.0], [1.0, 1.0, 0.0, 1.0]];
    let x: Vec<f32> = rows.iter().flatten().copied().collect();
    let y = [0, 0, 1, 1];
    let out = relieff_detailed(&x, 4, 4, &y, &config(1, 10)).expect("relieff");
    assert_eq!(out.data_type, DataType::Discrete);
    // d01 = 1/4 (f1), d02 = 2/4, d03 = 3/4, d12 = 3/4, d13 = 2/4, d23 = 1/4.
    assert_eq!(out.neighbors, vec![vec![1, 2], vec![0, 3], vec![3, 0], vec![2, 1]]);
    // Label and f3: misses always differ, hits never: 1. f1: hits always differ, misses
    // never: -1. f2 is constant: 0.
    assert_eq!(out.weights, vec![1.0, -1.0, 0.0, 1.0]);
}

// ---------------------------------------------------------------------------------------------
// Properties

#[test]
fn a_feature_equal_to_the_label_gets_the_top_weight() {
    let (n, p) = (90, 40);
    let (mut x, y) = mixed_data(7, n, p);
    for i in 0..n {
        x[i * p + 17] = y[i] as f32;
    }
    let w = relieff(&x, n, p, &y, &config(10, 10)).expect("relieff");
    let best = (0..p).max_by(|&a, &b| w[a].total_cmp(&w[b])).expect("features");
    assert_eq!(best, 17);
    assert!((w[17] - 1.0).abs() < 1e-12, "{}", w[17]);
    assert!(w.iter().all(|v| v.is_finite() && (-1.0..=1.0).contains(v)));
}

#[test]
fn with_three_classes_the_label_still_weighs_one() {
    let (n, p) = (60, 12);
    let (mut x, _) = mixed_data(3, n, p);
    let y: Vec<i64> = (0..n as i64).map(|i| i % 3 * 10 - 7).collect();
    for i in 0..n {
        x[i * p + 4] = y[i] as f32;
    }
    let w = relieff(&x, n, p, &y, &config(5, 10)).expect("relieff");
    assert!((w[4] - 1.0).abs() < 1e-12, "{}", w[4]);
}

#[test]
fn a_constant_feature_weighs_exactly_zero_whatever_the_threshold() {
    let (n, p) = (50, 20);
    let (mut x, y) = mixed_data(11, n, p);
    for i in 0..n {
        x[i * p + 3] = 0.7;
    }
    for threshold in [0, 1, 10, 1000] {
        let out = relieff_detailed(&x, n, p, &y, &config(5, threshold)).expect("relieff");
        assert!(out.discrete[3], "threshold {threshold}");
        assert_eq!(out.weights[3], 0.0, "threshold {threshold}");
        assert!(out.weights.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn identical_columns_get_identical_weights() {
    let (n, p) = (70, 30);
    let (mut x, y) = mixed_data(5, n, p);
    for i in 0..n {
        x[i * p + 20] = x[i * p + 2];
        x[i * p + 21] = x[i * p + 9];
    }
    let w = relieff(&x, n, p, &y, &config(6, 10)).expect("relieff");
    assert_eq!(w[20], w[2]);
    assert_eq!(w[21], w[9]);
}

#[test]
fn permuting_the_samples_does_not_change_the_weights() {
    let (n, p) = (80, 25);
    // Continuous columns only, so that no two distances tie and the neighbours are unique.
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let y: Vec<i64> = (0..n).map(|_| i64::from(rng.random_bool(0.4))).collect();
    let x: Vec<f32> =
        (0..n * p).map(|i| rng.random_range(0.0..1.0f32) + (i % p % 4 == 0) as u8 as f32 * y[i / p] as f32).collect();
    let w = relieff(&x, n, p, &y, &config(8, 10)).expect("relieff");
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, rng.random_range(0..=i));
    }
    let xp: Vec<f32> = order.iter().flat_map(|&i| x[i * p..(i + 1) * p].iter().copied()).collect();
    let yp: Vec<i64> = order.iter().map(|&i| y[i]).collect();
    let wp = relieff(&xp, n, p, &yp, &config(8, 10)).expect("relieff");
    for (a, b) in w.iter().zip(&wp) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
}

#[test]
fn bit_identical_whatever_the_thread_count() {
    // More than one distance tile (64 samples), feature block (512) and score chunk (256).
    let (n, p) = (150, 1300);
    let (x, y) = mixed_data(13, n, p);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool")
            .install(|| relieff_detailed(&x, n, p, &y, &config(10, 10)).expect("relieff"))
    };
    let one = run(1);
    assert_eq!(one.data_type, DataType::Mixed);
    for threads in [2, 3] {
        let other = run(threads);
        assert_eq!(one.neighbors, other.neighbors);
        let same = one.weights.iter().zip(&other.weights).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "{threads} threads");
    }
}

#[test]
fn an_unset_cancel_flag_changes_no_bit_and_a_set_one_stops_the_fit() {
    let (n, p) = (150, 1300);
    let (x, y) = mixed_data(13, n, p);
    let pool = |threads: usize| rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
    let plain = pool(1).install(|| relieff(&x, n, p, &y, &config(10, 10)).expect("relieff"));
    for threads in [1, 2] {
        let flagged = pool(threads)
            .install(|| relieff_cancellable(&x, n, p, &y, &config(10, 10), &AtomicBool::new(false)))
            .expect("relieff_cancellable");
        let same = plain.iter().zip(&flagged).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same && plain.len() == flagged.len(), "{threads} threads");
    }
    let cancelled = relieff_cancellable(&x, n, p, &y, &config(10, 10), &AtomicBool::new(true));
    assert_eq!(cancelled, Err(CoreError::Cancelled));
    // Bad input is still named first: validation runs before any work is cancelled.
    let bad = relieff_cancellable(&x, n, p, &y, &config(0, 10), &AtomicBool::new(true));
    assert_eq!(parameter(bad.expect_err("k = 0")), "n_neighbors");
}

// ---------------------------------------------------------------------------------------------
// A naive implementation of the definition, against the tiled kernels

fn naive(x: &[f32], n: usize, p: usize, y: &[i64], k: usize, threshold: usize) -> (Vec<f64>, Vec<Vec<usize>>) {
    let col = |f: usize| (0..n).map(move |i| f64::from(x[i * p + f]));
    let mut discrete = vec![false; p];
    let (mut lo, mut range, mut std) = (vec![0.0; p], vec![0.0; p], vec![0.0; p]);
    for f in 0..p {
        let mut values: Vec<f64> = col(f).collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        discrete[f] = values.len() <= threshold || values.len() == 1;
        lo[f] = values[0];
        range[f] = values[values.len() - 1] - values[0];
        let mean = col(f).sum::<f64>() / n as f64;
        std[f] = (col(f).map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64).sqrt();
    }
    let nd = discrete.iter().filter(|&&d| d).count();
    let mixed = nd > 0 && nd < p;
    let dist = |i: usize, j: usize| {
        let (mut c, mut h) = (0.0, 0.0);
        for f in 0..p {
            let (a, b) = (f64::from(x[i * p + f]), f64::from(x[j * p + f]));
            if discrete[f] {
                h += f64::from(a != b);
            } else {
                c += ((a - lo[f]) / range[f] - (b - lo[f]) / range[f]).abs();
            }
        }
        if nd == p {
            h / p as f64
        } else if nd == 0 {
            c
        } else {
            h / nd as f64 * p as f64 + c
        }
    };
    let mut neighbors = Vec::new();
    let mut w = vec![0.0; p];
    for i in 0..n {
        let mut others: Vec<(f64, usize)> = (0..n).filter(|&j| j != i).map(|j| (dist(i, j), j)).collect();
        others.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let (mut hits, mut misses) = (Vec::new(), Vec::new());
        let mut list = Vec::new();
        for (_, j) in others {
            let group = if y[j] == y[i] { &mut hits } else { &mut misses };
            if group.len() < k {
                group.push(j);
                list.push(j);
            }
        }
        neighbors.push(list);
        for f in 0..p {
            let diff = |j: usize| {
                let raw = (f64::from(x[i * p + f]) - f64::from(x[j * p + f])).abs();
                if discrete[f] {
                    f64::from(raw != 0.0)
                } else if mixed && raw > std[f] {
                    1.0
                } else {
                    raw / range[f]
                }
            };
            let h: f64 = hits.iter().map(|&j| diff(j)).sum();
            let m: f64 = misses.iter().map(|&j| diff(j)).sum();
            w[f] += (-h / k as f64 + m / k as f64) / n as f64;
        }
    }
    (w, neighbors)
}

#[test]
fn tiled_kernels_equal_a_naive_implementation() {
    // Odd sample counts (padding, a partial tile), features across block boundaries, and a
    // threshold above 256 distinct values (16-bit codes).
    for (seed, n, p, k, threshold) in
        [(1, 131, 1100, 10, 10), (2, 67, 530, 3, 10), (3, 9, 5, 2, 10), (4, 301, 30, 5, 1000)]
    {
        let (x, y) = mixed_data(seed, n, p);
        let out = relieff_detailed(&x, n, p, &y, &config(k, threshold)).expect("relieff");
        if threshold > n {
            assert_eq!(out.data_type, DataType::Discrete);
        }
        let (w, neighbors) = naive(&x, n, p, &y, k, threshold);
        assert_eq!(out.neighbors, neighbors, "seed {seed}");
        let worst = out.weights.iter().zip(&w).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-12, "seed {seed}: {worst:e}");
    }
}

// ---------------------------------------------------------------------------------------------
// Bad input

#[test]
fn bad_input_names_the_parameter() {
    let (n, p) = (12, 3);
    let (x, y) = mixed_data(1, n, p);
    let ok = config(2, 10);
    assert!(relieff(&x, n, p, &y, &ok).is_ok());

    let mut nan = x.clone();
    nan[7] = f32::NAN;
    assert_eq!(parameter(relieff(&nan, n, p, &y, &ok).expect_err("must fail")), "X");
    let mut inf = x.clone();
    inf[0] = f32::NEG_INFINITY;
    assert_eq!(parameter(relieff(&inf, n, p, &y, &ok).expect_err("must fail")), "X");
    assert_eq!(parameter(relieff(&x[1..], n, p, &y, &ok).expect_err("must fail")), "X");
    assert_eq!(parameter(relieff(&x, n, p, &y[1..], &ok).expect_err("must fail")), "y");
    assert_eq!(parameter(relieff(&x, n, p, &vec![1; n], &ok).expect_err("must fail")), "y");
    let many: Vec<i64> = (0..n as i64).collect();
    assert_eq!(parameter(relieff(&x, n, p, &many, &ok).expect_err("must fail")), "y");
    assert_eq!(parameter(relieff(&[], 0, p, &[], &ok).expect_err("must fail")), "n_samples");
    assert_eq!(parameter(relieff(&[], n, 0, &y, &ok).expect_err("must fail")), "n_features");
    assert_eq!(parameter(relieff(&x, n, p, &y, &config(0, 10)).expect_err("must fail")), "n_neighbors");

    // mixed_data's smallest class (i % 3 == 0) has 4 of 12 samples: k = 3 works, 4 does not.
    assert!(relieff(&x, n, p, &y, &config(3, 10)).is_ok());
    let err = relieff(&x, n, p, &y, &config(4, 10)).expect_err("must fail");
    assert!(err.to_string().contains("smallest class"), "{err}");
    assert_eq!(parameter(err), "n_neighbors");
    assert_eq!(parameter(relieff(&x, n, p, &y, &config(n, 10)).expect_err("must fail")), "n_neighbors");
}

// ---------------------------------------------------------------------------------------------
// Oracle directories (make_relieff_fixtures.py): X.f32 (row-major little-endian f32), y.i64,
// meta.json {n_samples, n_features, n_neighbors, discrete_threshold, widths} and, per width,
// weights_<width>.f64: skrebate's feature_importances_ on the first `width` columns. One is
// checked in (fixtures/relieff_oracle, 150 x 600); AFFORD_RELIEF_ORACLE=DIR names a larger one
// written by hand. Every file is required: a missing one fails the test, it never skips.

fn check_oracle(dir: &std::path::Path) {
    let hint = "write it with crates/afford-core/tests/fixtures/make_relieff_fixtures.py";
    let read = |name: &str| {
        let path = dir.join(name);
        std::fs::read(&path).unwrap_or_else(|e| panic!("oracle file {}: {e}; {hint}", path.display()))
    };
    let meta: Value = serde_json::from_slice(&read("meta.json")).expect("meta.json parses");
    let (n, p) = (usize_of(&meta["n_samples"]), usize_of(&meta["n_features"]));
    let cfg = config(usize_of(&meta["n_neighbors"]), usize_of(&meta["discrete_threshold"]));
    let x: Vec<f32> = read("X.f32").chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    let y: Vec<i64> =
        read("y.i64").chunks_exact(8).map(|b| i64::from_le_bytes(b.try_into().expect("8 bytes"))).collect();
    assert_eq!((x.len(), y.len()), (n * p, n), "{}: X and y sizes against meta.json", dir.display());
    let widths: Vec<usize> = meta["widths"].as_array().expect("meta.json lists widths").iter().map(usize_of).collect();
    assert!(!widths.is_empty() && widths.iter().all(|&w| (1..=p).contains(&w)), "widths {widths:?}");
    for width in widths {
        let theirs: Vec<f64> = read(&format!("weights_{width}.f64"))
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
            .collect();
        assert_eq!(theirs.len(), width, "weights_{width}.f64");
        let xs: Vec<f32> = (0..n).flat_map(|i| x[i * p..i * p + width].iter().copied()).collect();
        let start = std::time::Instant::now();
        let w = relieff(&xs, n, width, &y, &cfg).expect("relieff");
        let secs = start.elapsed().as_secs_f64();
        let worst = w.iter().zip(&theirs).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        eprintln!(
            "relieff {n} x {width}: {secs:.3} s on {} threads, max |w - skrebate| = {worst:e}",
            rayon::current_num_threads()
        );
        // As on the small fixtures: equal to rounding (skrebate sums in another order).
        assert!(worst <= 1e-12, "{} width {width}: max |w - skrebate| = {worst:e}", dir.display());
        // And the ranking, which is what selection uses, is skrebate's.
        let rank = |v: &[f64]| {
            let mut order: Vec<usize> = (0..v.len()).collect();
            order.sort_by(|&a, &b| v[b].total_cmp(&v[a]).then(a.cmp(&b)));
            order
        };
        assert_eq!(rank(&w)[..10], rank(&theirs)[..10], "width {width}: top-10 features");
    }
}

#[test]
fn equals_skrebate_on_the_checked_in_oracle() {
    check_oracle(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/relieff_oracle"));
}

#[test]
#[ignore = "a larger oracle written by hand: AFFORD_RELIEF_ORACLE=DIR cargo test --release --test relief -- --ignored"]
fn equals_skrebate_on_the_oracle_named_by_afford_relief_oracle() {
    // Run on purpose (it is ignored otherwise): an unset variable is a mistake, not a skip.
    let dir = std::env::var_os("AFFORD_RELIEF_ORACLE")
        .expect("AFFORD_RELIEF_ORACLE must name an oracle directory (make_relieff_fixtures.py --oracle DIR)");
    check_oracle(std::path::Path::new(&dir));
}
