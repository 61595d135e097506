//! [`OnlineClusterer`]: Algorithm 1 over centres stored as structure of arrays, and the
//! classifier of equation 2 (see the module docs of [`crate::cluster`]).

use std::cell::RefCell;

use rayon::prelude::*;

use super::centres::Centres;
use super::distance::{
    check_matrix, check_row, distance_with, BoundPass, BoundQuery, LabelPass, NearestPass, PrunedPass, LANES,
};
use super::reference::nearest_reference;
use super::vote::vote_cells;
use super::{CellVote, ClusterConfig, Prediction, N_DIMS};
use crate::error::CoreError;

/// From this many centres the nearest-centre search is pruned by the bound; below it the
/// exhaustive vector search is faster (measured on this machine: equal at 1,000 centres, the
/// exhaustive one 1.6x faster at 230). Both give the same bits.
const PRUNE_FROM: usize = 512;

std::thread_local! {
    /// Per-thread scratch of one query: the bound of each centre.
    static SCRATCH: RefCell<Vec<f32>> = const { RefCell::new(Vec::new()) };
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

/// The on-line clusterer of Algorithm 1 with its classifier (see the module docs).
///
/// Centres are stored as structure of arrays in chunks of eight (see `centres.rs`) with the sums
/// of their height and texture bins, so the lower bound of the distance from a feature to a
/// chunk of centres is branch-free vector code.
#[derive(Debug, Clone, PartialEq)]
pub struct OnlineClusterer {
    config: ClusterConfig,
    weights: [f32; N_DIMS],
    radius: f32,
    centres: Centres,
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
            centres: Centres::default(),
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
        self.centres.center(i)
    }

    /// The clusters, oldest first.
    pub fn clusters(&self) -> Vec<Cluster> {
        (0..self.n_clusters())
            .map(|i| Cluster { center: self.center(i), traversable: self.traversable[i], count: self.counts[i] })
            .collect()
    }

    /// The exact distance from `f` to centre `i` (the one order of operations, as [`super::chi_square`]).
    #[inline(always)]
    fn exact(&self, f: &[f32; N_DIMS], i: usize) -> f32 {
        distance_with(f, |j| self.centres.get(i, j), &self.weights)
    }

    /// Index and distance of the nearest centre over both labels (ties: the lowest index). Below
    /// [`PRUNE_FROM`] centres an exhaustive vector search ([`NearestPass`]); from there on the
    /// same answer by pruning: pass 1 ([`BoundPass`]) bounds every centre into this thread's
    /// scratch; the exact distance of the centre with the smallest bound is the first best;
    /// pass 2 ([`PrunedPass`]), in index order, takes the exact distances of the chunks holding
    /// a bound that does not exceed the best so far.
    fn nearest(&self, f: &[f32; N_DIMS]) -> Option<(usize, f32)> {
        let k = self.n_clusters();
        if k == 0 {
            return None;
        }
        let blocks = self.centres.blocks();
        if k < PRUNE_FROM {
            let pass = NearestPass { f, w: &self.weights, blocks, len: k };
            return Some(pulp::Arch::new().dispatch(pass));
        }
        let query = BoundQuery::new(f, &self.weights);
        SCRATCH.with_borrow_mut(|bounds| {
            let n = k.div_ceil(LANES) * LANES;
            if bounds.len() < n {
                bounds.resize(n, 0.0);
            }
            let bounds = &mut bounds[..n];
            let arch = pulp::Arch::new();
            let seed = arch.dispatch(BoundPass { query: &query, blocks, len: k, bounds: &mut *bounds });
            let best = (seed, self.exact(f, seed));
            Some(arch.dispatch(PrunedPass { f, w: &self.weights, blocks, bounds, len: k, best }))
        })
    }

    /// `(d_T, d_NT)`: the distances to the nearest centre of each label (`+inf` for an empty
    /// label), by an exhaustive exact search in vector code ([`LabelPass`]).
    fn label_distances(&self, f: &[f32; N_DIMS]) -> (f32, f32) {
        pulp::Arch::new().dispatch(LabelPass {
            f,
            w: &self.weights,
            blocks: self.centres.blocks(),
            traversable: &self.traversable,
        })
    }

    fn push(&mut self, f: &[f32; N_DIMS], traversable: bool) -> Action {
        self.centres.push(f);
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
        self.update_with(f, traversable, Self::nearest)
    }

    /// Algorithm 1 with the nearest-centre search `nearest`.
    #[inline(always)]
    fn update_with(
        &mut self,
        f: &[f32; N_DIMS],
        traversable: bool,
        nearest: impl Fn(&Self, &[f32; N_DIMS]) -> Option<(usize, f32)>,
    ) -> Step {
        self.n_seen += 1;
        // Step 1: no cluster yet.
        let Some((i, d)) = nearest(self, f) else {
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
            let mut c = self.center(i);
            for (c, &v) in c.iter_mut().zip(f) {
                *c += (v - *c) * inv;
            }
            self.centres.set(i, &c);
            self.counts[i] = n;
            Action::Updated(i)
        } else {
            // Step 4: other label within r: one example fewer; remove at zero.
            self.counts[i] -= 1;
            if self.counts[i] == 0 {
                self.centres.remove(i);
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
        let n = check_labelled_rows(x, traversable)?;
        for (row, &label) in x.chunks_exact(N_DIMS).zip(traversable) {
            self.update_unchecked(as_feature(row), label);
        }
        Ok(n)
    }

    /// [`partial_fit`](Self::partial_fit) with the search of `cluster/reference.rs` (the
    /// two-division bound) in place of [`PrunedPass`] from [`PRUNE_FROM`] centres: the
    /// `_reference` twin for the equality test and the bench. Not a stable API.
    #[doc(hidden)]
    pub fn partial_fit_reference(&mut self, x: &[f32], traversable: &[bool]) -> Result<usize, CoreError> {
        let n = check_labelled_rows(x, traversable)?;
        let search = |m: &Self, f: &[f32; N_DIMS]| {
            if m.n_clusters() < PRUNE_FROM {
                m.nearest(f)
            } else {
                nearest_reference(&m.centres, m.n_clusters(), f, &m.weights)
            }
        };
        for (row, &label) in x.chunks_exact(N_DIMS).zip(traversable) {
            self.update_with(as_feature(row), label, search);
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

/// Checks `partial_fit`'s input: whole rows of 13 in `x` and one label a row; returns the rows.
fn check_labelled_rows(x: &[f32], traversable: &[bool]) -> Result<usize, CoreError> {
    let n = check_matrix("X", x)?;
    if traversable.len() != n {
        return Err(CoreError::Shape {
            name: "y".into(),
            got: format!("({},)", traversable.len()),
            expected: format!("({n},) to match X"),
        });
    }
    Ok(n)
}
