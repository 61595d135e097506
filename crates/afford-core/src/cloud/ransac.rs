//! RANSAC plane extraction (seed 002 section 3.2; PCL SACSegmentation with a plane model).
//!
//! # Definition
//!
//! [`fit_plane`] is one `pcl::SACSegmentation` (`SACMODEL_PLANE`, `SAC_RANSAC`,
//! `setOptimizeCoefficients(true)`) over a set of rows:
//!
//! 1. A hypothesis is the plane through 3 distinct rows drawn uniformly (seeded ChaCha8). A
//!    sample whose cross product `|(p1 - p0) x (p2 - p0)|` is below `1e-5` (PCL's collinearity
//!    check, `float` dummy precision) is redrawn without counting as an iteration, at most
//!    `10 * max_iterations` times in all (PCL's `max_skip`).
//! 2. Its inliers are the rows with `|n . p + d| < distance_m` (strict, as PCL's
//!    `countWithinDistance`). The best hypothesis has the most inliers (the first on ties).
//! 3. At most `max_iterations` hypotheses; fewer when PCL's adaptive bound is reached: after
//!    each new best with inlier fraction `w`, `k = log(1 - probability) / log(1 - w^3)`, and the
//!    search stops once the hypothesis count exceeds `k` (`probability = 1` turns it off).
//! 4. **Refit** on the best hypothesis's inliers by least squares (the plane through their
//!    centroid normal to the smallest-eigenvalue eigenvector of their covariance, PCL's
//!    `optimizeModelCoefficients`), then the inliers are selected again against the refit plane
//!    (PCL's "refine inliers").
//!
//! Coefficients are `[a, b, c, d]` with `a x + b y + c z + d = 0`, `(a, b, c)` a unit normal,
//! signed so that `d >= 0`: the origin (the sensor, for camera-frame clouds) is on the
//! normal's side.
//!
//! [`segment_planes`] is seed 002's loop over it: planes are found largest first (RANSAC's best
//! is the one with most inliers), each one's inliers removed before the next search, while the
//! points left are at least `remaining_fraction` of the initial finite points; a plane with
//! fewer than `min_inliers` inliers (after the refit) ends the loop and is not returned. Each
//! plane's RANSAC draws from its own stream, ChaCha8 `(seed, plane number)`.
//!
//! **The fraction.** Section 3.2 prints `Points_remaining >= 0.3 x Points_initial` and then says
//! "the value of 0.4 was found to ensure that while the larger planar structures are eliminated,
//! small planar elements that could be prospective objects still remain". The default is 0.4
//! ([`SEED_002_REMAINING_FRACTION`]): the sentence that reports the tuning names 0.4, while the
//! printed formula is PCL's tutorial loop (`while (cloud->size () > 0.3 * nr_points)`) as
//! written, the untuned template; and 0.4 stops earlier, so it is the value that keeps small
//! planar objects, which is the stated purpose.
//!
//! # Computation
//!
//! Hypotheses are drawn in PCL's sequential order and scored in batches of [`BATCH`]; the
//! adaptive stop is then applied to the batch in order, so the result is that of the
//! sequential loop, bit-identical for any thread count. Three shortcuts, none of which changes
//! a count that can matter:
//!
//! - **`f32` pre-count.** The points are also kept as a centred `f32` copy. Per sub-block of
//!   128 points, the `f32` distance counts the points surely inside (`|d32| < t - e`) and those
//!   not surely outside (`|d32| < t + e`), `e` a rigorous bound of `|d32 - d64|` (16 unit
//!   roundoffs of the terms' magnitudes); when the two agree the sub-block's count is the
//!   `f64` count, otherwise the sub-block is counted again in `f64`. Eight lanes per vector
//!   (AVX2, dispatched at run time through `pulp`) instead of four, and half the memory.
//! - **Early exit.** A hypothesis whose count plus the points left cannot exceed the best
//!   count of the earlier batches stops counting (it can never be chosen).
//! - **No re-gather.** The remaining points stay in one set of columns (built over rayon in
//!   fixed chunks), compacted in order when a plane's inliers are removed; inlier selection
//!   runs over rayon in fixed chunks too, gathered in order.
//!
//! The hypotheses of a batch are split over rayon; every count is a fixed function of its
//! hypothesis, so the split changes nothing. [`segment_planes_reference`] and
//! [`fit_plane_reference`] keep the previous implementation (full `f64` counts) as the
//! equality tests' and benches' reference.
//!
//! # Example
//! ```
//! use afford_core::cloud::ransac::{segment_planes, PlaneConfig};
//! // A 1 m x 1 m floor of 2,500 points (z = 0) and a few points above it.
//! let mut points: Vec<[f64; 3]> = (0..2500).map(|i| [f64::from(i % 50) * 0.02, f64::from(i / 50) * 0.02, 0.0]).collect();
//! points.extend((0..50).map(|i| [0.5, 0.5, 0.1 + f64::from(i) * 0.01]));
//! let planes = segment_planes(&points, &PlaneConfig { min_inliers: 400, ..PlaneConfig::default() })?;
//! assert_eq!(planes.len(), 1);
//! assert!((planes[0].coefficients[2].abs() - 1.0).abs() < 1e-9);
//! assert_eq!(planes[0].inliers.len(), 2500); // the points above start 0.1 m off
//! # Ok::<(), afford_core::CoreError>(())
//! ```

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::neighbors::is_finite_point;
use crate::error::CoreError;

/// Seed 002's remaining fraction; see the [module docs](self) for why 0.4, not 0.3.
pub const SEED_002_REMAINING_FRACTION: f64 = 0.4;

/// Hypotheses scored per pass over the points.
pub const BATCH: usize = 8;

/// Points per rayon work item of the reference's scoring (fixed, so the split does not depend
/// on threads).
const CHUNK: usize = 16_384;

/// PCL's collinearity threshold on `|(p1 - p0) x (p2 - p0)|` (`NumTraits<float>::dummy_precision`).
const COLLINEAR: f64 = 1e-5;

/// Parameters of [`fit_plane`] and [`segment_planes`]; the defaults are seed 002 section 3.2's.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneConfig {
    /// Inlier distance threshold in metres (2 cm).
    pub distance_m: f64,
    /// At most this many hypotheses per plane (100).
    pub max_iterations: usize,
    /// A plane needs at least this many inliers (400).
    pub min_inliers: usize,
    /// Keep extracting planes while the points left are at least this fraction of the
    /// initial ones (0.4).
    pub remaining_fraction: f64,
    /// Confidence of PCL's adaptive stop (0.99, PCL's default); 1 runs every iteration.
    pub probability: f64,
    /// Root seed: plane `i` draws from ChaCha8 stream `i` of it.
    pub seed: u64,
}

