//! The on-line traversability clusterer of Kim et al. (seed 003, sections III-D and III-E):
//! Algorithm 1, its weighted chi-square distance, the base classifier `h(f)` of equation 2 and
//! the cell vote `H(g)` of equation 1.
//!
//! # Features
//!
//! A feature is the 13-D patch vector `f = [f_H, f_T]` of section III-F (see
//! [`crate::features::patches`]): indices `0..5` are the height histogram `f_H`
//! ([`N_HEIGHT_BINS`]), indices `5..13` the Laws-texture histogram `f_T`
//! ([`N_TEXTURE_BINS`]). Values must be finite and in `[0, MAX_VALUE]`; each histogram normally
//! sums to 1, but that is not required.
//!
//! # Distance (section III-D)
//!
//! ```text
//! D(f, c_i) = w Σ_{j=1}^{8} (c_i^j - f^j)^2 / (2 (c_i^j + f^j))
//!       + (1 - w) Σ_{j=9}^{13} (c_i^j - f^j)^2 / (2 (c_i^j + f^j))
//! ```
//!
//! **Which part gets `w`.** The paper's sum over `j = 1..8` has eight terms and the text says
//! "we set w = 0.7 because the appearance features have more discriminative characteristics":
//! `w` multiplies the eight *texture* (appearance) bins and `1 - w` the five *height* bins. (The
//! formula's index order, texture first, disagrees with `f ≜ [f_H, f_T]`; the bin counts and the
//! sentence decide.) With `w = 0.7` texture weighs 0.7 and height 0.3. A term whose two values
//! are both 0 is 0. For histograms summing to 1 each sum is at most 1, so `D ∈ [0, 1]`.
//! [`chi_square`] computes it in `f32`.
//!
//! # Algorithm 1, step by step
//!
//! The paper's pseudo-code, and where each line lives in [`OnlineClusterer::update`]:
//!
//! 1. *"For each feature f of a patch on the image, if the number of cluster is zero, then make
//!    new cluster center f."* — `update` is called once per feature ([`OnlineClusterer::partial_fit`]
//!    loops over rows in order). With no cluster, `f` becomes a centre with `f`'s label and count
//!    1 ([`Step::Created`]); nothing else happens for that feature.
//! 2. *"If the number of cluster reaches a given maximum number, then set fixed radius,
//!    r = r × 2. It enforces the criteria of adding new center."* — read as the guard of step 5:
//!    when `f` would become a new centre (its nearest centre is farther than `r`) while the
//!    number of clusters has reached `max_clusters`, `r` doubles, repeatedly, until `f` lies
//!    within `r` of its nearest centre; steps 3-4 then apply to that centre. So a new centre is
//!    never added at the cap and memory is bounded by `max_clusters` (the "finite storage"
//!    of section III-D). `r` never shrinks. [`Step`] reports how many doublings a feature caused.
//!    (Doubling on *every* feature while at the cap, the other reading, would double `r` on each
//!    of the next few features whatever they are, pass the largest possible distance 1 within
//!    five features and freeze the model; and it would still add centres beyond the cap.)
//! 3. *"If the minimum distance between f and a cluster center c_i, D(f, c_i) ≤ r as well as
//!    the label of f and c_i is the same, then update the center of c_i."* — `c_i` is the
//!    nearest centre over *both* label sets (ties: the older centre). The update is the running
//!    mean `c_i ← c_i + (f − c_i) / (n_i + 1)`, `n_i ← n_i + 1`, so a centre is the mean of the
//!    examples it absorbed ([`Step::Updated`]).
//! 4. *"If the label of f and c_i is different, then reduce the number of example in c_i by 1.
//!    If the number of examples in c_i reaches zero, then remove c_i."* — same nearest `c_i`,
//!    within `r`, other label: `n_i ← n_i − 1` ([`Step::Decremented`]), and at zero the
//!    cluster is removed ([`Step::Removed`]; the others keep their order). The feature itself is
//!    not stored: a conflicting example only erodes the cluster it lands in.
//! 5. *"If D(f, c_i) > r, then make new cluster center f."* — below the cap, `f` becomes a new
//!    centre with its label and count 1 ([`Step::Created`]).
//!
//! "Separate sets of clusters are maintained for positive and negative examples": every
//! cluster carries its label, and prediction looks for the nearest centre of each label.
//!
//! # Classifier (section III-E)
//!
//! For a feature `f`, `d_T = D(f, c_T)` and `d_NT = D(f, c_NT)` are the distances to the
//! nearest traversable and non-traversable centres (`+inf` when a set is empty).
//!
//! * **Unknown.** `f` is *unknown* ("sufficiently far from all available training samples",
//!   section IV-C) when `min(d_T, d_NT) > r_unknown`, where `r_unknown` is
//!   [`ClusterConfig::unknown_radius`] or, when that is `None`, the current radius `r` of
//!   Algorithm 1 (the radius within which a feature would join a cluster). With no cluster at
//!   all every feature is unknown.
//! * **Equation 2**, `h(f) = I[d_NT / d_T ≥ θ']` with `θ'` = [`ClusterConfig::ratio_threshold`],
//!   evaluated as `d_NT ≥ θ' d_T` (no division; `d_T = 0` gives 1, and so does
//!   `d_T = d_NT = 0`). A known feature is traversable iff `h(f) = 1`.
//! * **Score** for ROC curves: `s = (d_NT − d_T) / (d_NT + d_T)` in `[−1, 1]`, +1 when only
//!   traversable clusters exist, −1 when only non-traversable ones do, 0 when both distances are
//!   0 or no cluster exists. `s` is a monotone function of the ratio `q = d_NT / d_T`
//!   (`s = (q − 1)/(q + 1)`), so thresholding `s` at `(θ' − 1)/(θ' + 1)` is equation 2
//!   (up to rounding), and sweeping it sweeps `θ'`.
//! * **Equation 1**, `H(g) = I[(Σ_i h(f_i)) / n ≥ θ]` with `θ` =
//!   [`ClusterConfig::vote_threshold`], over the features of cell `g` ([`OnlineClusterer::classify_cells`]).
//!   Unknown features abstain: `n` counts the cell's *known* features only, and a cell with no
//!   known feature (including a cell that received none) is unknown. Otherwise the cell is
//!   traversable iff `n_T ≥ θ n` (so with `θ = 0.5` a tie is traversable).
//!
//! # Determinism and speed
//!
//! Training is sequential in row order and bit-reproducible. Prediction is parallel over rows
//! (rayon) and each row's result is independent of the thread count. The nearest-centre search
//! is a linear scan over at most `max_clusters` centres stored by dimension, in blocks of 64
//! that the compiler vectorises; see `benches/cluster.rs`.

