//! The weighted chi-square distance of section III-D, its per-block lower bound, and the
//! validation of feature rows.
//!
//! # Exact distance
//!
//! `D(f, c) = Σ_j w_j (f_j − c_j)^2 / (f_j + c_j)` with `w_j = (1 − w) / 2` on the five height
//! bins and `w / 2` on the eight texture bins, each term computed as
//! `w_j d d / max(f_j + c_j, f32::MIN_POSITIVE)` (0 where both values are 0: no branch) and
//! summed in index order `j = 0..13`, in `f32`. Every caller ([`chi_square`], the clusterer's
//! nearest-centre search and its predictions) computes it this one way, so they agree bit for
//! bit.
//!
//! # Lower bound (why the search can skip most divisions)
//!
//! Thirteen divisions per centre dominate a search over a full model (a vector division costs
//! several cycles even on 8 lanes). Cauchy-Schwarz gives, for each histogram group `G` (height,
//! texture) with `s_j = max(f_j + c_j, MIN_POSITIVE)`,
//!
//! ```text
//! Σ_{j∈G} d_j^2 / s_j  ≥  (Σ_{j∈G} |d_j|)^2 / Σ_{j∈G} s_j
//! ```
//!
//! so `L = W_H A_H^2 / S_H + W_T A_T^2 / S_T ≤ D` with `A` the L1 distance of the group and
//! `S = Σ f_j + Σ c_j` (padded by `1e-18`, more than the `16 MIN_POSITIVE` of the `max`), where `Σ c_j` is stored per centre,
//! and `A = S − 2 Σ min(f_j, c_j)`: per centre 13 mins and additions and 1 division. In `f32`,
//! `D` and `L` each carry a relative rounding error of at most about 30 ulp (3e-6) and an
//! absolute one below 1e-17 (terms whose values are below 1e-19 underflow), and `A` an absolute
//! one below 34 ulp of `S`; the bound takes `1e-5 S` off `A` and returns
//! `L (1 − 1e-4) − 1e-16`, which is therefore never above the `f32` value of `D`
//! (`tests::the_bound_never_exceeds_the_distance` checks it on random and adversarial data). A
//! centre whose bound exceeds the best distance found so far cannot be nearer, and skipping it
//! changes no result.

use super::centres::{STRIDE, SUM_H, SUM_T};
use super::N_DIMS;
use crate::error::CoreError;
use crate::features::patches::N_HEIGHT_BINS;

/// Relative safety margin of the bound (far above its worst rounding error, 3e-6).
const BOUND_RELATIVE_MARGIN: f32 = 1.0e-4;
/// Absolute safety margin of the bound (above the underflow error of 13 terms, 1e-17).
const BOUND_ABSOLUTE_MARGIN: f32 = 1.0e-16;

/// Largest accepted feature value (histogram bins are at most 1; the bound keeps distances finite).
pub const MAX_VALUE: f32 = 1.0e4;

/// `w (a − b)^2 / (a + b)`, 0 where `a + b = 0` (inputs are non-negative).
#[inline(always)]
pub(crate) fn term(a: f32, b: f32, w: f32) -> f32 {
    let d = a - b;
    w * d * d / (a + b).max(f32::MIN_POSITIVE)
}

/// The weighted chi-square distance `D(f, c)` of section III-D between two 13-D features
/// (`weight` = `w` on the texture bins `5..13`, `1 - w` on the height bins `0..5`), summed in
/// index order exactly as the clusterer sums it.
pub fn chi_square(f: &[f32; N_DIMS], c: &[f32; N_DIMS], weight: f32) -> f32 {
    let w = super::ClusterConfig { weight, ..super::ClusterConfig::default() }.dim_weights();
    distance_with(f, |j| c[j], &w)
}

/// `D(f, c)` with per-dimension weights, `c_j = center(j)`: the one order of operations.
#[inline(always)]
pub(crate) fn distance_with(f: &[f32; N_DIMS], center: impl Fn(usize) -> f32, w: &[f32; N_DIMS]) -> f32 {
    let mut acc = 0.0f32;
    for (j, (&a, &wj)) in f.iter().zip(w).enumerate() {
        acc += term(a, center(j), wj);
    }
    acc
}

/// Sums of a feature's (or centre's) height and texture bins.
#[inline(always)]
pub(crate) fn group_sums(v: &[f32; N_DIMS]) -> (f32, f32) {
    let h: f32 = v[..N_HEIGHT_BINS].iter().sum();
    let t: f32 = v[N_HEIGHT_BINS..].iter().sum();
    (h, t)
}