impl Default for PlaneConfig {
    fn default() -> Self {
        Self {
            distance_m: 0.02,
            max_iterations: 100,
            min_inliers: 400,
            remaining_fraction: SEED_002_REMAINING_FRACTION,
            probability: 0.99,
            seed: 0,
        }
    }
}

impl PlaneConfig {
    /// Checks every field, naming it as the Python keyword.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] naming the field.
    pub fn validate(&self) -> Result<(), CoreError> {
        if !(self.distance_m.is_finite() && self.distance_m > 0.0) {
            return Err(CoreError::invalid("distance_m", self.distance_m, "must be finite and > 0"));
        }
        if self.max_iterations == 0 {
            return Err(CoreError::invalid("max_iterations", 0, "must be at least 1"));
        }
        if self.min_inliers < 3 {
            return Err(CoreError::invalid("min_inliers", self.min_inliers, "must be at least 3"));
        }
        if !(0.0..=1.0).contains(&self.remaining_fraction) {
            return Err(CoreError::invalid("remaining_fraction", self.remaining_fraction, "must be in [0, 1]"));
        }
        if !(self.probability > 0.0 && self.probability <= 1.0) {
            return Err(CoreError::invalid("probability", self.probability, "must be in (0, 1]"));
        }
        Ok(())
    }
}

/// One extracted plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    /// `[a, b, c, d]`: `a x + b y + c z + d = 0`, unit normal, `d >= 0`.
    pub coefficients: [f64; 4],
    /// Input rows within `distance_m` of the plane, ascending.
    pub inliers: Vec<usize>,
}

/// `f32` unit roundoff (`2^-24`), for the error bound of the `f32` pre-count.
const U32: f64 = 1.0 / 16_777_216.0;

/// Points per sub-block of the `f32` pre-count: a sub-block whose every point is surely in or
/// surely out by the `f32` bound keeps its `f32` count; any other is counted again in `f64`.
const SUB: usize = 128;

/// Points per block of the early-exit check: after each block, a hypothesis that can no longer
/// beat the best count of the previous batches stops counting.
const BLOCK: usize = 2048;

/// Above this centred extent (m) the `f32` copy could overflow; every count is then `f64`.
const F32_EXTENT_LIMIT_M: f64 = 1e30;

/// Rows per rayon work item when gathering and selecting (fixed, so the split does not depend
/// on threads).
const GATHER_CHUNK: usize = 32_768;

/// The middle of the box of some points (any centre is correct, as the `f32` bound uses the
/// measured extent; a central one keeps the extent, hence the bound, small).
fn sample_centre<'p>(sample: impl Iterator<Item = &'p [f64; 3]>) -> [f64; 3] {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in sample {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    std::array::from_fn(|a| if lo[a].is_finite() && hi[a].is_finite() { 0.5 * lo[a] + 0.5 * hi[a] } else { 0.0 })
}

/// The remaining points: a centred `f32` copy in columns (the fast pre-count) and the input
/// row of each position; the `f64` values (the definition's arithmetic) are read from the
/// input rows where the `f32` copy cannot decide.
struct Columns<'a> {
    points: &'a [[f64; 3]],
    x32: Vec<f32>,
    y32: Vec<f32>,
    z32: Vec<f32>,
    rows: Vec<usize>,
    /// Centre of the `f32` copy: `x32 = (x - centre.x) as f32`.
    centre: [f64; 3],
    /// Per axis, an upper bound of `|x - centre|` over the columns (it only shrinks as
    /// points are removed).
    extent: [f64; 3],
    /// No `f32` pre-count (an extent beyond [`F32_EXTENT_LIMIT_M`]).
    exact_only: bool,
}

impl<'a> Columns<'a> {
    /// The columns of `rows` (each finite) of `points`.
    fn gather(points: &'a [[f64; 3]], rows: Vec<usize>) -> Self {
        let centre = sample_centre(rows.iter().step_by(61).map(|&r| &points[r]));
        let mut extent = [0.0f64; 3];
        let (mut x32, mut y32, mut z32) =
            (Vec::with_capacity(rows.len()), Vec::with_capacity(rows.len()), Vec::with_capacity(rows.len()));
        for &r in &rows {
            let p = points[r];
            let d = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
            for a in 0..3 {
                extent[a] = extent[a].max(d[a].abs());
            }
            x32.push(d[0] as f32);
            y32.push(d[1] as f32);
            z32.push(d[2] as f32);
        }
        let exact_only = !extent.iter().all(|&e| e < F32_EXTENT_LIMIT_M);
        Self { points, x32, y32, z32, rows, centre, extent, exact_only }
    }

    /// The columns of every finite row of `points`, in row order: counted, then written, in
    /// fixed chunks over rayon (each chunk into its own slice of the output).
    fn finite(points: &'a [[f64; 3]]) -> Self {
        let centre = sample_centre(points.iter().step_by(61).filter(|p| is_finite_point(p)));
        let counts: Vec<usize> =
            points.par_chunks(GATHER_CHUNK).map(|c| c.iter().filter(|p| is_finite_point(p)).count()).collect();
        let total: usize = counts.iter().sum();
        let (mut x32, mut y32, mut z32) = (vec![0f32; total], vec![0f32; total], vec![0f32; total]);
        let mut rows = vec![0usize; total];
        let mut parts = Vec::with_capacity(counts.len());
        {
            let (mut xs, mut ys, mut zs, mut rs) = (&mut x32[..], &mut y32[..], &mut z32[..], &mut rows[..]);
            for &c in &counts {
                let (x, xr) = std::mem::take(&mut xs).split_at_mut(c);
                let (y, yr) = std::mem::take(&mut ys).split_at_mut(c);
                let (z, zr) = std::mem::take(&mut zs).split_at_mut(c);
                let (r, rr) = std::mem::take(&mut rs).split_at_mut(c);
                (xs, ys, zs, rs) = (xr, yr, zr, rr);
                parts.push((x, y, z, r));
            }
        }
        let extents: Vec<[f64; 3]> = parts
            .into_par_iter()
            .zip(points.par_chunks(GATHER_CHUNK))
            .enumerate()
            .map(|(k, ((xs, ys, zs, rs), chunk))| {
                let mut extent = [0.0f64; 3];
                let mut w = 0;
                for (i, p) in chunk.iter().enumerate() {
                    if !is_finite_point(p) {
                        continue;
                    }
                    let d = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
                    for a in 0..3 {
                        extent[a] = extent[a].max(d[a].abs());
                    }
                    (xs[w], ys[w], zs[w], rs[w]) = (d[0] as f32, d[1] as f32, d[2] as f32, k * GATHER_CHUNK + i);
                    w += 1;
                }
                extent
            })
            .collect();
        let extent = extents.iter().fold([0.0f64; 3], |e, x| std::array::from_fn(|a| e[a].max(x[a])));
        let exact_only = !extent.iter().all(|&e| e < F32_EXTENT_LIMIT_M);
        Self { points, x32, y32, z32, rows, centre, extent, exact_only }
    }