use rayon::prelude::*;

use crate::error::CoreError;

/// Bins of the height histogram `f_H`: feature indices `0..5`.
pub const N_HEIGHT_BINS: usize = 5;
/// Bins of the Laws-texture histogram `f_T`: feature indices `5..13`.
pub const N_TEXTURE_BINS: usize = 8;
/// Dimensions of a feature: 13.
pub const N_DIMS: usize = N_HEIGHT_BINS + N_TEXTURE_BINS;
/// Clusters per block of the vectorised nearest-centre search.
const BLOCK: usize = 64;

/// Parameters of the clusterer and classifier (defaults: the paper's where it gives them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterConfig {
    /// Initial radius `r` of Algorithm 1 (the paper: 0.05). In `(0, inf)`.
    pub radius: f32,
    /// The cap on the number of clusters (both labels together), at least 1.
    pub max_clusters: usize,
    /// Weight `w` of the texture part of the distance; `1 - w` weighs the height part (the
    /// paper: 0.7). In `[0, 1]`.
    pub weight: f32,
    /// `θ'` of equation 2: a feature is traversable iff `d_NT ≥ θ' d_T`. In `(0, inf)`; 1 means
    /// the nearer label wins.
    pub ratio_threshold: f32,
    /// `θ` of equation 1: a cell is traversable iff at least this fraction of its known features
    /// is. In `[0, 1]`.
    pub vote_threshold: f32,
    /// Distance beyond which a feature is unknown; `None`: the current radius of Algorithm 1.
    pub unknown_radius: Option<f32>,
}