/// The feature side of the bound: the feature, its group sums and the two group weights.
pub(crate) struct BoundQuery<'a> {
    pub f: &'a [f32; N_DIMS],
    pub sum_h: f32,
    pub sum_t: f32,
    pub w_h: f32,
    pub w_t: f32,
}

impl<'a> BoundQuery<'a> {
    pub fn new(f: &'a [f32; N_DIMS], w: &[f32; N_DIMS]) -> Self {
        let (sum_h, sum_t) = group_sums(f);
        BoundQuery { f, sum_h, sum_t, w_h: w[0], w_t: w[N_DIMS - 1] }
    }

    /// The bound from the group sums of `min(f_j, c_j)` and of the centre's bins. The L1
    /// distance of a group is `Σ f + Σ c − 2 Σ min(f, c)` (one min and one add per bin instead
    /// of a subtraction, an absolute value and an add); its cancellation error, at most about
    /// 34 ulp of the group sum, is taken off first so the result stays a lower bound. One
    /// division per centre: `1 / (S_H' S_T')` times `S_T'` is `1 / S_H'` (and the other way
    /// round), where `S' = S + BOUND_PAD` keeps the product normal; the few ulp this adds are
    /// far inside the relative margin.
    #[inline(always)]
    fn bound(&self, min_h: f32, min_t: f32, center_h: f32, center_t: f32) -> f32 {
        let (s_h, s_t) = (self.sum_h + center_h, self.sum_t + center_t);
        let a_h = (s_h - 2.0 * min_h - L1_MARGIN * s_h).max(0.0);
        let a_t = (s_t - 2.0 * min_t - L1_MARGIN * s_t).max(0.0);
        let (den_h, den_t) = (s_h + BOUND_PAD, s_t + BOUND_PAD);
        let inv = 1.0 / (den_h * den_t);
        let l = self.w_h * a_h * a_h * (den_t * inv) + self.w_t * a_t * a_t * (den_h * inv);
        l * (1.0 - BOUND_RELATIVE_MARGIN) - BOUND_ABSOLUTE_MARGIN
    }
}

/// Added to each group sum in the bound's denominators: at least the `16 MIN_POSITIVE` that the
/// per-term `max(f_j + c_j, MIN_POSITIVE)` can add, and large enough that the product of the
/// two padded sums (at least `1e-36`) is a normal `f32`. A larger denominator only lowers the
/// bound; the terms it multiplies are then at most `1e18` times a rounding error of `1e-45`,
/// far below the absolute margin.
const BOUND_PAD: f32 = 1.0e-18;

/// Relative error allowance of an L1 distance computed from sums (above 34 ulp = 2e-6).
const L1_MARGIN: f32 = 1.0e-5;

/// Centres per chunk of the bound kernel: one 256-bit vector of `f32` (AVX2), two of SSE2.
pub(crate) const LANES: usize = 8;

/// Pass 1 of the pruned nearest-centre search: the lower bound of `D(f, c_i)` of every centre
/// into `bounds` (`+inf` past the last centre), and the index of the smallest bound (ties: the
/// lowest index), whose exact distance is the search's first best. A per-lane running minimum
/// replaces a per-chunk horizontal one (pass 2 tests a chunk with one vector comparison).
///
/// Run through [`pulp::Arch::dispatch`], so the same branch-free code is compiled for AVX2 (8
/// lanes) where the CPU has it and for the x86-64 baseline (SSE2, 4 lanes) otherwise; both give
/// the same bits (no fused or reordered operations).
pub(crate) struct BoundPass<'a> {
    pub query: &'a BoundQuery<'a>,
    /// The centres' blocks (see `centres.rs`), `len.div_ceil(LANES)` of them.
    pub blocks: &'a [f32],
    /// Number of centres.
    pub len: usize,
    /// One bound per lane of every block.
    pub bounds: &'a mut [f32],
}

impl pulp::WithSimd for BoundPass<'_> {
    type Output = usize;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let BoundPass { query: q, blocks, len, bounds } = self;
        for (block, out) in blocks.chunks_exact(STRIDE).zip(bounds.chunks_exact_mut(LANES)) {
            let (Some(block), Some(out)) = (block.first_chunk::<STRIDE>(), out.first_chunk_mut::<LANES>()) else {
                continue;
            };
            *out = chunk_bounds(q, block);
        }
        // Lanes past the last centre never qualify.
        for b in bounds.iter_mut().skip(len) {
            *b = f32::INFINITY;
        }
        // Per-lane minima and the chunk they are in (strict: the earlier chunk wins a tie).
        let mut lane_min = [f32::INFINITY; LANES];
        let mut lane_chunk = [0u32; LANES];
        for (c, b) in bounds.chunks_exact(LANES).enumerate() {
            for t in 0..LANES {
                let better = b[t] < lane_min[t];
                lane_min[t] = if better { b[t] } else { lane_min[t] };
                lane_chunk[t] = if better { c as u32 } else { lane_chunk[t] };
            }
        }
        let mut seed = (0usize, f32::INFINITY);
        for t in 0..LANES {
            let i = lane_chunk[t] as usize * LANES + t;
            if lane_min[t] < seed.1 || (lane_min[t] == seed.1 && i < seed.0) {
                seed = (i, lane_min[t]);
            }
        }
        seed.0.min(len.saturating_sub(1))
    }
}