    fn len(&self) -> usize {
        self.rows.len()
    }

    fn point(&self, i: usize) -> [f64; 3] {
        self.points[self.rows[i]]
    }

    /// Removes the positions `gone` (ascending), keeping the others in order.
    fn remove(&mut self, gone: &[usize]) {
        let mut write = 0;
        let mut read = 0;
        // Copy each run between two removed positions in one go.
        for &g in gone.iter().chain(std::iter::once(&self.len())) {
            if g > read {
                self.x32.copy_within(read..g, write);
                self.y32.copy_within(read..g, write);
                self.z32.copy_within(read..g, write);
                self.rows.copy_within(read..g, write);
                write += g - read;
            }
            read = g + 1;
        }
        self.x32.truncate(write);
        self.y32.truncate(write);
        self.z32.truncate(write);
        self.rows.truncate(write);
    }

    /// The `f32` form of hypothesis `m`: centred coefficients and the thresholds below which
    /// a point is surely an inlier (`lo`) and at or above which surely not (`hi`).
    fn hypothesis(&self, m: &[f64; 4], distance_m: f64) -> Hypothesis {
        let c = self.centre;
        let offset = m[3] + (m[0] * c[0] + m[1] * c[1] + m[2] * c[2]);
        let m32 = [m[0] as f32, m[1] as f32, m[2] as f32, offset as f32];
        // |d32 - d64| <= 7u (sum |m_i| |x_i - c_i| + |offset|) to first order (two input
        // roundings, a product and three sums per term); 16u leaves room for every second-order
        // term, 4u t for rounding the thresholds to f32, and the f64 terms are the f64
        // evaluation's own error (a few 1e-16 of the uncentred magnitudes).
        let e = self.extent;
        let s32 = m[0].abs() * e[0] + m[1].abs() * e[1] + m[2].abs() * e[2] + offset.abs();
        let s64 = m[3].abs() + (0..3).map(|a| m[a].abs() * (c[a].abs() + e[a])).sum::<f64>();
        let margin = 16.0 * U32 * s32 + 4.0 * U32 * distance_m + 1e-15 * s64 + 1e-30;
        Hypothesis { m: *m, m32, lo: (distance_m - margin) as f32, hi: (distance_m + margin) as f32 }
    }

    /// Whether position `i` is within `distance_m` of `m`: the definition's `f64` test.
    #[inline(always)]
    fn inside(&self, i: usize, m: &[f64; 4], distance_m: f64) -> bool {
        let p = self.points[self.rows[i]];
        (m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3]).abs() < distance_m
    }

    /// Positions within `distance_m` of `m` (the definition's `f64` test), ascending; fixed
    /// chunks over rayon, gathered in order.
    fn select(&self, m: &[f64; 4], distance_m: f64) -> Vec<usize> {
        let n = self.len();
        let h = self.hypothesis(m, distance_m);
        let parts: Vec<Vec<usize>> = (0..n.div_ceil(GATHER_CHUNK))
            .into_par_iter()
            .map(|k| self.select_range(&h, distance_m, k * GATHER_CHUNK, ((k + 1) * GATHER_CHUNK).min(n)))
            .collect();
        parts.concat()
    }

    fn select_range(&self, h: &Hypothesis, distance_m: f64, lo: usize, hi: usize) -> Vec<usize> {
        let m = &h.m;
        let mut out = Vec::with_capacity(hi - lo);
        if self.exact_only {
            out.extend((lo..hi).filter(|&i| self.inside(i, m, distance_m)));
            return out;
        }
        let mut start = lo;
        while start < hi {
            let end = (start + SUB).min(hi);
            let (sure, maybe) = count_bracket(&self.x32[start..end], &self.y32[start..end], &self.z32[start..end], h);
            if maybe == 0 {
                // Every point surely out.
            } else if sure as usize == end - start {
                out.extend(start..end);
            } else if sure == maybe {
                // Each point decided in f32: its f32 test is the f64 test. Branch-free
                // compaction (inliers and outliers interleave along image rows).
                let m32 = h.m32;
                let base = out.len();
                out.resize(base + (end - start), 0);
                let mut k = base;
                for (i, ((&x, &y), &z)) in
                    self.x32[start..end].iter().zip(&self.y32[start..end]).zip(&self.z32[start..end]).enumerate()
                {
                    out[k] = start + i;
                    k += usize::from((m32[0] * x + m32[1] * y + m32[2] * z + m32[3]).abs() < h.lo);
                }
                out.truncate(k);
            } else {
                out.extend((start..end).filter(|&i| self.inside(i, m, distance_m)));
            }
            start = end;
        }
        out
    }

    /// The exact `f64` count of positions `lo..hi` from the input rows.
    #[inline(always)]
    fn count_exact(&self, m: &[f64; 4], distance_m: f64, lo: usize, hi: usize) -> usize {
        self.rows[lo..hi]
            .iter()
            .map(|&r| {
                let p = self.points[r];
                usize::from((m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3]).abs() < distance_m)
            })
            .sum()
    }
}

/// One hypothesis in both precisions.
#[derive(Clone, Copy)]
struct Hypothesis {
    m: [f64; 4],
    m32: [f32; 4],
    lo: f32,
    hi: f32,
}

/// `(surely in, in or uncertain)` counts of one sub-block in `f32`, branch-free.
#[inline(always)]
fn count_bracket(x: &[f32], y: &[f32], z: &[f32], h: &Hypothesis) -> (u32, u32) {
    let m = h.m32;
    let (mut sure, mut maybe) = (0u32, 0u32);
    for ((&x, &y), &z) in x.iter().zip(y).zip(z) {
        let d = (m[0] * x + m[1] * y + m[2] * z + m[3]).abs();
        sure += u32::from(d < h.lo);
        maybe += u32::from(d < h.hi);
    }
    (sure, maybe)
}