impl Default for ClusterConfig {
    fn default() -> Self {
        ClusterConfig {
            radius: 0.05,
            max_clusters: 1000,
            weight: 0.7,
            ratio_threshold: 1.0,
            vote_threshold: 0.5,
            unknown_radius: None,
        }
    }
}

impl ClusterConfig {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), CoreError> {
        let positive = |name: &str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(CoreError::invalid(name, v, "must be finite and > 0"))
            }
        };
        let unit = |name: &str, v: f32| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(CoreError::invalid(name, v, "must be in [0, 1]"))
            }
        };
        positive("radius", self.radius)?;
        if self.max_clusters == 0 {
            return Err(CoreError::invalid("max_clusters", self.max_clusters, "must be at least 1"));
        }
        unit("weight", self.weight)?;
        positive("ratio_threshold", self.ratio_threshold)?;
        unit("vote_threshold", self.vote_threshold)?;
        if let Some(r) = self.unknown_radius {
            if !(r.is_finite() && r >= 0.0) {
                return Err(CoreError::invalid("unknown_radius", r, "must be finite and >= 0, or None"));
            }
        }
        Ok(())
    }

    /// Per-dimension factors: `(1 - w) / 2` on the height bins, `w / 2` on the texture bins.
    fn dim_weights(&self) -> [f32; N_DIMS] {
        let mut w = [0.0; N_DIMS];
        for (j, v) in w.iter_mut().enumerate() {
            *v = if j < N_HEIGHT_BINS { (1.0 - self.weight) * 0.5 } else { self.weight * 0.5 };
        }
        w
    }
}

/// A feature's traversability: the three answers of the classifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Prediction {
    /// `h(f) = 1` (or `H(g) = 1` for a cell).
    Traversable,
    /// `h(f) = 0` (or `H(g) = 0`).
    NonTraversable,
    /// Far from every cluster (or a cell without a known feature).
    Unknown,
}

impl Prediction {
    /// The integer code used by the Python layer: 1 traversable, 0 non-traversable, -1 unknown.
    pub fn code(self) -> i8 {
        match self {
            Prediction::Traversable => 1,
            Prediction::NonTraversable => 0,
            Prediction::Unknown => -1,
        }
    }
}

/// What Algorithm 1 did with one feature.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Step {
    /// The action (steps 1 and 3-5).
    pub action: Action,
    /// How many times step 2 doubled the radius for this feature.
    pub doublings: u32,
}

/// The action of Algorithm 1 on one feature; indices are into the clusters *before* the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Steps 1 or 5: the feature became a new centre (at this index, the last).
    Created(usize),
    /// Step 3: the nearest centre (same label, within r) moved toward the feature.
    Updated(usize),
    /// Step 4: the nearest centre (other label, within r) lost one example.
    Decremented(usize),
    /// Step 4: ... and reached zero examples, so it was removed.
    Removed(usize),
}

/// One cluster: its centre, label and number of examples.
#[derive(Debug, Clone, PartialEq)]
pub struct Cluster {
    /// The centre, 13 values.
    pub center: [f32; N_DIMS],
    /// `true`: traversable (positive) example set.
    pub traversable: bool,
    /// Examples it holds (at least 1).
    pub count: u32,
}

/// The distance to the nearest centre of each label and the classifier's answer for one feature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeaturePrediction {
    /// Traversable, non-traversable or unknown.
    pub label: Prediction,
    /// `s = (d_NT − d_T) / (d_NT + d_T)` in `[−1, 1]` (see the module docs).
    pub score: f32,
    /// `d_T`, `+inf` without traversable clusters.
    pub d_traversable: f32,
    /// `d_NT`, `+inf` without non-traversable clusters.
    pub d_non_traversable: f32,
}