/// Pass 2 of the pruned nearest-centre search: from `best` (the seed and its exact distance),
/// in chunk order, the exact distances of every chunk that holds a centre whose bound does not
/// exceed the best so far; returns the nearest centre (ties: the lowest index). Every centre at
/// the final best distance has its bound at or below every best on the way, so it is visited:
/// the answer is the exhaustive search's. Dispatched like [`BoundPass`].
pub(crate) struct PrunedPass<'a> {
    pub f: &'a [f32; N_DIMS],
    pub w: &'a [f32; N_DIMS],
    pub blocks: &'a [f32],
    /// Pass 1's bounds, one per lane of every block (`+inf` past the last centre).
    pub bounds: &'a [f32],
    /// Number of centres.
    pub len: usize,
    pub best: (usize, f32),
}

impl pulp::WithSimd for PrunedPass<'_> {
    type Output = (usize, f32);

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let PrunedPass { f, w, blocks, bounds, len, mut best } = self;
        for (c, (block, b)) in blocks.chunks_exact(STRIDE).zip(bounds.chunks_exact(LANES)).enumerate() {
            // One vector comparison and one branch per chunk: most chunks hold no candidate; a
            // chunk that does gets its eight exact distances at once.
            let mut candidates = 0u32;
            for &v in b {
                candidates |= u32::from(v <= best.1);
            }
            if candidates == 0 {
                continue;
            }
            let base = c * LANES;
            let exact = chunk_distances(f, w, block);
            // Most candidate chunks hold nothing at or below the best: one more vector
            // comparison skips the per-lane scalar updates.
            let mut improves = 0u32;
            for (t, &d) in exact.iter().enumerate() {
                improves |= u32::from(d <= best.1 && base + t < len);
            }
            if improves == 0 {
                continue;
            }
            for (t, &d) in exact.iter().enumerate().take(len.saturating_sub(base)) {
                let i = base + t;
                if d < best.1 || (d == best.1 && i < best.0) {
                    best = (i, d);
                }
            }
        }
        best
    }
}

/// The bounds of the eight centres of one block: fixed offsets and fixed accumulators, so the
/// loops unroll into one vector operation per dimension (two on SSE2).
#[inline(always)]
fn chunk_bounds(q: &BoundQuery<'_>, block: &[f32; STRIDE]) -> [f32; LANES] {
    // One accumulator per group, each a fixed local (a pointer chosen per dimension would keep
    // the accumulators in memory and the lanes scalar).
    let mut min_h = [0.0f32; LANES];
    for j in 0..N_HEIGHT_BINS {
        let Some(row) = block[j * LANES..].first_chunk::<LANES>() else { continue };
        min_h = add_lanes(&min_h, &min_lanes(q.f[j], row));
    }
    let mut min_t = [0.0f32; LANES];
    for j in N_HEIGHT_BINS..N_DIMS {
        let Some(row) = block[j * LANES..].first_chunk::<LANES>() else { continue };
        min_t = add_lanes(&min_t, &min_lanes(q.f[j], row));
    }
    let (Some(sum_h), Some(sum_t)) = (block[SUM_H..].first_chunk::<LANES>(), block[SUM_T..].first_chunk::<LANES>())
    else {
        return [f32::INFINITY; LANES];
    };
    std::array::from_fn(|t| q.bound(min_h[t], min_t[t], sum_h[t], sum_t[t]))
}

/// The exact distances `D(f, c)` to the eight centres of one block, each lane summed term by term
/// in index order exactly as [`distance_with`] sums one centre (lanes past the last centre hold
/// the distance to a zero centre; callers skip them). Vector divisions, eight centres at a time:
/// pass 2 uses it on every chunk that holds a candidate.
#[inline(always)]
pub(crate) fn chunk_distances(f: &[f32; N_DIMS], w: &[f32; N_DIMS], block: &[f32]) -> [f32; LANES] {
    let mut acc = [0.0f32; LANES];
    for (j, (&fj, &wj)) in f.iter().zip(w).enumerate() {
        let Some(row) = block.get(j * LANES..).and_then(|r| r.first_chunk::<LANES>()) else { continue };
        for (a, &c) in acc.iter_mut().zip(row) {
            *a += term(fj, c, wj);
        }
    }
    acc
}

