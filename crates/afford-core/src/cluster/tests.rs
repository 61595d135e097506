//! Algorithm 1 step by step on hand-made features, the classifier, determinism and errors.

use super::*;
use crate::error::CoreError;

/// A feature from a height histogram and a texture histogram.
fn feat(h: [f32; 5], t: [f32; 8]) -> [f32; N_DIMS] {
    let mut f = [0.0; N_DIMS];
    f[..5].copy_from_slice(&h);
    f[5..].copy_from_slice(&t);
    f
}

/// Ground-like: all height in bin 0, texture in bin `k` (`a` of it) and bin `k + 1` (the rest).
fn tex(k: usize, a: f32) -> [f32; N_DIMS] {
    let mut t = [0.0; 8];
    t[k] = a;
    t[(k + 1) % 8] += 1.0 - a;
    feat([1.0, 0.0, 0.0, 0.0, 0.0], t)
}

/// The paper's formula, straight from the page, in f64.
fn reference_distance(f: &[f32; N_DIMS], c: &[f32; N_DIMS], w: f64) -> f64 {
    let term = |j: usize| {
        let (a, b) = (f64::from(f[j]), f64::from(c[j]));
        if a + b == 0.0 {
            0.0
        } else {
            (b - a).powi(2) / (2.0 * (b + a))
        }
    };
    let texture: f64 = (5..13).map(term).sum();
    let height: f64 = (0..5).map(term).sum();
    w * texture + (1.0 - w) * height
}

fn model(max_clusters: usize) -> OnlineClusterer {
    OnlineClusterer::new(ClusterConfig { max_clusters, ..ClusterConfig::default() }).expect("valid config")
}

