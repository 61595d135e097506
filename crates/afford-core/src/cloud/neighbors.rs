//! K nearest and radius neighbours over the finite points of a cloud (kiddo k-d tree).
//!
//! [`NeighborIndex`] is the one neighbour search of `cloud/`: every kernel that asks "which
//! points are near this one" (normals, Euclidean clusters, FPFH, VFH, supervoxels) asks it here,
//! so every kernel sees the same neighbourhoods.
//!
//! # Definition
//!
//! - **Rows.** The index is built from `&[[f64; 3]]`; rows with a non-finite coordinate (Kinect
//!   holes) are left out, and every result names points by their row in the input
//!   ([`Neighbor::index`]), NaN rows counted, so callers index their own arrays with it.
//! - **Distance.** `d2 = dx * dx + dy * dy + dz * dz` in `f64`, with `dx = p.x - q.x` (in that
//!   order of operations: the results are exact functions of it, not of the tree's internals).
//! - **K nearest** ([`NeighborIndex::knn`]): the `min(k, len)` points of smallest `d2`, sorted by
//!   `d2` then by row. Ties at the k-th place are broken by row too, so the set is fully
//!   defined (FLANN, under PCL, leaves boundary ties to its traversal order).
//! - **Radius** ([`NeighborIndex::radius`]): every point with `d2 < radius_m^2`, strictly, sorted
//!   by `d2` then by row. This is PCL's rule: `KdTreeFLANN::radiusSearch` hands FLANN the squared
//!   radius and FLANN's `RadiusResultSet::addPoint` keeps `dist < radius`, and sorts by
//!   (distance, index). PCL compares in `float`; here the comparison is in `f64`, so a point within
//!   a `float` rounding (about 1e-7 relative) of the sphere may fall on the other side.
//! - A query point that is itself in the cloud is its own first neighbour, at `d2 = 0` (as in
//!   PCL); kernels that exclude it do so themselves. A non-finite query has no neighbours.
//!
//! # Example
//! ```
//! use afford_core::cloud::neighbors::NeighborIndex;
//! let points = [[0.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
//! let index = NeighborIndex::new(&points)?;
//! assert_eq!(index.len(), 3);
//! let mut out = Vec::new();
//! index.knn(&[0.9, 0.0, 0.0], 2, &mut out);
//! assert_eq!(out.iter().map(|n| n.index).collect::<Vec<_>>(), [2, 0]);
//! index.radius(&[0.0, 0.0, 0.0], 1.0, &mut out); // strict: the point at 1.0 m is outside
//! assert_eq!(out.iter().map(|n| n.index).collect::<Vec<_>>(), [0]);
//! # Ok::<(), afford_core::CoreError>(())
//! ```

use std::cmp::Ordering;
use std::num::NonZeroUsize;

use kiddo::{ImmutableKdTree, SquaredEuclidean};

use crate::error::CoreError;

/// A candidate whose tree distance is within this relative margin of a boundary is re-checked
/// with the exact formula: far wider than any rounding difference between the tree's distance
/// and ours (a few ulps), far narrower than real gaps between neighbours.
const MARGIN: f64 = 1e-9;

/// One neighbour of a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbor {
    /// Row of the neighbour in the points the index was built from (non-finite rows counted).
    pub index: usize,
    /// Squared Euclidean distance to the query point, in m².
    pub distance_sq_m2: f64,
}

/// Which neighbourhood a kernel uses: PCL's `setKSearch(k)` or `setRadiusSearch(r)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Search {
    /// The `k` nearest points (the query point itself included when it is in the cloud).
    Knn(usize),
    /// Every point strictly closer than this radius, in metres.
    RadiusM(f64),
}

impl Search {
    /// Checks the parameter (`k >= min_k`; radius finite and > 0), naming it as the Python
    /// keyword (`k` or `radius_m`), and that `k` does not exceed the `finite` points.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] naming `k` or `radius_m`.
    pub fn validate(&self, min_k: usize, finite: usize) -> Result<(), CoreError> {
        match *self {
            Search::Knn(k) if k < min_k => Err(CoreError::invalid("k", k, format!("must be at least {min_k}"))),
            Search::Knn(k) if k > finite => {
                Err(CoreError::invalid("k", k, format!("must not exceed the cloud's {finite} finite points")))
            }
            Search::Knn(_) => Ok(()),
            Search::RadiusM(r) if !(r.is_finite() && r > 0.0) => {
                Err(CoreError::invalid("radius_m", r, "must be finite and > 0"))
            }
            Search::RadiusM(_) => Ok(()),
        }
    }
}

/// A k-d tree over the finite rows of a cloud; see the [module docs](self) for the definition.
///
/// Built once, then queried from any number of threads (`&self` queries, `Sync`).
pub struct NeighborIndex {
    tree: ImmutableKdTree<f64, 3>,
    /// The finite points, in row order; the tree's items index this.
    points: Vec<[f64; 3]>,
    /// `rows[i]` is the input row of `points[i]` (increasing).
    rows: Vec<usize>,
    n_rows: usize,
}