/// The exact `f64` count of positions `lo..hi` for `h`: `f32` sub-blocks where decided, `f64`
/// where a point lies within the `f32` error of the threshold.
#[inline(always)]
fn count_range(columns: &Columns<'_>, h: &Hypothesis, distance_m: f64, lo: usize, hi: usize) -> usize {
    if columns.exact_only {
        return columns.count_exact(&h.m, distance_m, lo, hi);
    }
    let mut total = 0usize;
    let mut start = lo;
    while start < hi {
        let end = (start + SUB).min(hi);
        let (sure, maybe) =
            count_bracket(&columns.x32[start..end], &columns.y32[start..end], &columns.z32[start..end], h);
        total += if sure == maybe { sure as usize } else { columns.count_exact(&h.m, distance_m, start, end) };
        start = end;
    }
    total
}

/// Scores some hypotheses over all positions, block by block; a hypothesis stops once its
/// count plus the points left cannot exceed `bound` (its count is then at most `bound`).
/// Dispatched through [`pulp::Arch`] so the loops compile for AVX2 where the CPU has it; no
/// fused or reordered operations, so the counts are the same on every path.
struct ScorePass<'a> {
    columns: &'a Columns<'a>,
    hypotheses: &'a [Hypothesis],
    distance_m: f64,
    bound: Option<usize>,
}

impl pulp::WithSimd for ScorePass<'_> {
    type Output = Vec<usize>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let ScorePass { columns, hypotheses, distance_m, bound } = self;
        let n = columns.len();
        let mut counts = vec![0usize; hypotheses.len()];
        let mut live = vec![true; hypotheses.len()];
        let mut start = 0;
        while start < n {
            let end = (start + BLOCK).min(n);
            let mut any = false;
            for ((h, count), alive) in hypotheses.iter().zip(&mut counts).zip(&mut live) {
                if !*alive {
                    continue;
                }
                *count += count_range(columns, h, distance_m, start, end);
                if bound.is_some_and(|b| *count + (n - end) <= b) {
                    *alive = false;
                } else {
                    any = true;
                }
            }
            if !any {
                break;
            }
            start = end;
        }
        counts
    }
}

/// Inlier counts of a batch: exact for every hypothesis that can beat `bound`, at most `bound`
/// for the others. Hypotheses are split over rayon by index (each count is a fixed function
/// of its hypothesis, so the split does not change any result).
fn count_batch(columns: &Columns<'_>, batch: &[[f64; 4]], distance_m: f64, bound: Option<usize>) -> Vec<usize> {
    let hypotheses: Vec<Hypothesis> = batch.iter().map(|m| columns.hypothesis(m, distance_m)).collect();
    let groups = rayon::current_num_threads().clamp(1, hypotheses.len().max(1));
    let per_group: Vec<Vec<usize>> = (0..groups)
        .into_par_iter()
        .map(|g| {
            let mine: Vec<Hypothesis> = hypotheses.iter().skip(g).step_by(groups).copied().collect();
            pulp::Arch::new().dispatch(ScorePass { columns, hypotheses: &mine, distance_m, bound })
        })
        .collect();
    (0..hypotheses.len()).map(|i| per_group[i % groups][i / groups]).collect()
}

/// The plane through three points, or `None` when PCL would call them collinear.
fn plane_through(p0: [f64; 3], p1: [f64; 3], p2: [f64; 3]) -> Option<[f64; 4]> {
    let u = Vector3::new(p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]);
    let v = Vector3::new(p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]);
    let c = u.cross(&v);
    let norm = c.norm();
    if norm.is_nan() || norm < COLLINEAR {
        return None;
    }
    let n = c / norm;
    Some([n[0], n[1], n[2], -(n[0] * p0[0] + n[1] * p0[1] + n[2] * p0[2])])
}

/// The least-squares plane of the points at `positions` (PCL's `optimizeModelCoefficients`):
/// the sums in position order, as `f64` scalars (the same operations, in the same order, as
/// nalgebra's vector form; the covariance is symmetric bit for bit, so six sums suffice).
fn least_squares(columns: &Columns<'_>, positions: &[usize]) -> Option<[f64; 4]> {
    if positions.len() < 3 {
        return None;
    }
    let n = positions.len() as f64;
    // Gathered first (in order, in parallel): the sums below are latency-bound chains, and
    // contiguous points keep their loads off the chain.
    let inliers: Vec<[f64; 3]> = positions.par_iter().map(|&i| columns.point(i)).collect();
    let (mut mx, mut my, mut mz) = (0.0f64, 0.0f64, 0.0f64);
    for p in &inliers {
        mx += p[0];
        my += p[1];
        mz += p[2];
    }
    let (mx, my, mz) = (mx / n, my / n, mz / n);
    let (mut xx, mut xy, mut xz, mut yy, mut yz, mut zz) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for p in &inliers {
        let (a, b, c) = (p[0] - mx, p[1] - my, p[2] - mz);
        xx += a * a;
        xy += a * b;
        xz += a * c;
        yy += b * b;
        yz += b * c;
        zz += c * c;
    }
    let cov = Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz);
    let mean = Vector3::new(mx, my, mz);
    let eig = SymmetricEigen::new(cov / n);
    let smallest = eig.eigenvalues.imin();
    let normal = eig.eigenvectors.column(smallest).normalize();
    if !normal.iter().all(|v| v.is_finite()) {
        return None;
    }
    Some([normal[0], normal[1], normal[2], -normal.dot(&mean)])
}

/// Signs `m` so that `d >= 0` (ties: the first non-zero normal component positive).
fn orient(m: [f64; 4]) -> [f64; 4] {
    let flip = if m[3] != 0.0 { m[3] < 0.0 } else { m.iter().take(3).find(|v| **v != 0.0).is_some_and(|v| *v < 0.0) };
    if flip {
        m.map(|v| -v)
    } else {
        m
    }
}

/// One RANSAC plane over `rows` of `points` (each finite), drawing from `rng`; see the
/// [module docs](self). `None` when no non-degenerate sample was found or the refit plane
/// has fewer than `config.min_inliers` inliers. Inliers are input rows, ascending if `rows` is.
///
/// # Errors
/// As [`PlaneConfig::validate`].
pub fn fit_plane(
    points: &[[f64; 3]],
    rows: &[usize],
    config: &PlaneConfig,
    rng: &mut ChaCha8Rng,
) -> Result<Option<Plane>, CoreError> {
    config.validate()?;
    if rows.len() < 3 {
        return Ok(None);
    }
    let columns = Columns::gather(points, rows.to_vec());
    Ok(fit_columns(&columns, config, rng).map(|(coefficients, positions)| Plane {
        coefficients,
        inliers: positions.into_iter().map(|i| columns.rows[i]).collect(),
    }))
}