/// The vote of one cell (equation 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellVote {
    /// `H(g)`, or unknown without a known feature.
    pub label: Prediction,
    /// Known features predicted traversable.
    pub n_traversable: u32,
    /// Known features (the `n` of equation 1).
    pub n_known: u32,
    /// All features assigned to the cell, unknown ones included.
    pub n_features: u32,
}

/// The weighted chi-square distance `D(f, c)` of section III-D between two 13-D features
/// (`weight` = `w` on the texture bins `5..13`, `1 - w` on the height bins `0..5`), summed in
/// index order exactly as the clusterer sums it.
pub fn chi_square(f: &[f32; N_DIMS], c: &[f32; N_DIMS], weight: f32) -> f32 {
    let w = ClusterConfig { weight, ..ClusterConfig::default() }.dim_weights();
    let mut acc = 0.0f32;
    for ((&a, &b), &wj) in f.iter().zip(c).zip(&w) {
        acc += term(a, b, wj);
    }
    acc
}

/// `w (a − b)^2 / (a + b)`, 0 where `a + b = 0` (inputs are non-negative).
#[inline(always)]
fn term(a: f32, b: f32, w: f32) -> f32 {
    let d = a - b;
    w * d * d / (a + b).max(f32::MIN_POSITIVE)
}

/// Largest accepted feature value (histogram bins are at most 1; the bound keeps distances finite).
pub const MAX_VALUE: f32 = 1.0e4;

/// Checks a row of a feature matrix: finite and in `[0, MAX_VALUE]`.
fn check_row(name: &str, row_index: usize, row: &[f32]) -> Result<(), CoreError> {
    for (j, &v) in row.iter().enumerate() {
        if !(0.0..=MAX_VALUE).contains(&v) {
            return Err(CoreError::invalid(
                format!("{name}[{row_index}, {j}]"),
                v,
                format!("must be finite and in [0, {MAX_VALUE}]"),
            ));
        }
    }
    Ok(())
}

/// Checks that `x` holds whole rows of 13 and returns the number of rows.
fn check_matrix(name: &str, x: &[f32]) -> Result<usize, CoreError> {
    if !x.len().is_multiple_of(N_DIMS) {
        return Err(CoreError::Shape {
            name: name.into(),
            got: format!("({},)", x.len()),
            expected: format!("(n * {N_DIMS},)"),
        });
    }
    let n = x.len() / N_DIMS;
    for (i, row) in x.chunks_exact(N_DIMS).enumerate() {
        check_row(name, i, row)?;
    }
    Ok(n)
}

/// The on-line clusterer of Algorithm 1 with its classifier (see the module docs).
///
/// Centres are stored by dimension (13 columns of `n_clusters` values), so the distance from a
/// feature to a block of centres is a loop over contiguous values that the compiler vectorises.
#[derive(Debug, Clone, PartialEq)]
pub struct OnlineClusterer {
    config: ClusterConfig,
    weights: [f32; N_DIMS],
    radius: f32,
    columns: [Vec<f32>; N_DIMS],
    traversable: Vec<bool>,
    counts: Vec<u32>,
    n_seen: u64,
}

impl OnlineClusterer {
    /// An empty clusterer (no cluster, radius = `config.radius`).
    pub fn new(config: ClusterConfig) -> Result<Self, CoreError> {
        config.validate()?;
        Ok(OnlineClusterer {
            config,
            weights: config.dim_weights(),
            radius: config.radius,
            columns: std::array::from_fn(|_| Vec::new()),
            traversable: Vec::new(),
            counts: Vec::new(),
            n_seen: 0,
        })
    }