impl std::fmt::Debug for NeighborIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NeighborIndex").field("n_rows", &self.n_rows).field("finite", &self.points.len()).finish()
    }
}

/// Whether all three coordinates of `p` are finite: the rows every kernel keeps.
#[inline]
pub fn is_finite_point(p: &[f64; 3]) -> bool {
    p[0].is_finite() && p[1].is_finite() && p[2].is_finite()
}

/// The squared distance of the module definition: `dx * dx + dy * dy + dz * dz`, `dx = p.x - q.x`.
#[inline]
pub fn distance_sq(p: &[f64; 3], q: &[f64; 3]) -> f64 {
    let dx = p[0] - q[0];
    let dy = p[1] - q[1];
    let dz = p[2] - q[2];
    dx * dx + dy * dy + dz * dz
}

fn by_distance_then_row(a: &Neighbor, b: &Neighbor) -> Ordering {
    a.distance_sq_m2.total_cmp(&b.distance_sq_m2).then(a.index.cmp(&b.index))
}

impl NeighborIndex {
    /// Builds the index over the finite rows of `points`.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] naming `points` if no row is finite (an empty cloud
    /// included), or if the cloud has more than `u32::MAX` finite rows.
    pub fn new(points: &[[f64; 3]]) -> Result<Self, CoreError> {
        let mut finite = Vec::with_capacity(points.len());
        let mut rows = Vec::with_capacity(points.len());
        for (row, p) in points.iter().enumerate() {
            if is_finite_point(p) {
                finite.push(*p);
                rows.push(row);
            }
        }
        if finite.is_empty() {
            return Err(CoreError::invalid(
                "points",
                format!("{} rows, none finite", points.len()),
                "must have at least one finite row",
            ));
        }
        let tree = ImmutableKdTree::<f64, 3>::new_from_slice(&finite)
            .map_err(|e| CoreError::invalid("points", format!("{} finite rows", finite.len()), e.to_string()))?;
        Ok(Self { tree, points: finite, rows, n_rows: points.len() })
    }

    /// Number of finite points (the ones searched).
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: an index holds at least one finite point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Number of rows of the input, non-finite ones included.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// The input rows of the finite points, increasing.
    pub fn rows(&self) -> &[usize] {
        &self.rows
    }

    /// The finite points, in the order of [`Self::rows`].
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// Writes the `min(k, len)` nearest finite points to `query` into `out` (cleared first),
    /// sorted by squared distance then row. `k = 0` or a non-finite query gives no neighbours.
    pub fn knn(&self, query: &[f64; 3], k: usize, out: &mut Vec<Neighbor>) {
        out.clear();
        let k = k.min(self.points.len());
        if k == 0 || !is_finite_point(query) {
            return;
        }
        // One more than asked: a clear gap after the k-th proves the tree's set is the exact set.
        let asked = (k + 1).min(self.points.len());
        let Some(asked_nz) = NonZeroUsize::new(asked) else { return };
        let found = self.tree.query(query).nearest_n::<SquaredEuclidean<f64>>(asked_nz).execute();
        out.extend(found.iter().map(|r| self.neighbor(query, r.item as usize)));
        out.sort_unstable_by(by_distance_then_row);
        if asked > k {
            let kth = out[k - 1].distance_sq_m2;
            if out[k].distance_sq_m2 <= kth * (1.0 + MARGIN) {
                // A (near) tie at the boundary: take every point as near as the k-th and let
                // the row decide.
                self.within_inclusive(query, kth * (1.0 + MARGIN), out);
                out.retain(|n| n.distance_sq_m2 <= kth);
                out.sort_unstable_by(by_distance_then_row);
            }
            out.truncate(k);
        }
    }

    /// Runs `search` ([`Self::knn`] or [`Self::radius`]): sorted by squared distance then row.
    pub fn search(&self, query: &[f64; 3], search: Search, out: &mut Vec<Neighbor>) {
        match search {
            Search::Knn(k) => self.knn(query, k, out),
            Search::RadiusM(r) => self.radius(query, r, out),
        }
    }

    /// Writes every finite point with squared distance `< radius_m^2` to `query` into `out`
    /// (cleared first), sorted by squared distance then row. A non-finite query or a radius
    /// that is not positive gives no neighbours (kernels validate their radius before asking).
    pub fn radius(&self, query: &[f64; 3], radius_m: f64, out: &mut Vec<Neighbor>) {
        self.radius_unsorted(query, radius_m, out);
        out.sort_unstable_by(by_distance_then_row);
    }

    /// As [`Self::radius`], the same set, in an unspecified order: for callers that only need
    /// the set (region growing), which skips the sort.
    pub fn radius_unsorted(&self, query: &[f64; 3], radius_m: f64, out: &mut Vec<Neighbor>) {
        out.clear();
        if !(radius_m.is_finite() && radius_m > 0.0 && is_finite_point(query)) {
            return;
        }
        let r2 = radius_m * radius_m;
        self.within_inclusive(query, r2 * (1.0 + MARGIN), out);
        out.retain(|n| n.distance_sq_m2 < r2);
    }