/// `(d_T, d_NT)` by an exhaustive exact search, eight centres at a time: prediction needs the
/// nearest centre of *each* label, and the farther label's best distance leaves most centres of
/// that label above their bound, so pruning does not pay there (measured). Dispatched like
/// [`BoundPass`]; the minimum of the same exact values is the same whatever the order.
pub(crate) struct LabelPass<'a> {
    pub f: &'a [f32; N_DIMS],
    pub w: &'a [f32; N_DIMS],
    pub blocks: &'a [f32],
    pub traversable: &'a [bool],
}

impl pulp::WithSimd for LabelPass<'_> {
    type Output = (f32, f32);

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let LabelPass { f, w, blocks, traversable } = self;
        let mut best_t = [f32::INFINITY; LANES];
        let mut best_nt = [f32::INFINITY; LANES];
        let full = traversable.len() / LANES;
        for (block, labels) in blocks.chunks_exact(STRIDE).zip(traversable.chunks_exact(LANES)).take(full) {
            let d = chunk_distances(f, w, block);
            for t in 0..LANES {
                let (is_t, v) = (labels[t], d[t]);
                best_t[t] = lesser(best_t[t], if is_t { v } else { f32::INFINITY });
                best_nt[t] = lesser(best_nt[t], if is_t { f32::INFINITY } else { v });
            }
        }
        let (mut dt, mut dnt) = (f32::INFINITY, f32::INFINITY);
        if full * LANES < traversable.len() {
            let d = chunk_distances(f, w, &blocks[full * STRIDE..]);
            for (&v, &is_t) in d.iter().zip(&traversable[full * LANES..]) {
                if is_t {
                    dt = lesser(dt, v);
                } else {
                    dnt = lesser(dnt, v);
                }
            }
        }
        for t in 0..LANES {
            dt = lesser(dt, best_t[t]);
            dnt = lesser(dnt, best_nt[t]);
        }
        (dt, dnt)
    }
}

/// Index and exact distance of the nearest centre (ties: the lowest index) by an exhaustive search,
/// eight centres at a time with per-lane bests: for small models, where the bound's second pass
/// costs more than it saves.
pub(crate) struct NearestPass<'a> {
    pub f: &'a [f32; N_DIMS],
    pub w: &'a [f32; N_DIMS],
    pub blocks: &'a [f32],
    pub len: usize,
}

impl pulp::WithSimd for NearestPass<'_> {
    type Output = (usize, f32);

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let NearestPass { f, w, blocks, len } = self;
        let mut best = [f32::INFINITY; LANES];
        let mut index = [0u32; LANES];
        let full = len / LANES;
        for (c, block) in blocks.chunks_exact(STRIDE).take(full).enumerate() {
            let d = chunk_distances(f, w, block);
            for t in 0..LANES {
                // Strict: within a lane the earlier (lower) index wins a tie.
                let better = d[t] < best[t];
                best[t] = if better { d[t] } else { best[t] };
                index[t] = if better { (c * LANES + t) as u32 } else { index[t] };
            }
        }
        let mut out = (usize::MAX, f32::INFINITY);
        for t in 0..LANES {
            let i = index[t] as usize;
            if best[t] < out.1 || (best[t] == out.1 && i < out.0) {
                out = (i, best[t]);
            }
        }
        if full * LANES < len {
            let d = chunk_distances(f, w, &blocks[full * STRIDE..]);
            for (t, &v) in d.iter().enumerate().take(len - full * LANES) {
                let i = full * LANES + t;
                if v < out.1 || (v == out.1 && i < out.0) {
                    out = (i, v);
                }
            }
        }
        out
    }
}

#[inline(always)]
pub(super) fn min_lanes(a: f32, row: &[f32; LANES]) -> [f32; LANES] {
    std::array::from_fn(|t| lesser(a, row[t]))
}

#[inline(always)]
pub(super) fn add_lanes(a: &[f32; LANES], b: &[f32; LANES]) -> [f32; LANES] {
    std::array::from_fn(|t| a[t] + b[t])
}

/// `min(a, b)` for values that are never NaN (validated input): one `minps`, where `f32::min`
/// adds a NaN check.
#[inline(always)]
pub(super) fn lesser(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// Checks a row of a feature matrix: finite and in `[0, MAX_VALUE]`.
pub(crate) fn check_row(name: &str, row_index: usize, row: &[f32]) -> Result<(), CoreError> {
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
pub(crate) fn check_matrix(name: &str, x: &[f32]) -> Result<usize, CoreError> {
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