    /// A clusterer in a saved state: `radius` (the current, possibly doubled, radius), the
    /// clusters in order and the number of features seen so far.
    pub fn from_state(
        config: ClusterConfig,
        radius: f32,
        clusters: &[Cluster],
        n_seen: u64,
    ) -> Result<Self, CoreError> {
        let mut model = OnlineClusterer::new(config)?;
        if !(radius.is_finite() && radius >= config.radius) {
            return Err(CoreError::invalid(
                "radius_",
                radius,
                format!("must be finite and >= radius = {}", config.radius),
            ));
        }
        if clusters.len() > config.max_clusters {
            return Err(CoreError::invalid(
                "n_clusters",
                clusters.len(),
                format!("must be at most max_clusters = {}", config.max_clusters),
            ));
        }
        model.radius = radius;
        for (i, c) in clusters.iter().enumerate() {
            check_row("cluster_centers", i, &c.center)?;
            if c.count == 0 {
                return Err(CoreError::invalid(format!("cluster_counts[{i}]"), 0, "must be at least 1"));
            }
            model.push(&c.center, c.traversable);
            model.counts[i] = c.count;
        }
        model.n_seen = n_seen;
        Ok(model)
    }

    /// The configuration.
    pub fn config(&self) -> &ClusterConfig {
        &self.config
    }

    /// The current radius `r` (the initial one times 2^doublings).
    pub fn radius(&self) -> f32 {
        self.radius
    }

    /// Number of clusters (both labels), at most `max_clusters`.
    pub fn n_clusters(&self) -> usize {
        self.counts.len()
    }

    /// Number of clusters of each label: `(traversable, non_traversable)`.
    pub fn n_clusters_by_label(&self) -> (usize, usize) {
        let t = self.traversable.iter().filter(|&&t| t).count();
        (t, self.traversable.len() - t)
    }

    /// Features given to [`update`](Self::update) or [`partial_fit`](Self::partial_fit) so far.
    pub fn n_seen(&self) -> u64 {
        self.n_seen
    }

    /// The centre of cluster `i`.
    fn center(&self, i: usize) -> [f32; N_DIMS] {
        std::array::from_fn(|j| self.columns[j][i])
    }

    /// The clusters, oldest first.
    pub fn clusters(&self) -> Vec<Cluster> {
        (0..self.n_clusters())
            .map(|i| Cluster { center: self.center(i), traversable: self.traversable[i], count: self.counts[i] })
            .collect()
    }

    /// Distances from `f` to centres `start .. start + out.len()` (at most [`BLOCK`]), summed in
    /// index order `j = 0..13` like [`chi_square`].
    #[inline(always)]
    fn block_distances(&self, f: &[f32; N_DIMS], start: usize, out: &mut [f32]) {
        let n = out.len();
        out.fill(0.0);
        for ((&fj, &wj), column) in f.iter().zip(&self.weights).zip(&self.columns) {
            for (acc, &c) in out.iter_mut().zip(&column[start..start + n]) {
                *acc += term(fj, c, wj);
            }
        }
    }

    /// Index and distance of the nearest centre over both labels (ties: the lowest index).
    fn nearest(&self, f: &[f32; N_DIMS]) -> Option<(usize, f32)> {
        self.fold_blocks(f, None, |mut best: Option<(usize, f32)>, start, distances| {
            for (t, &d) in distances.iter().enumerate() {
                if best.is_none_or(|(_, b)| d < b) {
                    best = Some((start + t, d));
                }
            }
            best
        })
    }

    /// `(d_T, d_NT)`: the distances to the nearest centre of each label.
    fn label_distances(&self, f: &[f32; N_DIMS]) -> (f32, f32) {
        self.fold_blocks(f, (f32::INFINITY, f32::INFINITY), |(mut dt, mut dnt), start, distances| {
            for (&d, &t) in distances.iter().zip(&self.traversable[start..start + distances.len()]) {
                if t {
                    dt = dt.min(d);
                } else {
                    dnt = dnt.min(d);
                }
            }
            (dt, dnt)
        })
    }