    /// Appends every point whose tree distance is `<= bound_sq` (a superset, by [`MARGIN`], of
    /// the exact set the callers keep), with the exact distance.
    fn within_inclusive(&self, query: &[f64; 3], bound_sq: f64, out: &mut Vec<Neighbor>) {
        out.clear();
        self.tree
            .query(query)
            .within::<SquaredEuclidean<f64>>(bound_sq)
            .unsorted()
            .visit(|r| out.push(self.neighbor(query, r.item as usize)));
    }

    #[inline]
    fn neighbor(&self, query: &[f64; 3], slot: usize) -> Neighbor {
        Neighbor { index: self.rows[slot], distance_sq_m2: distance_sq(&self.points[slot], query) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The definition, by brute force over every row.
    fn brute(points: &[[f64; 3]], query: &[f64; 3], keep: impl Fn(f64) -> bool) -> Vec<Neighbor> {
        let mut all: Vec<Neighbor> = points
            .iter()
            .enumerate()
            .filter(|(_, p)| is_finite_point(p))
            .map(|(index, p)| Neighbor { index, distance_sq_m2: distance_sq(p, query) })
            .filter(|n| keep(n.distance_sq_m2))
            .collect();
        all.sort_by(by_distance_then_row);
        all
    }

    fn random_cloud(n: usize, seed: u64) -> Vec<[f64; 3]> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|i| {
                if i % 17 == 5 {
                    [f64::NAN, 0.0, 0.0]
                } else {
                    [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-0.2..0.2)]
                }
            })
            .collect()
    }

    #[test]
    fn knn_and_radius_equal_brute_force_on_random_clouds() -> Result<(), CoreError> {
        for seed in 0..4 {
            let points = random_cloud(3000, seed);
            let index = NeighborIndex::new(&points)?;
            let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
            let mut out = Vec::new();
            for q in 0..200 {
                // Half the queries are cloud points (their own first neighbour), half anywhere.
                let query = if q % 2 == 0 && is_finite_point(&points[q]) {
                    points[q]
                } else {
                    [rng.random_range(-1.2..1.2), rng.random_range(-1.2..1.2), rng.random_range(-0.3..0.3)]
                };
                for k in [1, 3, 10, 33] {
                    index.knn(&query, k, &mut out);
                    let mut want = brute(&points, &query, |_| true);
                    want.truncate(k);
                    assert_eq!(out, want, "knn k={k} seed={seed} q={q}");
                }
                for radius_m in [0.01, 0.05, 0.2] {
                    index.radius(&query, radius_m, &mut out);
                    let want = brute(&points, &query, |d| d < radius_m * radius_m);
                    assert_eq!(out, want, "radius {radius_m} seed={seed} q={q}");
                }
            }
        }
        Ok(())
    }

    #[test]
    fn ties_on_a_grid_are_broken_by_row() -> Result<(), CoreError> {
        // A regular grid: many neighbours at exactly equal distances, boundary included.
        let mut points = Vec::new();
        for i in 0..12 {
            for j in 0..12 {
                points.push([f64::from(i) * 0.25, f64::from(j) * 0.25, 0.0]);
            }
        }
        points.reverse(); // rows no longer follow the tree's natural order
        let index = NeighborIndex::new(&points)?;
        let mut out = Vec::new();
        for (q, query) in points.iter().enumerate() {
            for k in [2, 3, 5, 9, 13] {
                index.knn(query, k, &mut out);
                let mut want = brute(&points, query, |_| true);
                want.truncate(k);
                assert_eq!(out, want, "grid knn k={k} q={q}");
            }
            // 0.5 m is exactly the distance to the second ring: strict, so it is left out.
            index.radius(query, 0.5, &mut out);
            assert_eq!(out, brute(&points, query, |d| d < 0.25), "grid radius q={q}");
            assert!(out.iter().all(|n| n.distance_sq_m2 < 0.25));
        }
        Ok(())
    }

    #[test]
    fn nan_rows_are_skipped_and_indices_are_input_rows() -> Result<(), CoreError> {
        let points = [[f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, f64::INFINITY, 0.0], [0.1, 0.0, 0.0]];
        let index = NeighborIndex::new(&points)?;
        assert_eq!((index.len(), index.n_rows()), (2, 4));
        assert_eq!(index.rows(), [1, 3]);
        let mut out = Vec::new();
        index.knn(&[0.0, 0.0, 0.0], 10, &mut out); // k larger than the cloud: all of it
        assert_eq!(out.iter().map(|n| n.index).collect::<Vec<_>>(), [1, 3]);
        index.knn(&[f64::NAN, 0.0, 0.0], 1, &mut out);
        assert!(out.is_empty());
        index.radius(&[0.0, 0.0, 0.0], -1.0, &mut out);
        assert!(out.is_empty());
        Ok(())
    }

    #[test]
    fn a_cloud_without_finite_rows_is_refused() {
        for points in [vec![], vec![[f64::NAN, 0.0, 0.0]]] {
            match NeighborIndex::new(&points) {
                Err(CoreError::InvalidParameter { name, .. }) => assert_eq!(name, "points"),
                other => panic!("expected an error naming points, got {other:?}"),
            }
        }
    }
}
