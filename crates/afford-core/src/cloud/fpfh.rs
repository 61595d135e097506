//! Fast Point Feature Histograms, 33 bins (PCL 1.13 `FPFHEstimation`).
//!
//! # Definition (PCL 1.13's, step for step)
//!
//! - **Arithmetic.** PCL holds points and normals as `float`; so does this module: inputs are
//!   rounded to `f32` and every step below is the `f32` operation PCL's code performs, in the
//!   order Eigen's SSE kernels perform it (a 4-lane dot product is `(a0 b0 + a2 b2) + (a1 b1 +
//!   a3 b3)`), so the feature values, and therefore the bins, are PCL's, not merely close.
//! - **Pair features** ([`pair_features`], PCL's `computePairFeatures`): for points `p1, p2`
//!   with normals `n1, n2`, `d = p2 - p1`, `f4 = |d|`; the source is the point whose normal is
//!   closer to `d` (`acos|n1.d|/f4` compared with `acos|n2.d|/f4`; swapped: `n1 <-> n2`,
//!   `d -> -d`); then the Darboux frame `u = n1`, `v = d x u / |d x u|`, `w = u x v`, and
//!   `f1 = atan2(w.n2, u.n2)`, `f2 = v.n2`, `f3 = u.d / f4`. No features when `f4 = 0`
//!   (duplicate points) or `|d x u| = 0`.
//! - **Neighbourhood.** Every valid point `q` with `|p - q|^2 < radius_m^2` in `f32` (FLANN's
//!   strict rule, `dx^2 + dy^2 + dz^2` summed in that order, against `(float)(r * r)`),
//!   the point itself included, in the order of `pcl::search::KdTree`'s sorted results: by that
//!   `f32` squared distance, ties by row (FLANN's `DistanceIndex` order). The order matters:
//!   PCL sums the weighted histograms in `float`, and another order moves a bin of 100 by up
//!   to ~2e-4.
//! - **SPFH** of `p`: over its `n` neighbours `q != p`, bin `f1` at
//!   `floor(11 (f1 + pi) / (2 pi))`, `f2` and `f3` at `floor(11 (f + 1) / 2)` (clamped to
//!   `0..=10`), each adding `100 / (n - 1)` (`n` counts `p` and the pairs that gave no features).
//! - **FPFH** of `p`: `sum over neighbours q at d2 = |p - q|^2 != 0 of SPFH(q) / d2`, each
//!   11-bin sub-histogram then scaled to sum to 100 (all zeros if it summed to 0); the bins
//!   are summed in `float` in the neighbourhood's order, as PCL sums them. PCL's weight
//!   is the reciprocal of the *squared* distance (FLANN reports squared distances) and PCL leaves
//!   out the `SPFH(p)` term of Rusu et al.'s formula: both are kept here, being PCL's output.
//!
//! # Invalid rows
//!
//! A row is valid when its point and its normal are finite. Invalid rows (Kinect holes, the
//! NaN normals PCL gives points with fewer than three neighbours) are nobody's neighbour, and
//! their own output row is NaN: PCL writes NaN for a non-finite point; for a finite point with
//! a NaN normal PCL bins NaN features (undefined behaviour in C++, bin 0 on x86-64), which
//! this module refuses to imitate. A valid point with no valid neighbour but itself gets zeros,
//! as in PCL.
//!
//! # Example
//! ```
//! use afford_core::cloud::fpfh::{fpfh, FPFH_LEN};
//! // A 5 x 5 patch of a plane, 1 cm apart, normals up.
//! let points: Vec<[f64; 3]> = (0..25).map(|i| [(i % 5) as f64 * 0.01, (i / 5) as f64 * 0.01, 0.0]).collect();
//! let normals = vec![[0.0, 0.0, 1.0]; 25];
//! let features = fpfh(&points, &normals, 0.025)?;
//! assert_eq!(features.len(), 25);
//! // On a plane every pair has f1 = f2 = f3 = 0: all mass in the middle bin of each feature.
//! assert!((features[12][5] - 100.0).abs() < 1e-4 && (features[12][16] - 100.0).abs() < 1e-4);
//! assert_eq!(features[12].len(), FPFH_LEN);
//! # Ok::<(), afford_core::CoreError>(())
//! ```