    /// Folds `step(acc, start, distances)` over consecutive blocks of centres in index order,
    /// with the distances from `f` to centres `start..start + distances.len()` (the hot loop of
    /// both queries above; the accumulator is passed by value so it stays in registers).
    #[inline(always)]
    fn fold_blocks<A>(&self, f: &[f32; N_DIMS], init: A, mut step: impl FnMut(A, usize, &[f32]) -> A) -> A {
        let mut buffer = [0.0f32; BLOCK];
        let k = self.n_clusters();
        let (mut acc, mut start) = (init, 0);
        while start < k {
            let n = BLOCK.min(k - start);
            let out = &mut buffer[..n];
            self.block_distances(f, start, out);
            acc = step(acc, start, out);
            start += n;
        }
        acc
    }

    fn push(&mut self, f: &[f32; N_DIMS], traversable: bool) -> Action {
        for (column, &v) in self.columns.iter_mut().zip(f) {
            column.push(v);
        }
        self.traversable.push(traversable);
        self.counts.push(1);
        Action::Created(self.counts.len() - 1)
    }

    /// Algorithm 1 on one feature with its label (`true`: traversable). Validates `f` (finite,
    /// in `[0, MAX_VALUE]`) and leaves the model unchanged on error.
    pub fn update(&mut self, f: &[f32; N_DIMS], traversable: bool) -> Result<Step, CoreError> {
        check_row("f", 0, f).map_err(|e| match e {
            CoreError::InvalidParameter { name, value, reason } => {
                CoreError::InvalidParameter { name: name.replacen("f[0, ", "f[", 1), value, reason }
            }
            other => other,
        })?;
        Ok(self.update_unchecked(f, traversable))
    }

    fn update_unchecked(&mut self, f: &[f32; N_DIMS], traversable: bool) -> Step {
        self.n_seen += 1;
        // Step 1: no cluster yet.
        let Some((i, d)) = self.nearest(f) else {
            return Step { action: self.push(f, traversable), doublings: 0 };
        };
        let mut doublings = 0;
        if d > self.radius {
            if self.n_clusters() < self.config.max_clusters {
                // Step 5: far from every centre, room for one more.
                return Step { action: self.push(f, traversable), doublings };
            }
            // Step 2: at the cap, r = 2 r until f is within r of its nearest centre.
            while d > self.radius {
                self.radius *= 2.0;
                doublings += 1;
            }
        }
        let action = if self.traversable[i] == traversable {
            // Step 3: same label within r: running mean.
            let n = self.counts[i] + 1;
            let inv = 1.0 / n as f32;
            for (column, &v) in self.columns.iter_mut().zip(f) {
                let c = &mut column[i];
                *c += (v - *c) * inv;
            }
            self.counts[i] = n;
            Action::Updated(i)
        } else {
            // Step 4: other label within r: one example fewer; remove at zero.
            self.counts[i] -= 1;
            if self.counts[i] == 0 {
                for column in &mut self.columns {
                    column.remove(i);
                }
                self.traversable.remove(i);
                self.counts.remove(i);
                Action::Removed(i)
            } else {
                Action::Decremented(i)
            }
        };
        Step { action, doublings }
    }

    /// Algorithm 1 over the rows of `x` (row-major, 13 values a row) in order, with
    /// `traversable[i]` the label of row `i`. All rows are validated first, so on error the
    /// model is unchanged. Returns the number of rows.
    pub fn partial_fit(&mut self, x: &[f32], traversable: &[bool]) -> Result<usize, CoreError> {
        let n = check_matrix("X", x)?;
        if traversable.len() != n {
            return Err(CoreError::Shape {
                name: "y".into(),
                got: format!("({},)", traversable.len()),
                expected: format!("({n},) to match X"),
            });
        }
        for (row, &label) in x.chunks_exact(N_DIMS).zip(traversable) {
            self.update_unchecked(as_feature(row), label);
        }
        Ok(n)
    }

