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
//! Hypotheses are drawn in PCL's sequential order and scored in batches of
//! [`BATCH`] per pass over the points (one pass reads the cloud once for all of them), the
//! passes split over rayon in fixed chunks; the adaptive stop is then applied to the batch in
//! order, so the result is that of the sequential loop, bit-identical for any thread count.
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

/// Points per rayon work item when scoring (fixed, so the split does not depend on threads).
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

/// The points' coordinates as three contiguous columns (the scoring loop vectorises).
struct Columns {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

impl Columns {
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
                    counts[slot] = count_within(&self.x[lo..hi], &self.y[lo..hi], &self.z[lo..hi], m, distance_m);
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
fn count_within(x: &[f64], y: &[f64], z: &[f64], m: &[f64; 4], distance_m: f64) -> usize {
    // Branch-free so the loop vectorises.
    x.iter()
        .zip(y)
        .zip(z)
        .map(|((&x, &y), &z)| usize::from((m[0] * x + m[1] * y + m[2] * z + m[3]).abs() < distance_m))
        .sum()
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

/// The least-squares plane of the points at `positions` (PCL's `optimizeModelCoefficients`).
fn least_squares(columns: &Columns, positions: &[usize]) -> Option<[f64; 4]> {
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
    let columns = Columns::gather(points, rows);
    Ok(fit_columns(&columns, config, rng).map(|(coefficients, positions)| Plane {
        coefficients,
        inliers: positions.into_iter().map(|i| rows[i]).collect(),
    }))
}

fn fit_columns(columns: &Columns, config: &PlaneConfig, rng: &mut ChaCha8Rng) -> Option<([f64; 4], Vec<usize>)> {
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
        let Some(plane) = fit_plane(points, &remaining, config, &mut rng)? else { break };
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
        assert_eq!(one.len(), two.len());
        for (a, b) in one.iter().zip(&two) {
            assert_eq!(a.coefficients.map(f64::to_bits), b.coefficients.map(f64::to_bits));
            assert_eq!(a.inliers, b.inliers);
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