use rayon::prelude::*;

use crate::cloud::neighbors::{is_finite_point, GridIndex, Neighbor, NeighborIndex};
use crate::error::CoreError;

/// Bins of each of the three angular features (PCL's `nr_bins_f1_ = nr_bins_f2_ = nr_bins_f3_`).
pub const FPFH_BINS: usize = 11;
/// Length of one FPFH signature: 3 x 11 (PCL's `FPFHSignature33`).
pub const FPFH_LEN: usize = 3 * FPFH_BINS;

/// PCL's `d_pi_ = 1.0f / (2.0f * (float) M_PI)`, in `float` as PCL computes it.
pub(crate) const D_PI_F32: f32 = 1.0 / (2.0 * std::f32::consts::PI);

/// Where ties of `acos` are checked exactly: for `| |a1| - |a2| |` above this, `acos` being
/// decreasing with slope magnitude >= 1 and `acosf` off by < 1 ulp (< 1.2e-7 on `[0, pi/2]`), the
/// comparison of the two `acosf` values is the comparison of `|a1|` and `|a2|`; below it, `acosf`
/// is called as PCL calls it, because close inputs may round to the same output.
const ACOS_TIE_BAND: f32 = 1e-6;

/// A 3-vector as PCL's 4-lane `Vector4f` with `w = 0`.
type V3 = [f32; 3];

/// Eigen's SSE dot product of two 4-vectors whose fourth lanes multiply to `+0`: the products
/// are summed `(p0 + p2) + (p1 + p3)`.
#[inline]
fn dot(a: V3, b: V3) -> f32 {
    (a[0] * b[0] + a[2] * b[2]) + (a[1] * b[1] + 0.0)
}

/// Eigen's `norm()` of a 4-vector with `w = 0`: `sqrt((x^2 + z^2) + (y^2 + 0))`.
#[inline]
fn norm(a: V3) -> f32 {
    dot(a, a).sqrt()
}

/// Eigen's `cross3` (the SSE kernel: two swizzled products, then a subtraction).
#[inline]
fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

#[inline]
fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Whether `acosf(x1) > acosf(x2)` for `x1, x2` in `[0, 1]`, calling `acosf` only where the
/// answer is not decided by the order of the inputs (see [`ACOS_TIE_BAND`]).
#[inline]
fn acos_greater(x1: f32, x2: f32) -> bool {
    // Beyond 1 (a rounding of a unit cosine) acosf is NaN and PCL's comparison false.
    if x1 <= 1.0 && x2 <= 1.0 && (x1 - x2).abs() > ACOS_TIE_BAND {
        x1 < x2
    } else if x1 == x2 {
        // Equal inputs (parallel normals on a plane): equal outputs, NaN never compares equal.
        false
    } else {
        x1.acos() > x2.acos()
    }
}

/// PCL's `computePairFeatures(p1, n1, p2, n2)`: `[f1, f2, f3, f4]` as defined in the
/// [module docs](self), in `f32` as PCL computes them, or `None` where PCL returns `false`
/// (coincident points, or `d x n1 = 0`).
///
/// # Example
/// ```
/// use afford_core::cloud::fpfh::pair_features;
/// // Two points of a plane with equal normals: the frame sees no turn.
/// let [f1, f2, f3, f4] = pair_features([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.01, 0.0, 0.0], [0.0, 0.0, 1.0]).unwrap();
/// assert_eq!((f1, f2, f3), (0.0, 0.0, 0.0));
/// assert!((f4 - 0.01).abs() < 1e-9);
/// assert!(pair_features([0.0; 3], [0.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0]).is_none());
/// ```
#[inline]
pub fn pair_features(p1: [f32; 3], n1: [f32; 3], p2: [f32; 3], n2: [f32; 3]) -> Option<[f32; 4]> {
    let mut d = sub(p2, p1);
    let f4 = norm(d);
    if f4 == 0.0 {
        return None;
    }
    let angle1 = dot(n1, d) / f4;
    let angle2 = dot(n2, d) / f4;
    let (u, n2, f3) = if acos_greater(angle1.abs(), angle2.abs()) {
        d = [-d[0], -d[1], -d[2]];
        (n2, n1, -angle2)
    } else {
        (n1, n2, angle1)
    };
    let v = cross(d, u);
    let v_norm = norm(v);
    if v_norm == 0.0 {
        return None;
    }
    let v = [v[0] / v_norm, v[1] / v_norm, v[2] / v_norm];
    let w = cross(u, v);
    let f2 = dot(v, n2);
    let f1 = dot(w, n2).atan2(dot(u, n2));
    Some([f1, f2, f3, f4])
}