fn fit_columns(columns: &Columns<'_>, config: &PlaneConfig, rng: &mut ChaCha8Rng) -> Option<([f64; 4], Vec<usize>)> {
    let n = columns.len();
    if n < 3 {
        return None;
    }
    let log_probability = (1.0 - config.probability).ln();
    let max_skip = config.max_iterations.saturating_mul(10);
    let (mut iterations, mut skipped) = (0usize, 0usize);
    let mut k = f64::INFINITY;
    let mut best: Option<([f64; 4], usize)> = None;
    'search: loop {
        // Draw the next batch of hypotheses in PCL's order.
        let mut batch: Vec<[f64; 4]> = Vec::with_capacity(BATCH);
        while batch.len() < BATCH && iterations + batch.len() < config.max_iterations {
            let a = rng.random_range(0..n);
            let mut b = rng.random_range(0..n - 1);
            if b >= a {
                b += 1;
            }
            let mut c = rng.random_range(0..n - 2);
            for lower in [a.min(b), a.max(b)] {
                if c >= lower {
                    c += 1;
                }
            }
            match plane_through(columns.point(a), columns.point(b), columns.point(c)) {
                Some(m) => batch.push(m),
                None => {
                    skipped += 1;
                    if skipped >= max_skip {
                        break;
                    }
                }
            }
        }
        if batch.is_empty() {
            break;
        }
        // A hypothesis that cannot beat the best so far is never chosen, so its count may
        // stop early (the best only grows within the batch).
        let counts = count_batch(columns, &batch, config.distance_m, best.map(|(_, c)| c));
        for (m, count) in batch.iter().zip(counts) {
            if best.is_none_or(|(_, c)| count > c) {
                best = Some((*m, count));
                let w = count as f64 / n as f64;
                let p_outliers = (1.0 - w.powi(3)).clamp(f64::EPSILON, 1.0 - f64::EPSILON);
                k = log_probability / p_outliers.ln();
            }
            iterations += 1;
            if iterations as f64 > k {
                break 'search;
            }
        }
        if iterations >= config.max_iterations || skipped >= max_skip {
            break;
        }
    }
    let (model, _) = best?;
    let first = columns.select(&model, config.distance_m);
    let refit = least_squares(columns, &first)?;
    let positions = columns.select(&refit, config.distance_m);
    if positions.len() < config.min_inliers {
        return None;
    }
    Some((orient(refit), positions))
}

/// Seed 002's plane extraction: planes largest first while enough points remain; see the
/// [module docs](self). Non-finite rows are skipped.
///
/// # Errors
/// As [`PlaneConfig::validate`]; [`CoreError::InvalidParameter`] naming `points` if no row is
/// finite.
pub fn segment_planes(points: &[[f64; 3]], config: &PlaneConfig) -> Result<Vec<Plane>, CoreError> {
    config.validate()?;
    let mut columns = Columns::finite(points);
    if columns.len() == 0 {
        return Err(CoreError::invalid(
            "points",
            format!("{} rows, none finite", points.len()),
            "must have at least one finite row",
        ));
    }
    let initial = columns.len() as f64;
    let mut planes = Vec::new();
    while columns.len() as f64 >= config.remaining_fraction * initial && columns.len() >= config.min_inliers {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        rng.set_stream(planes.len() as u64);
        let Some((coefficients, positions)) = fit_columns(&columns, config, &mut rng) else { break };
        let inliers = positions.par_iter().map(|&i| columns.rows[i]).collect();
        columns.remove(&positions);
        planes.push(Plane { coefficients, inliers });
    }
    Ok(planes)
}

/// The rows of `points` that are finite and in none of `inliers` (each plane's inlier rows, as
/// [`segment_planes`] returns them), ascending: the cloud seed 002 clusters once the planes are
/// removed. One pass over a mask, so the caller need not rebuild it.
///
/// # Errors
/// [`CoreError::InvalidParameter`] naming `planes` if an inlier row is not a row of `points`.
pub fn off_plane_rows(points: &[[f64; 3]], inliers: &[&[usize]]) -> Result<Vec<usize>, CoreError> {
    let mut keep: Vec<bool> = points.iter().map(is_finite_point).collect();
    for (plane, rows) in inliers.iter().enumerate() {
        for &r in *rows {
            let Some(slot) = keep.get_mut(r) else {
                return Err(CoreError::invalid(
                    "planes",
                    format!("plane {plane} inlier row {r}"),
                    format!("must be a row of the {} points", points.len()),
                ));
            };
            *slot = false;
        }
    }
    Ok(keep.iter().enumerate().filter_map(|(r, &k)| k.then_some(r)).collect())
}

// ---------------------------------------------------------------------------------------------
// The reference: the previous implementation, kept for the equality tests and the benches.

/// The points' coordinates as three contiguous columns (the scoring loop vectorises).
struct ReferenceColumns {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

impl ReferenceColumns {
    fn gather(points: &[[f64; 3]], rows: &[usize]) -> Self {
        Self {
            x: rows.iter().map(|&r| points[r][0]).collect(),
            y: rows.iter().map(|&r| points[r][1]).collect(),
            z: rows.iter().map(|&r| points[r][2]).collect(),
        }
    }

    fn len(&self) -> usize {
        self.x.len()
    }

    fn point(&self, i: usize) -> [f64; 3] {
        [self.x[i], self.y[i], self.z[i]]
    }

    /// Inlier counts of up to [`BATCH`] planes in one pass.
    fn count_batch(&self, planes: &[[f64; 4]], distance_m: f64) -> Vec<usize> {
        let n = self.len();
        let chunks = n.div_ceil(CHUNK);
        let per_chunk: Vec<[usize; BATCH]> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                let (lo, hi) = (c * CHUNK, ((c + 1) * CHUNK).min(n));
                let mut counts = [0usize; BATCH];
                for (slot, m) in planes.iter().enumerate() {
                    counts[slot] =
                        count_within_reference(&self.x[lo..hi], &self.y[lo..hi], &self.z[lo..hi], m, distance_m);
                }
                counts
            })
            .collect();
        (0..planes.len()).map(|s| per_chunk.iter().map(|c| c[s]).sum()).collect()
    }

    /// Positions (into the gathered rows) within `distance_m` of `m`.
    fn select(&self, m: &[f64; 4], distance_m: f64) -> Vec<usize> {
        (0..self.len())
            .filter(|&i| (m[0] * self.x[i] + m[1] * self.y[i] + m[2] * self.z[i] + m[3]).abs() < distance_m)
            .collect()
    }
}