    fn predict_feature(&self, f: &[f32; N_DIMS]) -> FeaturePrediction {
        let (dt, dnt) = self.label_distances(f);
        let unknown_radius = self.config.unknown_radius.unwrap_or(self.radius);
        let score = match (dt.is_finite(), dnt.is_finite()) {
            (false, false) => 0.0,
            (true, false) => 1.0,
            (false, true) => -1.0,
            (true, true) => {
                let sum = dnt + dt;
                if sum > 0.0 {
                    (dnt - dt) / sum
                } else {
                    0.0
                }
            }
        };
        let label = if dt.min(dnt) > unknown_radius || (dt.is_infinite() && dnt.is_infinite()) {
            Prediction::Unknown
        } else if dnt >= self.config.ratio_threshold * dt {
            Prediction::Traversable
        } else {
            Prediction::NonTraversable
        };
        FeaturePrediction { label, score, d_traversable: dt, d_non_traversable: dnt }
    }

    /// The classifier's answer for one feature (validated).
    pub fn predict_one(&self, f: &[f32; N_DIMS]) -> Result<FeaturePrediction, CoreError> {
        check_row("f", 0, f)?;
        Ok(self.predict_feature(f))
    }

    /// The classifier's answer for each row of `x` (row-major, 13 a row), in parallel over rows.
    pub fn predict(&self, x: &[f32]) -> Result<Vec<FeaturePrediction>, CoreError> {
        check_matrix("X", x)?;
        Ok(x.par_chunks_exact(N_DIMS).with_min_len(256).map(|row| self.predict_feature(as_feature(row))).collect())
    }

    /// Equation 1 for cells `0..n_cells`: `cells[i]` is the cell of row `i` of `x` (a negative
    /// id means "outside the map": the row is ignored). Returns one vote per cell.
    pub fn classify_cells(&self, x: &[f32], cells: &[i64], n_cells: usize) -> Result<Vec<CellVote>, CoreError> {
        let n = check_matrix("X", x)?;
        if cells.len() != n {
            return Err(CoreError::Shape {
                name: "cells".into(),
                got: format!("({},)", cells.len()),
                expected: format!("({n},) to match X"),
            });
        }
        for (i, &c) in cells.iter().enumerate() {
            if c >= 0 && c as u64 >= n_cells as u64 {
                return Err(CoreError::invalid(
                    format!("cells[{i}]"),
                    c,
                    format!("must be < n_cells = {n_cells} (or negative: ignored)"),
                ));
            }
        }
        let predictions = self.predict(x)?;
        Ok(vote_cells(&predictions, cells, n_cells, self.config.vote_threshold))
    }
}

/// A row of exactly 13 values as a feature.
#[inline]
fn as_feature(row: &[f32]) -> &[f32; N_DIMS] {
    // chunks_exact(N_DIMS) guarantees the length.
    row.try_into().unwrap_or(&[0.0; N_DIMS])
}

/// Equation 1 given per-feature predictions (see [`OnlineClusterer::classify_cells`]); cell ids
/// must be `< n_cells` or negative (ignored).
pub fn vote_cells(
    predictions: &[FeaturePrediction],
    cells: &[i64],
    n_cells: usize,
    vote_threshold: f32,
) -> Vec<CellVote> {
    let mut votes = vec![CellVote { label: Prediction::Unknown, n_traversable: 0, n_known: 0, n_features: 0 }; n_cells];
    for (p, &c) in predictions.iter().zip(cells) {
        let Ok(c) = usize::try_from(c) else { continue };
        let Some(v) = votes.get_mut(c) else { continue };
        v.n_features += 1;
        match p.label {
            Prediction::Traversable => {
                v.n_traversable += 1;
                v.n_known += 1;
            }
            Prediction::NonTraversable => v.n_known += 1,
            Prediction::Unknown => {}
        }
    }
    for v in &mut votes {
        v.label = if v.n_known == 0 {
            Prediction::Unknown
        } else if f64::from(v.n_traversable) >= f64::from(vote_threshold) * f64::from(v.n_known) {
            Prediction::Traversable
        } else {
            Prediction::NonTraversable
        };
    }
    votes
}

#[cfg(test)]
mod tests;