/// PCL's bin of an angle in `[-pi, pi]`: `floor(bins * ((f + M_PI) * d_pi_))` in `double`,
/// clamped to `0..bins` (NaN, which cannot occur on valid rows, would give bin 0).
#[inline]
pub(crate) fn angle_bin(f: f32, bins: usize) -> usize {
    let raw = bins as f64 * ((f as f64 + std::f64::consts::PI) * D_PI_F32 as f64);
    // `as` truncates (= floor for raw >= 0) and saturates negatives and NaN to 0, as
    // `floor().max(0.0)` would: the same bin without a libm call.
    (raw as usize).min(bins - 1)
}

/// PCL's bin of a cosine in `[-1, 1]`: `floor(bins * ((f + 1.0) * 0.5))`, clamped.
#[inline]
fn cosine_bin(f: f32, bins: usize) -> usize {
    let raw = bins as f64 * ((f as f64 + 1.0) * 0.5);
    (raw as usize).min(bins - 1) // as in `angle_bin`
}

/// The valid rows' neighbourhoods: for valid row `i`, `of(i)` lists `(row, d2)` of every
/// valid point within the radius (itself included), sorted by `d2` then row.
struct Neighborhoods {
    /// Indexed by row (empty for invalid rows).
    lists: Vec<Vec<(u32, f32)>>,
}

impl Neighborhoods {
    fn of(&self, row: usize) -> &[(u32, f32)] {
        &self.lists[row]
    }
}

/// FLANN's squared distance (`L2_Simple<float>`): `((0 + dx^2) + dy^2) + dz^2`, `dx = q.x - p.x`.
#[inline]
fn flann_distance_sq(q: V3, p: V3) -> f32 {
    let (dx, dy, dz) = (q[0] - p[0], q[1] - p[1], q[2] - p[2]);
    dx * dx + dy * dy + dz * dz
}

/// The search cloud: valid rows widened to `f64`, invalid ones NaN (which indexes leave out).
fn searched_rows(points: &[V3], valid: &[bool]) -> Vec<[f64; 3]> {
    points
        .iter()
        .zip(valid)
        .map(|(p, &ok)| if ok { [p[0] as f64, p[1] as f64, p[2] as f64] } else { [f64::NAN; 3] })
        .collect()
}

fn no_valid_row(n: usize) -> CoreError {
    CoreError::invalid(
        "points",
        format!("{n} rows, none with a finite point and normal"),
        "must have at least one valid row",
    )
}

/// The neighbourhood of every valid row from a [`GridIndex`] whose cells are the radius
/// widened by 1e-5 (far more than the `f32` rounding of a squared distance, a few 1e-7
/// relative): the 3 x 3 x 3 block holds every candidate, then the `f32` rule decides. The
/// same sets and order as [`neighborhoods_reference`].
fn neighborhoods(points: &[V3], valid: &[bool], radius_m: f64) -> Result<Neighborhoods, CoreError> {
    let searched = searched_rows(points, valid);
    let grid = GridIndex::for_radius(&searched, radius_m).map_err(|_| no_valid_row(points.len()))?;
    // PCL's bound: the double radius squared, then rounded to float.
    let bound_sq = (radius_m * radius_m) as f32;
    let rows = grid.rows();
    let per_slot = grid.map_blocks(|slot, block| {
        let q = points[rows[slot] as usize];
        let mut list = Vec::new();
        for r in block {
            for s in r.clone() {
                let row = rows[s];
                let d2 = flann_distance_sq(q, points[row as usize]);
                if d2 < bound_sq {
                    list.push((row, d2));
                }
            }
        }
        // FLANN's sorted order: (distance, index); its indices increase with the row. The key
        // packs both (a non-negative float's bits order as the float).
        list.sort_unstable_by_key(|&(row, d2)| (u64::from(d2.to_bits()) << 32) | u64::from(row));
        list
    });
    let mut lists = vec![Vec::new(); points.len()];
    for (&row, list) in rows.iter().zip(per_slot) {
        lists[row as usize] = list;
    }
    Ok(Neighborhoods { lists })
}