#[inline]
fn count_within_reference(x: &[f64], y: &[f64], z: &[f64], m: &[f64; 4], distance_m: f64) -> usize {
    // Branch-free so the loop vectorises.
    x.iter()
        .zip(y)
        .zip(z)
        .map(|((&x, &y), &z)| usize::from((m[0] * x + m[1] * y + m[2] * z + m[3]).abs() < distance_m))
        .sum()
}

/// The least-squares plane of the points at `positions` (PCL's `optimizeModelCoefficients`).
fn least_squares_reference(columns: &ReferenceColumns, positions: &[usize]) -> Option<[f64; 4]> {
    if positions.len() < 3 {
        return None;
    }
    let n = positions.len() as f64;
    let mut mean = Vector3::zeros();
    for &i in positions {
        mean += Vector3::from(columns.point(i));
    }
    mean /= n;
    let mut cov = Matrix3::zeros();
    for &i in positions {
        let v = Vector3::from(columns.point(i)) - mean;
        cov += v * v.transpose();
    }
    let eig = SymmetricEigen::new(cov / n);
    let smallest = eig.eigenvalues.imin();
    let normal = eig.eigenvectors.column(smallest).normalize();
    if !normal.iter().all(|v| v.is_finite()) {
        return None;
    }
    Some([normal[0], normal[1], normal[2], -normal.dot(&mean)])
}

/// The previous [`fit_plane`], kept as the reference the equality tests and benches compare
/// against: the same definition, scored with full `f64` counts in batches over point chunks.
/// One RANSAC plane over `rows` of `points` (each finite), drawing from `rng`; see the
/// [module docs](self). `None` when no non-degenerate sample was found or the refit plane
/// has fewer than `config.min_inliers` inliers. Inliers are input rows, ascending if `rows` is.
///
/// # Errors
/// As [`PlaneConfig::validate`].
pub fn fit_plane_reference(
    points: &[[f64; 3]],
    rows: &[usize],
    config: &PlaneConfig,
    rng: &mut ChaCha8Rng,
) -> Result<Option<Plane>, CoreError> {
    config.validate()?;
    if rows.len() < 3 {
        return Ok(None);
    }
    let columns = ReferenceColumns::gather(points, rows);
    Ok(fit_columns_reference(&columns, config, rng).map(|(coefficients, positions)| Plane {
        coefficients,
        inliers: positions.into_iter().map(|i| rows[i]).collect(),
    }))
}

fn fit_columns_reference(
    columns: &ReferenceColumns,
    config: &PlaneConfig,
    rng: &mut ChaCha8Rng,
) -> Option<([f64; 4], Vec<usize>)> {
    let n = columns.len();
    let log_probability = (1.0 - config.probability).ln();
    let max_skip = config.max_iterations.saturating_mul(10);
    let (mut iterations, mut skipped) = (0usize, 0usize);
    let mut k = f64::INFINITY;
    let mut best: Option<([f64; 4], usize)> = None;
    'search: loop {
        // Draw the next batch of hypotheses in PCL's order.
        let mut batch: Vec<[f64; 4]> = Vec::with_capacity(BATCH);
        while batch.len() < BATCH && iterations + batch.len() < config.max_iterations {
            let a = rng.random_range(0..n);
            let mut b = rng.random_range(0..n - 1);
            if b >= a {
                b += 1;
            }
            let mut c = rng.random_range(0..n - 2);
            for lower in [a.min(b), a.max(b)] {
                if c >= lower {
                    c += 1;
                }
            }
            match plane_through(columns.point(a), columns.point(b), columns.point(c)) {
                Some(m) => batch.push(m),
                None => {
                    skipped += 1;
                    if skipped >= max_skip {
                        break;
                    }
                }
            }
        }
        if batch.is_empty() {
            break;
        }
        let counts = columns.count_batch(&batch, config.distance_m);
        for (m, count) in batch.iter().zip(counts) {
            if best.is_none_or(|(_, c)| count > c) {
                best = Some((*m, count));
                let w = count as f64 / n as f64;
                let p_outliers = (1.0 - w.powi(3)).clamp(f64::EPSILON, 1.0 - f64::EPSILON);
                k = log_probability / p_outliers.ln();
            }
            iterations += 1;
            if iterations as f64 > k {
                break 'search;
            }
        }
        if iterations >= config.max_iterations || skipped >= max_skip {
            break;
        }
    }
    let (model, _) = best?;
    let first = columns.select(&model, config.distance_m);
    let refit = least_squares_reference(columns, &first)?;
    let positions = columns.select(&refit, config.distance_m);
    if positions.len() < config.min_inliers {
        return None;
    }
    Some((orient(refit), positions))
}