#[test]
fn distance_matches_the_formula_and_weights_texture_by_w() {
    let a = feat([0.2, 0.3, 0.5, 0.0, 0.0], [0.1, 0.1, 0.2, 0.0, 0.3, 0.1, 0.1, 0.1]);
    let b = feat([0.6, 0.0, 0.2, 0.2, 0.0], [0.0, 0.5, 0.1, 0.1, 0.1, 0.1, 0.0, 0.1]);
    for w in [0.0, 0.3, 0.7, 1.0] {
        let d = chi_square(&a, &b, w as f32);
        assert!((f64::from(d) - reference_distance(&a, &b, w)).abs() < 1e-6, "w = {w}: {d}");
    }
    assert_eq!(chi_square(&a, &a, 0.7), 0.0);
    assert_eq!(chi_square(&a, &b, 0.7), chi_square(&b, &a, 0.7));
    // Disjoint histograms: each part is 1, so D = w * 1 + (1 - w) * 1 = 1, the maximum.
    let x = feat([1.0, 0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let y = feat([0.0, 0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    assert!((chi_square(&x, &y, 0.7) - 1.0).abs() < 1e-6);
    // Only the texture differs: D = w; only the height differs: D = 1 - w.
    let tx = feat([1.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    assert!((chi_square(&x, &tx, 0.7) - 0.7).abs() < 1e-6);
    let hx = feat([0.0, 0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!((chi_square(&x, &hx, 0.7) - 0.3).abs() < 1e-6);
}

#[test]
fn step1_the_first_feature_becomes_a_centre() {
    let mut m = model(10);
    assert_eq!(m.n_clusters(), 0);
    let f = tex(0, 1.0);
    let step = m.update(&f, true).expect("valid");
    assert_eq!(step, Step { action: Action::Created(0), doublings: 0 });
    let c = m.clusters();
    assert_eq!(c, vec![Cluster { center: f, traversable: true, count: 1 }]);
    assert_eq!(m.radius(), 0.05);
}

#[test]
fn step3_a_feature_within_r_with_the_same_label_moves_the_centre_to_the_running_mean() {
    let mut m = model(10);
    let f1 = tex(0, 1.0);
    let f2 = tex(0, 0.9); // texture [0.9, 0.1, 0...]
    let d = chi_square(&f1, &f2, 0.7);
    assert!(d <= 0.05, "{d}");
    m.update(&f1, true).expect("valid");
    assert_eq!(m.update(&f2, true).expect("valid").action, Action::Updated(0));
    let c = &m.clusters()[0];
    assert_eq!(c.count, 2);
    assert!((c.center[5] - 0.95).abs() < 1e-7 && (c.center[6] - 0.05).abs() < 1e-7, "{:?}", c.center);
    // A third: the mean of three.
    let f3 = tex(0, 0.8);
    assert_eq!(m.update(&f3, true).expect("valid").action, Action::Updated(0));
    let c = &m.clusters()[0];
    assert_eq!(c.count, 3);
    assert!((c.center[5] - 0.9).abs() < 1e-6, "{:?}", c.center);
    assert_eq!(m.n_clusters(), 1);
}

#[test]
fn step5_a_feature_farther_than_r_becomes_a_new_centre() {
    let mut m = model(10);
    m.update(&tex(0, 1.0), true).expect("valid");
    let far = tex(3, 1.0);
    assert!(chi_square(&tex(0, 1.0), &far, 0.7) > 0.05);
    assert_eq!(m.update(&far, true).expect("valid").action, Action::Created(1));
    assert_eq!(m.n_clusters(), 2);
    // Just beyond r still creates; just within r updates (the boundary D = r updates: "D ≤ r").
    let mut m = model(10);
    let a = tex(0, 1.0);
    m.update(&a, true).expect("valid");
    let b = tex(0, 0.9);
    let d = chi_square(&a, &b, 0.7);
    let mut exact = OnlineClusterer::new(ClusterConfig { radius: d, ..ClusterConfig::default() }).expect("valid");
    exact.update(&a, true).expect("valid");
    assert_eq!(exact.update(&b, true).expect("valid").action, Action::Updated(0));
    let mut below =
        OnlineClusterer::new(ClusterConfig { radius: d * 0.999, ..ClusterConfig::default() }).expect("valid");
    below.update(&a, true).expect("valid");
    assert_eq!(below.update(&b, true).expect("valid").action, Action::Created(1));
}

#[test]
fn step2_at_the_cap_the_radius_doubles_until_the_feature_joins_its_nearest_centre() {
    let mut m = model(2);
    let a = tex(0, 1.0);
    let b = tex(4, 1.0);
    m.update(&a, true).expect("valid");
    m.update(&b, true).expect("valid");
    assert_eq!(m.n_clusters(), 2);
    // Below the cap nothing doubles: a third far feature at the cap does.
    let c = tex(2, 1.0); // D(c, a) = D(c, b) = 0.7; the older centre (a) wins the tie
    assert!((chi_square(&c, &a, 0.7) - 0.7).abs() < 1e-6);
    let step = m.update(&c, true).expect("valid");
    // 0.05 -> 0.1 -> 0.2 -> 0.4 -> 0.8 >= 0.7: four doublings.
    assert_eq!(step, Step { action: Action::Updated(0), doublings: 4 });
    assert_eq!(m.radius(), 0.8);
    assert_eq!(m.n_clusters(), 2);
    assert_eq!(m.clusters()[0].count, 2);
    // Now r = 0.8: a feature at 0.7 joins without further doubling.
    assert_eq!(m.update(&tex(6, 1.0), true).expect("valid").doublings, 0);
    // A nearby feature does not double either (the radius only grows when the cap forces it).
    assert_eq!(m.update(&tex(4, 0.95), true).expect("valid"), Step { action: Action::Updated(1), doublings: 0 });
    assert_eq!(m.radius(), 0.8);
}

#[test]
fn step4_labels_are_kept_apart_a_conflicting_feature_erodes_and_removes_a_cluster() {
    let mut m = model(10);
    let ground = tex(0, 1.0);
    m.update(&ground, true).expect("valid");
    m.update(&tex(0, 0.95), true).expect("valid"); // count 2
    let centre = m.clusters()[0].center;
    // A non-traversable feature within r of the traversable centre: decrement, centre unchanged.
    let bad = tex(0, 0.9);
    assert!(chi_square(&bad, &centre, 0.7) <= 0.05);
    assert_eq!(m.update(&bad, false).expect("valid").action, Action::Decremented(0));
    assert_eq!(m.clusters(), vec![Cluster { center: centre, traversable: true, count: 1 }]);
    // Again: the count reaches zero and the cluster goes.
    assert_eq!(m.update(&bad, false).expect("valid").action, Action::Removed(0));
    assert_eq!(m.n_clusters(), 0);
    // The next one starts a non-traversable cluster (step 1).
    assert_eq!(m.update(&bad, false).expect("valid").action, Action::Created(0));
    assert_eq!(m.n_clusters_by_label(), (0, 1));
    // Removal keeps the others in order.
    let mut m = model(10);
    m.update(&tex(0, 1.0), true).expect("valid");
    m.update(&tex(3, 1.0), false).expect("valid");
    m.update(&tex(6, 1.0), true).expect("valid");
    assert_eq!(m.update(&tex(3, 1.0), true).expect("valid").action, Action::Removed(1));
    let labels: Vec<bool> = m.clusters().iter().map(|c| c.traversable).collect();
    assert_eq!(labels, vec![true, true]);
    assert_eq!(m.clusters()[1].center, tex(6, 1.0));
}

#[test]
fn prediction_is_unknown_far_from_every_cluster_and_follows_equation_2_nearby() {
    let mut m = model(10);
    assert_eq!(m.predict_one(&tex(0, 1.0)).expect("valid").label, Prediction::Unknown);
    m.update(&tex(0, 1.0), true).expect("valid");
    let near = m.predict_one(&tex(0, 0.95)).expect("valid");
    assert_eq!(near.label, Prediction::Traversable);
    assert_eq!(near.score, 1.0);
    assert!(near.d_non_traversable.is_infinite());
    let far = m.predict_one(&tex(4, 1.0)).expect("valid");
    assert_eq!(far.label, Prediction::Unknown);
    m.update(&tex(4, 1.0), false).expect("valid");
    let p = m.predict_one(&tex(4, 0.95)).expect("valid");
    assert_eq!(p.label, Prediction::NonTraversable);
    assert!(p.score < 0.0);
    // Between the two (both farther than r): unknown, but the score still ranks it.
    let mid = m.predict_one(&tex(2, 1.0)).expect("valid");
    assert_eq!(mid.label, Prediction::Unknown);
    // An explicit unknown radius turns it into a prediction by equation 2.
    let wide = OnlineClusterer::from_state(
        ClusterConfig { unknown_radius: Some(1.0), ..ClusterConfig::default() },
        0.05,
        &m.clusters(),
        m.n_seen(),
    )
    .expect("valid state");
    let q = wide.predict_one(&tex(0, 0.5)).expect("valid");
    assert_eq!(q.label, Prediction::Traversable);
    // Score = (d_NT - d_T) / (d_NT + d_T); ratio threshold moves the boundary.
    let expect = (q.d_non_traversable - q.d_traversable) / (q.d_non_traversable + q.d_traversable);
    assert!((q.score - expect).abs() < 1e-7);
    let ratio = q.d_non_traversable / q.d_traversable;
    for (theta, label) in [(ratio * 0.99, Prediction::Traversable), (ratio * 1.01, Prediction::NonTraversable)] {
        let strict = OnlineClusterer::from_state(
            ClusterConfig { unknown_radius: Some(1.0), ratio_threshold: theta, ..ClusterConfig::default() },
            0.05,
            &m.clusters(),
            m.n_seen(),
        )
        .expect("valid state");
        assert_eq!(strict.predict_one(&tex(0, 0.5)).expect("valid").label, label, "theta' = {theta}");
    }
}

#[test]
fn cells_vote_by_equation_1_and_unknown_features_abstain() {
    let mut m = model(10);
    m.update(&tex(0, 1.0), true).expect("valid");
    m.update(&tex(4, 1.0), false).expect("valid");
    let t = tex(0, 0.97);
    let n = tex(4, 0.97);
    let u = tex(2, 1.0);
    // cell 0: T T N -> 2/3 >= 0.5 traversable; cell 1: T N N -> non; cell 2: U U -> unknown;
    // cell 3: none -> unknown; cell 4: T N -> tie, traversable at 0.5; cell 5: U N -> non.
    let rows =
        [(t, 0), (t, 0), (n, 0), (t, 1), (n, 1), (n, 1), (u, 2), (u, 2), (t, 4), (n, 4), (u, 5), (n, 5), (t, -1)];
    let x: Vec<f32> = rows.iter().flat_map(|(f, _)| f.iter().copied()).collect();
    let cells: Vec<i64> = rows.iter().map(|&(_, c)| c).collect();
    let votes = m.classify_cells(&x, &cells, 6).expect("valid");
    let labels: Vec<Prediction> = votes.iter().map(|v| v.label).collect();
    use Prediction::*;
    assert_eq!(labels, vec![Traversable, NonTraversable, Unknown, Unknown, Traversable, NonTraversable]);
    assert_eq!(votes[0], CellVote { label: Traversable, n_traversable: 2, n_known: 3, n_features: 3 });
    assert_eq!(votes[5], CellVote { label: NonTraversable, n_traversable: 0, n_known: 1, n_features: 2 });
    // A stricter theta: 2/3 < 0.7 makes cell 0 non-traversable, and the tie of cell 4 too.
    let strict = OnlineClusterer::from_state(
        ClusterConfig { vote_threshold: 0.7, ..ClusterConfig::default() },
        0.05,
        &m.clusters(),
        0,
    )
    .expect("valid");
    let labels: Vec<Prediction> =
        strict.classify_cells(&x, &cells, 6).expect("valid").iter().map(|v| v.label).collect();
    assert_eq!(labels, vec![NonTraversable, NonTraversable, Unknown, Unknown, NonTraversable, NonTraversable]);
    let err = m.classify_cells(&x, &cells, 5).expect_err("cell 5 is outside");
    assert!(err.to_string().contains("cells[10]"), "{err}");
}

/// A deterministic stream of uniform values in [0, 1) (xorshift64, 24-bit mantissa) from `seed`.
fn uniform_stream(seed: u64) -> impl FnMut() -> f32 {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A deterministic stream of random normalised features (xorshift), with labels.
fn stream(n: usize, seed: u64) -> (Vec<f32>, Vec<bool>) {
    let mut next = uniform_stream(seed);
    let mut x = Vec::with_capacity(n * N_DIMS);
    let mut y = Vec::with_capacity(n);
    for _ in 0..n {
        let class = next() < 0.5;
        let mut f = [0.0f32; N_DIMS];
        for (j, v) in f.iter_mut().enumerate() {
            let bias = if (j % 2 == 0) == class { 2.0 } else { 0.2 };
            *v = next() * next() * bias;
        }
        let hs: f32 = f[..5].iter().sum();
        let ts: f32 = f[5..].iter().sum();
        f[..5].iter_mut().for_each(|v| *v /= hs);
        f[5..].iter_mut().for_each(|v| *v /= ts);
        x.extend_from_slice(&f);
        y.push(class);
    }
    (x, y)
}

#[test]
fn memory_is_bounded_by_the_cap_and_training_is_deterministic() {
    let (x, y) = stream(20_000, 7);
    let mut a = model(50);
    for (row, &label) in x.chunks_exact(N_DIMS).zip(&y) {
        let f: [f32; N_DIMS] = row.try_into().expect("13 values");
        a.update(&f, label).expect("valid");
        assert!(a.n_clusters() <= 50);
    }
    assert!(a.radius() > 0.05, "the cap was reached and r doubled");
    let mut b = model(50);
    // The same rows in two batches give bit-identical clusters.
    b.partial_fit(&x[..7_000 * N_DIMS], &y[..7_000]).expect("valid");
    b.partial_fit(&x[7_000 * N_DIMS..], &y[7_000..]).expect("valid");
    assert_eq!(a, b);
    // Predictions do not depend on the thread count.
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("pool");
    let p1 = one.install(|| a.predict(&x)).expect("valid");
    let p2 = two.install(|| a.predict(&x)).expect("valid");
    assert_eq!(p1, p2);
    // And they separate the two classes of this stream.
    let correct = p1
        .iter()
        .zip(&y)
        .filter(|(p, &t)| p.label == if t { Prediction::Traversable } else { Prediction::NonTraversable })
        .count();
    assert!(correct as f64 > 0.7 * y.len() as f64, "{correct} of {}", y.len());
}

#[test]
fn bad_input_names_the_parameter_and_leaves_the_model_unchanged() {
    let (mut x, y) = stream(10, 1);
    let mut m = model(10);
    m.partial_fit(&x[..5 * N_DIMS], &y[..5]).expect("valid");
    let before = m.clone();
    x[7 * N_DIMS + 3] = f32::NAN;
    let err = m.partial_fit(&x, &y).expect_err("NaN");
    assert!(err.to_string().contains("X[7, 3]"), "{err}");
    assert_eq!(m, before);
    x[7 * N_DIMS + 3] = -0.1;
    assert!(m.partial_fit(&x, &y).expect_err("negative").to_string().contains("X[7, 3]"));
    let err = m.partial_fit(&x[..5 * N_DIMS], &y[..4]).expect_err("labels");
    assert!(matches!(err, CoreError::Shape { ref name, .. } if name == "y"), "{err}");
    let err = m.partial_fit(&x[..14], &y[..1]).expect_err("ragged");
    assert!(matches!(err, CoreError::Shape { ref name, .. } if name == "X"), "{err}");
    assert!(m.predict(&[f32::INFINITY; 13]).expect_err("inf").to_string().contains("X[0, 0]"));
    let mut f = [0.0; N_DIMS];
    f[12] = f32::NAN;
    assert!(m.update(&f, true).expect_err("NaN").to_string().contains("f[12]"));
    assert_eq!(m, before);
    for (config, name) in [
        (ClusterConfig { radius: 0.0, ..ClusterConfig::default() }, "radius"),
        (ClusterConfig { radius: f32::NAN, ..ClusterConfig::default() }, "radius"),
        (ClusterConfig { max_clusters: 0, ..ClusterConfig::default() }, "max_clusters"),
        (ClusterConfig { weight: 1.5, ..ClusterConfig::default() }, "weight"),
        (ClusterConfig { ratio_threshold: -1.0, ..ClusterConfig::default() }, "ratio_threshold"),
        (ClusterConfig { vote_threshold: f32::NAN, ..ClusterConfig::default() }, "vote_threshold"),
        (ClusterConfig { unknown_radius: Some(-1.0), ..ClusterConfig::default() }, "unknown_radius"),
    ] {
        let err = OnlineClusterer::new(config).expect_err(name);
        assert!(err.to_string().starts_with(&format!("invalid {name} =")), "{err}");
    }
}

#[test]
fn from_state_round_trips() {
    let (x, y) = stream(3_000, 3);
    let mut m = model(40);
    m.partial_fit(&x, &y).expect("valid");
    let copy = OnlineClusterer::from_state(*m.config(), m.radius(), &m.clusters(), m.n_seen()).expect("valid");
    assert_eq!(copy.clusters(), m.clusters());
    assert_eq!(copy.predict(&x).expect("valid"), m.predict(&x).expect("valid"));
    let mut too_many = m.clusters();
    too_many.extend(m.clusters());
    assert!(OnlineClusterer::from_state(*m.config(), m.radius(), &too_many, 0).is_err());
}

/// Algorithm 1 and the classifier written the straightforward way: centres as an array of
/// structs, every distance computed with [`chi_square`], a plain linear search. The optimised
/// clusterer (structure of arrays, pruned search) must give the same bits.
struct Reference {
    config: ClusterConfig,
    radius: f32,
    clusters: Vec<Cluster>,
}

impl Reference {
    fn new(config: ClusterConfig) -> Self {
        Reference { config, radius: config.radius, clusters: Vec::new() }
    }

    fn nearest(&self, f: &[f32; N_DIMS]) -> Option<(usize, f32)> {
        let mut best: Option<(usize, f32)> = None;
        for (i, c) in self.clusters.iter().enumerate() {
            let d = chi_square(f, &c.center, self.config.weight);
            if best.is_none_or(|(_, b)| d < b) {
                best = Some((i, d));
            }
        }
        best
    }

    fn update(&mut self, f: &[f32; N_DIMS], traversable: bool) {
        let Some((i, d)) = self.nearest(f) else {
            self.clusters.push(Cluster { center: *f, traversable, count: 1 });
            return;
        };
        if d > self.radius {
            if self.clusters.len() < self.config.max_clusters {
                self.clusters.push(Cluster { center: *f, traversable, count: 1 });
                return;
            }
            while d > self.radius {
                self.radius *= 2.0;
            }
        }
        let c = &mut self.clusters[i];
        if c.traversable == traversable {
            c.count += 1;
            let inv = 1.0 / c.count as f32;
            for (cj, &v) in c.center.iter_mut().zip(f) {
                *cj += (v - *cj) * inv;
            }
        } else {
            c.count -= 1;
            if c.count == 0 {
                self.clusters.remove(i);
            }
        }
    }

    fn distances(&self, f: &[f32; N_DIMS]) -> (f32, f32) {
        let (mut dt, mut dnt) = (f32::INFINITY, f32::INFINITY);
        for c in &self.clusters {
            let d = chi_square(f, &c.center, self.config.weight);
            if c.traversable {
                dt = dt.min(d);
            } else {
                dnt = dnt.min(d);
            }
        }
        (dt, dnt)
    }
}

/// Random 5- and 8-bin histograms, some bins exactly 0, some rows repeated (ties), some tiny.
fn random_histograms(n: usize, seed: u64) -> (Vec<f32>, Vec<bool>) {
    let mut next = uniform_stream(seed);
    let mut x: Vec<f32> = Vec::with_capacity(n * N_DIMS);
    let mut y = Vec::with_capacity(n);
    for i in 0..n {
        let mut f = [0.0f32; N_DIMS];
        for v in f.iter_mut() {
            *v = if next() < 0.3 { 0.0 } else { -(1.0 - next()).ln() };
        }
        let hs: f32 = f[..5].iter().sum::<f32>().max(1e-6);
        let ts: f32 = f[5..].iter().sum::<f32>().max(1e-6);
        f[..5].iter_mut().for_each(|v| *v /= hs);
        f[5..].iter_mut().for_each(|v| *v /= ts);
        if i % 53 == 7 {
            f.iter_mut().for_each(|v| *v *= 1e-20);
        }
        if i % 37 == 5 && i > 0 {
            let prev = x.len() - N_DIMS;
            f.copy_from_slice(&x[prev..]);
        }
        x.extend_from_slice(&f);
        // Mostly label-pure (a rule on two texture bins), one label in ten flipped (step 4).
        y.push((f[5] + f[6] > 0.25) != (next() < 0.1));
    }
    (x, y)
}

#[test]
fn partial_fit_and_predict_equal_the_straightforward_reference_bit_for_bit() {
    for (max_clusters, radius, n, seed) in
        [(7, 0.05, 3_000, 1), (100, 0.05, 6_000, 2), (300, 0.02, 8_000, 3), (1000, 0.01, 8_000, 4)]
    {
        let config = ClusterConfig { max_clusters, radius, ..ClusterConfig::default() };
        let (x, y) = random_histograms(n, seed);
        let mut fast = OnlineClusterer::new(config).expect("valid");
        let mut reference = Reference::new(config);
        for (row, &label) in x.chunks_exact(N_DIMS).zip(&y) {
            let f: [f32; N_DIMS] = row.try_into().expect("13 values");
            fast.update(&f, label).expect("valid");
            reference.update(&f, label);
        }
        assert_eq!(fast.clusters(), reference.clusters, "cap {max_clusters}: centres, labels and counts");
        assert_eq!(fast.radius().to_bits(), reference.radius.to_bits());
        // The searches ran over full models (and, at the small cap, through radius doublings).
        if max_clusters > 7 {
            assert!(fast.n_clusters() > max_clusters / 2, "cap {max_clusters}: {} clusters", fast.n_clusters());
        } else {
            assert!(fast.radius() > radius, "the cap was reached and r doubled");
        }
        let (q, _) = random_histograms(2_000, seed + 100);
        let predictions = fast.predict(&q).expect("valid");
        for (row, p) in q.chunks_exact(N_DIMS).zip(&predictions) {
            let f: [f32; N_DIMS] = row.try_into().expect("13 values");
            let (dt, dnt) = reference.distances(&f);
            assert_eq!((p.d_traversable.to_bits(), p.d_non_traversable.to_bits()), (dt.to_bits(), dnt.to_bits()));
        }
    }
}

#[test]
fn the_bound_never_exceeds_the_distance() {
    use super::distance::{BoundPass, BoundQuery, LANES};
    let (x, _) = random_histograms(4_000, 9);
    let rows: Vec<[f32; N_DIMS]> = x.chunks_exact(N_DIMS).map(|r| r.try_into().expect("13")).collect();
    // Adversarial centres too: identical to a query, all zero, huge values, one-hot.
    let mut centres: Vec<[f32; N_DIMS]> = rows[..400].to_vec();
    centres.push([0.0; N_DIMS]);
    centres.push([MAX_VALUE; N_DIMS]);
    let mut one_hot = [0.0; N_DIMS];
    one_hot[3] = 1.0;
    one_hot[9] = 1.0;
    centres.push(one_hot);
    let mut store = super::centres::Centres::default();
    centres.iter().for_each(|c| store.push(c));
    for weight in [0.0f32, 0.3, 0.7, 1.0] {
        let w = ClusterConfig { weight, ..ClusterConfig::default() }.dim_weights();
        for f in rows[..300].iter().chain(&centres) {
            let query = BoundQuery::new(f, &w);
            let k = centres.len();
            let mut bounds = vec![0.0; k.div_ceil(LANES) * LANES];
            let seed = pulp::Arch::new().dispatch(BoundPass {
                query: &query,
                blocks: store.blocks(),
                len: k,
                bounds: &mut bounds,
            });
            // The seed is the first smallest bound.
            let smallest = bounds.iter().copied().fold(f32::INFINITY, f32::min);
            assert_eq!(seed, bounds.iter().position(|&b| b == smallest).expect("a centre"));
            for (c, &b) in centres.iter().zip(&bounds) {
                let d = chi_square(f, c, weight);
                assert!(b <= d, "bound {b} > distance {d}");
            }
            assert!(bounds[k..].iter().all(|b| b.is_infinite()));
        }
    }
}

#[test]
fn the_search_equals_its_reference_twin_bit_for_bit_at_the_cap() {
    // Uniform histograms fill the cap (pruned search from PRUNE_FROM centres on); the one-division
    // bound and the per-lane seed must leave every step as the two-division search had it.
    for (max_clusters, radius, seed) in [(600, 0.02, 11), (1000, 0.01, 12)] {
        let config = ClusterConfig { max_clusters, radius, ..ClusterConfig::default() };
        let (x, y) = random_histograms(12_000, seed);
        let mut fast = OnlineClusterer::new(config).expect("valid");
        let mut twin = OnlineClusterer::new(config).expect("valid");
        fast.partial_fit(&x, &y).expect("valid");
        twin.partial_fit_reference(&x, &y).expect("valid");
        assert!(fast.n_clusters() >= 512, "cap {max_clusters}: {} clusters", fast.n_clusters());
        assert_eq!(fast, twin, "cap {max_clusters}");
    }
}