/// The k-d tree search [`neighborhoods`] replaced, kept as its reference (tests, benches).
fn neighborhoods_reference(points: &[V3], valid: &[bool], radius_m: f64) -> Result<Neighborhoods, CoreError> {
    let searched = searched_rows(points, valid);
    let index = NeighborIndex::new(&searched).map_err(|_| no_valid_row(points.len()))?;
    let bound_sq = (radius_m * radius_m) as f32;
    let wide_m = radius_m * (1.0 + 1e-5);
    let lists = (0..points.len())
        .into_par_iter()
        .map_init(Vec::<Neighbor>::new, |found, row| {
            let mut list = Vec::new();
            if valid[row] {
                index.radius_unsorted(&searched[row], wide_m, found);
                let q = points[row];
                for n in found.iter() {
                    let d2 = flann_distance_sq(q, points[n.index]);
                    if d2 < bound_sq {
                        // Rows are < u32::MAX: NeighborIndex refuses larger clouds.
                        list.push((n.index as u32, d2));
                    }
                }
                list.sort_unstable_by(|a: &(u32, f32), b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            }
            list
        })
        .collect();
    Ok(Neighborhoods { lists })
}

/// PCL's `computePointSPFHSignature` of `row` over its neighbourhood.
fn spfh(row: usize, neighbors: &[(u32, f32)], points: &[V3], normals: &[V3]) -> [f32; FPFH_LEN] {
    let mut hist = [0f32; FPFH_LEN];
    if neighbors.len() < 2 {
        return hist;
    }
    let incr = 100.0f32 / (neighbors.len() - 1) as f32;
    let (p, n) = (points[row], normals[row]);
    for &(q, _) in neighbors {
        let q = q as usize;
        if q == row {
            continue;
        }
        let Some([f1, f2, f3, _]) = pair_features(p, n, points[q], normals[q]) else { continue };
        hist[angle_bin(f1, FPFH_BINS)] += incr;
        hist[FPFH_BINS + cosine_bin(f2, FPFH_BINS)] += incr;
        hist[2 * FPFH_BINS + cosine_bin(f3, FPFH_BINS)] += incr;
    }
    hist
}

/// PCL's `weightPointSPFHSignature`: the neighbours' SPFH weighted by `1 / d2`, each 11-bin
/// part scaled to sum to 100: the bins summed in `float` in the neighbours' order (PCL's
/// sorted FLANN results), the part totals in `double`, as PCL.
fn weighted(neighbors: &[(u32, f32)], spfh: &[[f32; FPFH_LEN]]) -> [f32; FPFH_LEN] {
    let mut hist = [0f32; FPFH_LEN];
    let mut sums = [0f64; 3];
    for &(q, d2) in neighbors {
        if d2 == 0.0 {
            continue;
        }
        let weight = 1.0f32 / d2;
        let s = &spfh[q as usize];
        for part in 0..3 {
            for b in part * FPFH_BINS..(part + 1) * FPFH_BINS {
                let val = s[b] * weight;
                sums[part] += val as f64;
                hist[b] += val;
            }
        }
    }
    for (part, &sum) in sums.iter().enumerate() {
        let factor = if sum != 0.0 { 100.0 / sum } else { 0.0 };
        for value in &mut hist[part * FPFH_BINS..(part + 1) * FPFH_BINS] {
            *value = (*value as f64 * factor) as f32;
        }
    }
    hist
}

/// Rounds rows to `f32` (PCL's `float` clouds).
pub(crate) fn to_f32(rows: &[[f64; 3]]) -> Vec<V3> {
    rows.iter().map(|r| [r[0] as f32, r[1] as f32, r[2] as f32]).collect()
}

/// Checks that `points` and `normals` are non-empty and of one length.
pub(crate) fn check_pairs(points: &[[f64; 3]], normals: &[[f64; 3]]) -> Result<(), CoreError> {
    if points.is_empty() {
        return Err(CoreError::invalid("points", "0 rows", "must not be empty"));
    }
    if normals.len() != points.len() {
        return Err(CoreError::Shape {
            name: "normals".into(),
            got: format!("({}, 3)", normals.len()),
            expected: format!("({}, 3), one normal per point", points.len()),
        });
    }
    Ok(())
}

/// The FPFH-33 signature of every row of `points` (see the [module docs](self) for the
/// definition), with `normals` one per point and neighbours within `radius_m`.
///
/// Rows whose point or normal is not finite get NaN signatures and are nobody's neighbour.
/// Computed in parallel (rayon), each row independently: bit-identical for any thread count.
///
/// # Errors
/// [`CoreError::InvalidParameter`] for empty `points`, a `radius_m` that is not finite and
/// positive, or a cloud without any valid row; [`CoreError::Shape`] if `normals` and `points`
/// differ in length.
pub fn fpfh(points: &[[f64; 3]], normals: &[[f64; 3]], radius_m: f64) -> Result<Vec<[f32; FPFH_LEN]>, CoreError> {
    fpfh_with(points, normals, radius_m, neighborhoods)
}

/// [`fpfh`] over the k-d tree neighbourhoods it used before the grid, kept as its reference
/// (the same sets in the same order, so the same bits; benches time the two side by side).
///
/// # Errors
/// As [`fpfh`].
pub fn fpfh_reference(
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    radius_m: f64,
) -> Result<Vec<[f32; FPFH_LEN]>, CoreError> {
    fpfh_with(points, normals, radius_m, neighborhoods_reference)
}

type Search = fn(&[V3], &[bool], f64) -> Result<Neighborhoods, CoreError>;

fn fpfh_with(
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    radius_m: f64,
    search: Search,
) -> Result<Vec<[f32; FPFH_LEN]>, CoreError> {
    check_pairs(points, normals)?;
    if !(radius_m.is_finite() && radius_m > 0.0) {
        return Err(CoreError::invalid("radius_m", radius_m, "must be finite and > 0"));
    }
    let valid: Vec<bool> = points.iter().zip(normals).map(|(p, n)| is_finite_point(p) && is_finite_point(n)).collect();
    let (points, normals) = (to_f32(points), to_f32(normals));
    let hoods = search(&points, &valid, radius_m)?;
    let spfhs: Vec<[f32; FPFH_LEN]> =
        (0..points.len()).into_par_iter().map(|row| spfh(row, hoods.of(row), &points, &normals)).collect();
    Ok((0..points.len())
        .into_par_iter()
        .map(|row| if valid[row] { weighted(hoods.of(row), &spfhs) } else { [f32::NAN; FPFH_LEN] })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// An independent oracle of the pair features in `f64`, written from Rusu's definition
    /// with vectors (no PCL operation order): agrees with the `f32` path to ~1e-5.
    fn pair_f64(p1: [f64; 3], n1: [f64; 3], p2: [f64; 3], n2: [f64; 3]) -> Option<[f64; 4]> {
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
        };
        let d = [p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]];
        let len = dot(d, d).sqrt();
        if len == 0.0 {
            return None;
        }
        let (a1, a2) = (dot(n1, d) / len, dot(n2, d) / len);
        let (u, n2, d, f3) =
            if a1.abs().acos() > a2.abs().acos() { (n2, n1, [-d[0], -d[1], -d[2]], -a2) } else { (n1, n2, d, a1) };
        let v = cross(d, u);
        let vl = dot(v, v).sqrt();
        let v = [v[0] / vl, v[1] / vl, v[2] / vl];
        let w = cross(u, v);
        Some([dot(w, n2).atan2(dot(u, n2)), dot(v, n2), f3, len])
    }

    fn unit(rng: &mut ChaCha8Rng) -> [f64; 3] {
        loop {
            let v: [f64; 3] = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.1 && l < 1.0 {
                return [v[0] / l, v[1] / l, v[2] / l];
            }
        }
    }

    fn f32s(v: [f64; 3]) -> [f32; 3] {
        [v[0] as f32, v[1] as f32, v[2] as f32]
    }

    fn f64s(v: [f32; 3]) -> [f64; 3] {
        [v[0] as f64, v[1] as f64, v[2] as f64]
    }

    #[test]
    fn pair_features_agree_with_an_f64_oracle() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..10_000 {
            let p1 = f32s([rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)]);
            let p2 = f32s([rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)]);
            let (n1, n2) = (f32s(unit(&mut rng)), f32s(unit(&mut rng)));
            let got = pair_features(p1, n1, p2, n2).expect("random pairs are not degenerate");
            let want = pair_f64(f64s(p1), f64s(n1), f64s(p2), f64s(n2)).expect("random pairs are not degenerate");
            for k in 0..4 {
                assert!((got[k] as f64 - want[k]).abs() < 1e-4, "f{} {} vs {}", k + 1, got[k], want[k]);
            }
        }
    }

    #[test]
    fn acos_shortcut_equals_calling_acos() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for i in 0..200_000 {
            // Half the pairs are within a few ulps of each other, where ties matter.
            let x1: f32 = rng.random_range(0.0..1.0) * if i % 3 == 0 { 1e-6 } else { 1.0 };
            let x2 = if i % 2 == 0 {
                f32::from_bits(x1.to_bits().wrapping_add(rng.random_range(0..4)))
            } else {
                rng.random_range(0.0..1.0)
            };
            let x2 = if i % 5 == 0 { 1.0 + f32::EPSILON } else { x2.min(1.0) };
            assert_eq!(acos_greater(x1, x2), x1.acos() > x2.acos(), "{x1} {x2}");
        }
    }

    #[test]
    fn degenerate_pairs_give_none() {
        let n = [0.0, 0.0, 1.0];
        assert!(pair_features([1.0, 2.0, 3.0], n, [1.0, 2.0, 3.0], n).is_none());
        // d parallel to both normals: d x u = 0.
        assert!(pair_features([0.0; 3], n, [0.0, 0.0, 0.5], n).is_none());
    }

    #[test]
    fn bins_follow_pcl_formulas() {
        assert_eq!(angle_bin(-std::f32::consts::PI, 11), 0);
        assert_eq!(angle_bin(0.0, 11), 5);
        assert_eq!(angle_bin(std::f32::consts::PI, 11), 10); // clamped from 11
        assert_eq!(cosine_bin(-1.0, 11), 0);
        assert_eq!(cosine_bin(1.0, 11), 10);
        assert_eq!(cosine_bin(0.0, 11), 5);
        assert_eq!(cosine_bin(-0.9, 11), 0);
        assert_eq!(cosine_bin(-0.8, 11), 1);
    }

    /// A brute-force oracle of the whole FPFH in f64 with O(n^2) neighbour search.
    fn fpfh_oracle(points: &[[f64; 3]], normals: &[[f64; 3]], r: f64) -> Vec<Vec<f64>> {
        let n = points.len();
        let hood = |i: usize| -> Vec<(usize, f64)> {
            (0..n)
                .filter_map(|j| {
                    let d = [points[i][0] - points[j][0], points[i][1] - points[j][1], points[i][2] - points[j][2]];
                    let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    (d2 < r * r).then_some((j, d2))
                })
                .collect()
        };
        let spfh: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let h = hood(i);
                let mut hist = vec![0.0; 33];
                for &(j, _) in &h {
                    if j == i {
                        continue;
                    }
                    if let Some([f1, f2, f3, _]) = pair_f64(points[i], normals[i], points[j], normals[j]) {
                        let b = |x: f64| (x.floor().max(0.0) as usize).min(10);
                        hist[b(11.0 * (f1 + std::f64::consts::PI) / (2.0 * std::f64::consts::PI))] +=
                            100.0 / (h.len() - 1) as f64;
                        hist[11 + b(11.0 * (f2 + 1.0) / 2.0)] += 100.0 / (h.len() - 1) as f64;
                        hist[22 + b(11.0 * (f3 + 1.0) / 2.0)] += 100.0 / (h.len() - 1) as f64;
                    }
                }
                hist
            })
            .collect();
        (0..n)
            .map(|i| {
                let mut out = vec![0.0; 33];
                for (j, d2) in hood(i) {
                    if d2 > 0.0 {
                        for b in 0..33 {
                            out[b] += spfh[j][b] / d2;
                        }
                    }
                }
                for part in 0..3 {
                    let s: f64 = out[part * 11..part * 11 + 11].iter().sum();
                    if s > 0.0 {
                        out[part * 11..part * 11 + 11].iter_mut().for_each(|v| *v *= 100.0 / s);
                    }
                }
                out
            })
            .collect()
    }

    /// A bumpy surface z = f(x, y) sampled on a jittered grid, with its analytic normals.
    fn surface(n_side: usize, seed: u64) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut points, mut normals) = (Vec::new(), Vec::new());
        for i in 0..n_side {
            for j in 0..n_side {
                let x = i as f64 * 0.01 + rng.random_range(-0.003..0.003);
                let y = j as f64 * 0.01 + rng.random_range(-0.003..0.003);
                let z = 0.05 * (x * 20.0).sin() * (y * 15.0).cos();
                let (gx, gy) = (
                    0.05 * 20.0 * (x * 20.0).cos() * (y * 15.0).cos(),
                    -0.05 * 15.0 * (x * 20.0).sin() * (y * 15.0).sin(),
                );
                let l = (gx * gx + gy * gy + 1.0).sqrt();
                // Round to f32 first, so the oracle sees PCL's inputs.
                points.push(f64s(f32s([x, y, z])));
                normals.push(f64s(f32s([-gx / l, -gy / l, 1.0 / l])));
            }
        }
        (points, normals)
    }

    #[test]
    fn fpfh_agrees_with_a_brute_force_oracle() -> Result<(), CoreError> {
        let (points, normals) = surface(20, 5);
        let got = fpfh(&points, &normals, 0.025)?;
        let want = fpfh_oracle(&points, &normals, 0.025);
        let mut worst = 0.0f64;
        for (g, w) in got.iter().zip(&want) {
            for b in 0..33 {
                worst = worst.max((g[b] as f64 - w[b]).abs());
            }
        }
        // f32 against f64: bins agree (a moved pair would show as >= 1), sums to ~1e-4.
        assert!(worst < 1e-3, "worst bin difference {worst}");
        for g in &got {
            for part in 0..3 {
                let s: f32 = g[part * 11..part * 11 + 11].iter().sum();
                assert!((s - 100.0).abs() < 1e-3, "sub-histogram sums to {s}");
            }
        }
        Ok(())
    }

    #[test]
    fn invalid_rows_are_nan_and_nobodys_neighbor() -> Result<(), CoreError> {
        let (mut points, mut normals) = surface(10, 6);
        let clean = fpfh(&points, &normals, 0.025)?;
        // Appending a NaN point and a NaN-normal point far away... and in the middle.
        points.push([f64::NAN, 0.0, 0.0]);
        normals.push([0.0, 0.0, 1.0]);
        points.push(points[45]);
        normals.push([f64::NAN; 3]);
        let got = fpfh(&points, &normals, 0.025)?;
        assert!(got[100].iter().all(|v| v.is_nan()) && got[101].iter().all(|v| v.is_nan()));
        assert_eq!(&got[..100], &clean[..]);
        Ok(())
    }

    #[test]
    fn isolated_point_gets_zeros() -> Result<(), CoreError> {
        let got = fpfh(&[[0.0; 3], [1.0, 0.0, 0.0]], &[[0.0, 0.0, 1.0]; 2], 0.1)?;
        assert!(got.iter().all(|row| row.iter().all(|&v| v == 0.0)));
        Ok(())
    }

    #[test]
    fn bad_input_is_refused_by_name() {
        let p = [[0.0; 3]];
        let n = [[0.0, 0.0, 1.0]];
        let name = |e: CoreError| match e {
            CoreError::InvalidParameter { name, .. } | CoreError::Shape { name, .. } => name,
            other => panic!("unexpected {other}"),
        };
        assert_eq!(fpfh(&[], &[], 0.1).map_err(name), Err("points".to_string()));
        assert_eq!(fpfh(&p, &[], 0.1).map_err(name), Err("normals".to_string()));
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(fpfh(&p, &n, r).map_err(name), Err("radius_m".to_string()));
        }
        assert_eq!(fpfh(&[[f64::NAN; 3]], &n, 0.1).map_err(name), Err("points".to_string()));
    }

    #[test]
    fn bit_identical_for_one_and_two_threads() -> Result<(), Box<dyn std::error::Error>> {
        let (points, normals) = surface(40, 7);
        let run = |threads: usize| -> Result<Vec<[f32; FPFH_LEN]>, Box<dyn std::error::Error>> {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
            Ok(pool.install(|| fpfh(&points, &normals, 0.03))?)
        };
        let (one, two) = (run(1)?, run(2)?);
        let bits = |v: &Vec<[f32; FPFH_LEN]>| v.iter().flat_map(|r| r.map(f32::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&one), bits(&two));
        Ok(())
    }

    #[test]
    fn grid_neighbourhoods_equal_the_kd_tree_reference() -> Result<(), Box<dyn std::error::Error>> {
        let (mut points, mut normals) = surface(40, 8);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for _ in 0..300 {
            points.push([rng.random_range(0.0..0.4), rng.random_range(0.0..0.4), rng.random_range(-0.05..0.05)]);
            normals.push(unit(&mut rng));
        }
        points[17] = [f64::NAN; 3];
        normals[33] = [f64::NAN; 3];
        points.push(points[100]); // a duplicate point
        normals.push(normals[100]);
        let valid: Vec<bool> =
            points.iter().zip(&normals).map(|(p, n)| is_finite_point(p) && is_finite_point(n)).collect();
        let p32 = to_f32(&points);
        for radius_m in [0.005, 0.0125, 0.025, 0.06] {
            let want = neighborhoods_reference(&p32, &valid, radius_m)?;
            for threads in [1, 2] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
                let got = pool.install(|| neighborhoods(&p32, &valid, radius_m))?;
                for row in 0..points.len() {
                    let bits = |l: &[(u32, f32)]| l.iter().map(|&(r, d)| (r, d.to_bits())).collect::<Vec<_>>();
                    assert_eq!(bits(got.of(row)), bits(want.of(row)), "radius {radius_m} row {row}");
                }
            }
        }
        Ok(())
    }

    #[test]
    fn bins_by_cast_equal_bins_by_floor() {
        let floor_bin = |raw: f64, bins: usize| (raw.floor().max(0.0) as usize).min(bins - 1);
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let specials = [0.0f32, -0.0, 1.0, -1.0, std::f32::consts::PI, -std::f32::consts::PI, f32::NAN, 2.0, -2.0];
        for i in 0..100_000 {
            let f = if i < specials.len() { specials[i] } else { rng.random_range(-3.2f32..3.2) };
            let a = 11.0 * ((f as f64 + std::f64::consts::PI) * D_PI_F32 as f64);
            assert_eq!(angle_bin(f, 11), floor_bin(a, 11), "angle {f}");
            assert_eq!(cosine_bin(f, 11), floor_bin(11.0 * ((f as f64 + 1.0) * 0.5), 11), "cosine {f}");
        }
    }

    #[test]
    fn fpfh_equals_its_reference_bit_for_bit() -> Result<(), CoreError> {
        let (points, normals) = surface(30, 10);
        let bits = |v: &Vec<[f32; FPFH_LEN]>| v.iter().flat_map(|r| r.map(f32::to_bits)).collect::<Vec<_>>();
        for radius_m in [0.015, 0.03] {
            assert_eq!(bits(&fpfh(&points, &normals, radius_m)?), bits(&fpfh_reference(&points, &normals, radius_m)?));
        }
        Ok(())
    }
}