/// The previous [`segment_planes`] (full re-gather of the remaining rows per plane), kept as
/// the reference of the equality tests and benches.
/// Seed 002's plane extraction: planes largest first while enough points remain; see the
/// [module docs](self). Non-finite rows are skipped.
///
/// # Errors
/// As [`PlaneConfig::validate`]; [`CoreError::InvalidParameter`] naming `points` if no row is
/// finite.
pub fn segment_planes_reference(points: &[[f64; 3]], config: &PlaneConfig) -> Result<Vec<Plane>, CoreError> {
    config.validate()?;
    let mut remaining: Vec<usize> = (0..points.len()).filter(|&r| is_finite_point(&points[r])).collect();
    if remaining.is_empty() {
        return Err(CoreError::invalid(
            "points",
            format!("{} rows, none finite", points.len()),
            "must have at least one finite row",
        ));
    }
    let initial = remaining.len() as f64;
    let mut planes = Vec::new();
    while remaining.len() as f64 >= config.remaining_fraction * initial && remaining.len() >= config.min_inliers {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        rng.set_stream(planes.len() as u64);
        let Some(plane) = fit_plane_reference(points, &remaining, config, &mut rng)? else { break };
        // Both lists are ascending: one merge pass removes the inliers.
        let mut inliers = plane.inliers.iter().peekable();
        remaining.retain(|r| {
            if inliers.peek() == Some(&r) {
                inliers.next();
                false
            } else {
                true
            }
        });
        planes.push(plane);
    }
    Ok(planes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_distr::{Distribution, Normal};

    /// A floor, a table top, a wall and a few boxes on the table, with Gaussian noise.
    fn scene(seed: u64, sigma_m: f64) -> (Vec<[f64; 3]>, Vec<[f64; 4]>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let noise = Normal::new(0.0, sigma_m).expect("valid sigma");
        let mut points = Vec::new();
        let mut push = |p: [f64; 3], rng: &mut ChaCha8Rng| {
            points.push([p[0] + noise.sample(rng), p[1] + noise.sample(rng), p[2] + noise.sample(rng)]);
        };
        // Floor z = 0 (30k), table z = 0.75 (12k), wall x = 2.5 (9k).
        for _ in 0..30_000 {
            let p = [rng.random_range(-1.0..2.5), rng.random_range(-1.5..1.5), 0.0];
            push(p, &mut rng);
        }
        for _ in 0..12_000 {
            let p = [rng.random_range(0.5..1.5), rng.random_range(-0.5..0.5), 0.75];
            push(p, &mut rng);
        }
        for _ in 0..9_000 {
            let p = [2.5, rng.random_range(-1.5..1.5), rng.random_range(0.0..2.0)];
            push(p, &mut rng);
        }
        // Small boxes on the table: faces far below the 400-inlier planes' sizes, per face.
        for b in 0..4 {
            let (cx, cy) = (0.7 + 0.2 * f64::from(b), -0.3 + 0.2 * f64::from(b));
            for _ in 0..300 {
                let p = [
                    cx + rng.random_range(-0.04..0.04),
                    cy + rng.random_range(-0.04..0.04),
                    0.75 + rng.random_range(0.03..0.1),
                ];
                push(p, &mut rng);
            }
        }
        points.push([f64::NAN, 0.0, 0.0]);
        let truth = vec![[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0, -0.75], [1.0, 0.0, 0.0, -2.5]];
        (points, truth)
    }

    fn angle_deg(a: &[f64; 4], b: &[f64; 4]) -> f64 {
        let dot = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).abs().min(1.0);
        dot.acos().to_degrees()
    }

    #[test]
    fn known_planes_are_found_largest_first_within_one_degree_and_five_mm() -> Result<(), CoreError> {
        for seed in 0..3 {
            let (points, truth) = scene(seed, 0.005);
            let config = PlaneConfig { remaining_fraction: 0.0, seed, ..PlaneConfig::default() };
            let planes = segment_planes(&points, &config)?;
            assert!(planes.len() >= 3, "seed {seed}: {} planes", planes.len());
            for (plane, want) in planes.iter().zip(&truth) {
                assert!(
                    angle_deg(&plane.coefficients, want) < 1.0,
                    "seed {seed}: {:?} vs {want:?}",
                    plane.coefficients
                );
                // Offset: distance from the true plane's point closest to the origin direction.
                let sign = if plane.coefficients[0] * want[0]
                    + plane.coefficients[1] * want[1]
                    + plane.coefficients[2] * want[2]
                    < 0.0
                {
                    -1.0
                } else {
                    1.0
                };
                assert!(
                    (plane.coefficients[3] - sign * want[3]).abs() < 0.005,
                    "seed {seed}: {:?} vs {want:?}",
                    plane.coefficients
                );
                assert!(plane.coefficients[3] >= 0.0);
                assert!(plane.inliers.windows(2).all(|w| w[0] < w[1]));
            }
            // Sizes in decreasing order for the three true planes.
            assert!(
                planes[0].inliers.len() > planes[1].inliers.len() && planes[1].inliers.len() > planes[2].inliers.len()
            );
        }
        Ok(())
    }

    #[test]
    fn the_remaining_fraction_stops_the_loop() -> Result<(), CoreError> {
        let (points, _) = scene(4, 0.003);
        let finite = (points.len() - 1) as f64;
        // After the floor (30k of ~52k), 42 % remain: 0.4 goes on to the table, 0.5 stops.
        let planes = |f: f64| segment_planes(&points, &PlaneConfig { remaining_fraction: f, ..PlaneConfig::default() });
        assert_eq!(planes(0.5)?.len(), 1);
        let p4 = planes(0.4)?;
        assert_eq!(p4.len(), 2);
        let left = finite - (p4[0].inliers.len() + p4[1].inliers.len()) as f64;
        assert!(left / finite < 0.4);
        Ok(())
    }

    #[test]
    fn same_seed_same_planes_for_one_and_two_threads() -> Result<(), Box<dyn std::error::Error>> {
        let (points, _) = scene(5, 0.005);
        let run = |threads: usize| -> Result<Vec<Plane>, Box<dyn std::error::Error>> {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
            Ok(pool.install(|| segment_planes(&points, &PlaneConfig { seed: 9, ..PlaneConfig::default() }))?)
        };
        let (one, two) = (run(1)?, run(2)?);
        assert_same(
            &one,
            &segment_planes_reference(&points, &PlaneConfig { seed: 9, ..PlaneConfig::default() })?,
            "1 thread",
        );
        assert_eq!(one.len(), two.len());
        for (a, b) in one.iter().zip(&two) {
            assert_eq!(a.coefficients.map(f64::to_bits), b.coefficients.map(f64::to_bits));
            assert_eq!(a.inliers, b.inliers);
        }
        Ok(())
    }

    fn assert_same(fast: &[Plane], reference: &[Plane], what: &str) {
        assert_eq!(fast.len(), reference.len(), "{what}: plane count");
        for (a, b) in fast.iter().zip(reference) {
            assert_eq!(a.coefficients.map(f64::to_bits), b.coefficients.map(f64::to_bits), "{what}");
            assert_eq!(a.inliers, b.inliers, "{what}");
        }
    }

    #[test]
    fn fast_equals_reference_bit_for_bit() -> Result<(), CoreError> {
        for seed in 0..4 {
            let (mut points, _) = scene(seed, 0.004 + 0.002 * seed as f64);
            // Far from the origin too (the f32 copy is centred, its bound grows with the offset).
            if seed == 3 {
                points.iter_mut().for_each(|p| p[0] += 1000.0);
            }
            for config in [
                PlaneConfig { seed, ..PlaneConfig::default() },
                PlaneConfig { seed, remaining_fraction: 0.0, probability: 1.0, ..PlaneConfig::default() },
                PlaneConfig { seed: seed + 7, distance_m: 0.005, max_iterations: 37, ..PlaneConfig::default() },
            ] {
                let fast = segment_planes(&points, &config)?;
                let reference = segment_planes_reference(&points, &config)?;
                assert_same(&fast, &reference, &format!("seed {seed} {config:?}"));
            }
        }
        Ok(())
    }

    #[test]
    fn counts_are_exact_for_points_on_the_threshold() {
        // Points at distance t(1 + eps) of random planes, eps a few f32 and f64 ulps either
        // side: the f32 pre-count must defer every one of them to the f64 test.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for trial in 0..40 {
            let t = [0.02, 0.005, 0.3][trial % 3];
            let normal = {
                let v: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
                let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                v.map(|x| x / l)
            };
            let offset = rng.random_range(-3.0..3.0);
            let m = [normal[0], normal[1], normal[2], offset];
            let mut points = Vec::new();
            for i in 0..3000 {
                let base: [f64; 3] = std::array::from_fn(|_| rng.random_range(-2.0..2.0));
                let d = m[0] * base[0] + m[1] * base[1] + m[2] * base[2] + m[3];
                let eps = [0.0, 1e-16, -1e-16, 1e-9, -1e-9, 3e-8, -3e-8, 1e-7, -1e-7, 0.01][i % 10];
                let sign = if i % 20 < 10 { 1.0 } else { -1.0 };
                let target = sign * t * (1.0 + eps);
                points.push(std::array::from_fn(|a| base[a] + (target - d) * normal[a]));
            }
            if trial % 5 == 0 {
                points.iter_mut().for_each(|p| p[2] += 250.0);
            }
            let columns = Columns::gather(&points, (0..points.len()).collect());
            let h = columns.hypothesis(&m, t);
            let exact = points.iter().filter(|p| (m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3]).abs() < t).count();
            assert_eq!(count_range(&columns, &h, t, 0, columns.len()), exact, "trial {trial}");
            assert_eq!(
                pulp::Arch::new().dispatch(ScorePass {
                    columns: &columns,
                    hypotheses: &[h],
                    distance_m: t,
                    bound: None
                }),
                vec![exact]
            );
            assert_eq!(columns.select(&m, t).len(), exact);
        }
    }

    #[test]
    fn the_parallel_gather_equals_the_sequential_one() -> Result<(), Box<dyn std::error::Error>> {
        let (mut points, _) = scene(9, 0.004);
        for r in (0..points.len()).step_by(7919) {
            points[r][r % 3] = f64::NAN;
        }
        let finite: Vec<usize> = (0..points.len()).filter(|&r| is_finite_point(&points[r])).collect();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
        let a = pool.install(|| Columns::finite(&points));
        assert_eq!(a.rows, finite);
        let mut extent = [0.0f64; 3];
        for (i, &r) in finite.iter().enumerate() {
            let d: [f64; 3] = std::array::from_fn(|k| points[r][k] - a.centre[k]);
            assert_eq!([a.x32[i], a.y32[i], a.z32[i]].map(f32::to_bits), d.map(|v| (v as f32).to_bits()));
            extent = std::array::from_fn(|k| extent[k].max(d[k].abs()));
        }
        assert_eq!(a.extent, extent);
        Ok(())
    }

    #[test]
    fn huge_extents_count_in_f64_only() -> Result<(), CoreError> {
        let (mut points, _) = scene(6, 0.004);
        points.push([1e31, 0.0, 0.0]);
        let config = PlaneConfig { remaining_fraction: 0.0, ..PlaneConfig::default() };
        let finite: Vec<usize> = (0..points.len()).filter(|&r| is_finite_point(&points[r])).collect();
        assert!(Columns::gather(&points, finite).exact_only);
        assert!(Columns::finite(&points).exact_only);
        assert_same(&segment_planes(&points, &config)?, &segment_planes_reference(&points, &config)?, "huge");
        Ok(())
    }

    #[test]
    fn fit_plane_equals_reference_for_one_and_two_threads() -> Result<(), Box<dyn std::error::Error>> {
        let (points, _) = scene(8, 0.006);
        let rows: Vec<usize> = (0..points.len()).filter(|&r| is_finite_point(&points[r]) && r % 3 != 0).collect();
        let config = PlaneConfig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let want = fit_plane_reference(&points, &rows, &config, &mut rng)?;
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
            let got = pool.install(|| {
                let mut rng = ChaCha8Rng::seed_from_u64(3);
                fit_plane(&points, &rows, &config, &mut rng)
            })?;
            assert_eq!(got, want, "{threads} threads");
        }
        Ok(())
    }

    #[test]
    fn off_plane_rows_are_the_finite_rows_outside_every_plane() -> Result<(), CoreError> {
        let (points, _) = scene(2, 0.004);
        let planes = segment_planes(&points, &PlaneConfig::default())?;
        let inliers: Vec<&[usize]> = planes.iter().map(|p| p.inliers.as_slice()).collect();
        let got = off_plane_rows(&points, &inliers)?;
        // Oracle: membership by search in each (ascending) inlier list.
        let want: Vec<usize> = (0..points.len())
            .filter(|&r| is_finite_point(&points[r]) && planes.iter().all(|p| p.inliers.binary_search(&r).is_err()))
            .collect();
        assert_eq!(got, want);
        assert!(got.len() < points.len() - 1 && !got.is_empty());
        assert_eq!(off_plane_rows(&points, &[])?.len(), points.len() - 1);
        match off_plane_rows(&points, &[&[0, points.len()]]) {
            Err(CoreError::InvalidParameter { name, .. }) => assert_eq!(name, "planes"),
            other => panic!("expected an error, got {other:?}"),
        }
        Ok(())
    }

    #[test]
    fn bad_parameters_are_named() {
        let points = [[0.0, 0.0, 0.0]; 10];
        let name = |config: PlaneConfig| match segment_planes(&points, &config) {
            Err(CoreError::InvalidParameter { name, .. }) => name,
            other => panic!("expected an error, got {other:?}"),
        };
        let d = PlaneConfig::default;
        assert_eq!(name(PlaneConfig { distance_m: 0.0, ..d() }), "distance_m");
        assert_eq!(name(PlaneConfig { max_iterations: 0, ..d() }), "max_iterations");
        assert_eq!(name(PlaneConfig { min_inliers: 2, ..d() }), "min_inliers");
        assert_eq!(name(PlaneConfig { remaining_fraction: 1.5, ..d() }), "remaining_fraction");
        assert_eq!(name(PlaneConfig { remaining_fraction: f64::NAN, ..d() }), "remaining_fraction");
        assert!(matches!(segment_planes(&[[f64::NAN; 3]], &d()), Err(CoreError::InvalidParameter { .. })));
        // A degenerate cloud (all points equal) has no plane: an empty list, not an error.
        assert_eq!(segment_planes(&points, &PlaneConfig { min_inliers: 3, ..d() }).ok(), Some(vec![]));
    }
}
