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
use rayon::prelude::*;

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

/// Inserts `cand` into `out`, the `k` nearest so far sorted by (d2, row): once `k` are held, a
/// candidate costs one comparison with the k-th unless it is nearer (the order is total, so the
/// set is the sort's). `d2` is a sum of squares, never -0 or NaN: `<` is `total_cmp`'s order.
#[inline(always)]
pub(crate) fn insert_nearest(out: &mut Vec<Neighbor>, k: usize, cand: Neighbor) {
    let less = |a: &Neighbor, b: &Neighbor| {
        a.distance_sq_m2 < b.distance_sq_m2 || (a.distance_sq_m2 == b.distance_sq_m2 && a.index < b.index)
    };
    let mut i = out.len();
    if i == k {
        if !less(&cand, &out[k - 1]) {
            return;
        }
        i -= 1;
    } else {
        out.push(cand);
    }
    while i > 0 && less(&cand, &out[i - 1]) {
        out[i] = out[i - 1];
        i -= 1;
    }
    out[i] = cand;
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

/// Columns of a [`GridIndex`] allowed per finite point before the cell is widened (memory
/// bound for clouds with far outliers; a wider cell is still exact, only slower).
const MAX_COLUMNS_PER_POINT: usize = 4;

/// Largest block (in cells either side of the query's cell) a [`GridIndex`] k-nearest query
/// grows to before it asks the k-d tree instead (isolated points far from the rest).
const MAX_RING: usize = 6;

/// A k-nearest query starts from the smallest block holding at least this many times `k`
/// points: enough that the k-th neighbour of most of the cell's points is inside it.
const KNN_BLOCK_FILL: usize = 3;

/// A k-nearest grid aims at this many times `k` points in a point's cell (point-weighted
/// mean): enough that the 3 x 3 x 3 block of a surface holds [`KNN_BLOCK_FILL`] `k`.
const KNN_CELL_FILL: f64 = 0.4;

/// One non-empty cell of a [`GridIndex`]: its column (`x * ny + y`), its `z` cell and its
/// first slot; the cell ends where the next begins.
#[derive(Debug, Clone, Copy)]
struct Cell {
    column: u32,
    z: u32,
    start: u32,
}

/// A uniform voxel-bucket grid over the finite rows of a cloud, the points stored sorted by
/// cell: the same neighbourhoods as [`NeighborIndex`] (the [module definition](self), ties
/// included), found by scanning the few cells a query's sphere can reach.
///
/// Queries run per cell ([`Self::map_knn`], [`Self::map_radius`], [`Self::map_blocks`]): every
/// point of a cell shares the cell's block of candidate slots, visited in memory order. A
/// point's *slot* is its place in the sorted order ([`Self::points`], [`Self::rows`]).
///
/// - **Radius** `r`: the cell is at least `r` wide, so the 3 x 3 x 3 block around a query's
///   cell holds every point strictly within `r`; the block's points are then filtered by the
///   exact `d2`.
/// - **K nearest**: the `k` nearest of the 3 x 3 x 3 block are exact when the k-th is closer
///   than any point outside the block can be (the distance from the query to the block's
///   faces, with a relative margin of 1e-6 for rounding); otherwise the block grows ring by
///   ring, and past [`MAX_RING`] the query goes to a k-d tree built on first need.
pub struct GridIndex {
    cell_m: f64,
    origin: [f64; 3],
    dims: [usize; 3],
    /// Finite points sorted by (column, z cell), rows increasing within a cell.
    points: Vec<[f64; 3]>,
    /// `rows[slot]`: the input row of `points[slot]`.
    rows: Vec<u32>,
    /// `columns[c]..columns[c + 1]` indexes the cells of column `c` in `cells`.
    columns: Vec<u32>,
    /// The non-empty cells in slot order, then a sentinel whose `start` is the point count.
    cells: Vec<Cell>,
    n_rows: usize,
    /// The k-d tree for the rare k-nearest query no small block settles.
    tree: std::sync::OnceLock<Result<NeighborIndex, CoreError>>,
}

impl std::fmt::Debug for GridIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GridIndex")
            .field("n_rows", &self.n_rows)
            .field("finite", &self.points.len())
            .field("cell_m", &self.cell_m)
            .field("cells", &(self.cells.len() - 1))
            .finish()
    }
}

/// The finite rows of `points` and their bounding box, or the error naming `points`.
type FiniteRows = (Vec<u32>, [f64; 3], [f64; 3]);

fn finite_rows(points: &[[f64; 3]]) -> Result<FiniteRows, CoreError> {
    if u32::try_from(points.len()).is_err() {
        return Err(CoreError::invalid("points", format!("{} rows", points.len()), "must have fewer than 2^32 rows"));
    }
    let mut rows = Vec::with_capacity(points.len());
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (row, p) in points.iter().enumerate() {
        if is_finite_point(p) {
            rows.push(row as u32);
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
    }
    if rows.is_empty() {
        return Err(CoreError::invalid(
            "points",
            format!("{} rows, none finite", points.len()),
            "must have at least one finite row",
        ));
    }
    Ok((rows, lo, hi))
}

/// Cell counts per axis for `cell_m` over `[lo, hi]`.
fn grid_dims(lo: &[f64; 3], hi: &[f64; 3], cell_m: f64) -> [usize; 3] {
    std::array::from_fn(|a| ((hi[a] - lo[a]) / cell_m).floor() as usize + 1)
}

/// The smallest cell at least `cell_m` wide whose grid has at most
/// [`MAX_COLUMNS_PER_POINT`] columns per point and fewer than 2^31 cells along each axis.
fn feasible_cell(lo: &[f64; 3], hi: &[f64; 3], cell_m: f64, n: usize) -> f64 {
    let extent = (0..3).map(|a| hi[a] - lo[a]).fold(0.0f64, f64::max);
    // A cloud of one point (or coincident ones) fits any cell; 1 m keeps the arithmetic finite.
    let mut cell_m = if cell_m.is_finite() && cell_m > 0.0 { cell_m } else { 1.0 };
    cell_m = cell_m.max(extent * 1e-9);
    loop {
        let d = grid_dims(lo, hi, cell_m);
        let columns = d[0].saturating_mul(d[1]);
        if columns <= MAX_COLUMNS_PER_POINT.saturating_mul(n).max(4096) && d.iter().all(|&x| x < (1 << 31)) {
            return cell_m;
        }
        cell_m *= 2.0;
    }
}

impl GridIndex {
    /// Builds the grid over the finite rows of `points` with cells `cell_m` wide (or wider:
    /// the cell grows until the grid has at most four columns per point).
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] naming `points` if no row is finite (an empty cloud
    /// included) or the cloud has 2^32 rows or more.
    pub fn new(points: &[[f64; 3]], cell_m: f64) -> Result<Self, CoreError> {
        let (finite, lo, hi) = finite_rows(points)?;
        Ok(Self::build(points, finite, lo, hi, cell_m))
    }

    /// A grid for radius queries up to `radius_m`: cells `radius_m` wide, widened by 1e-5
    /// relative so that a point at a `float` rounding outside the radius is still in the
    /// block (kernels that compare in `float`, as FPFH, rely on it).
    ///
    /// # Errors
    /// As [`Self::new`]; [`CoreError::InvalidParameter`] naming `radius_m` if it is not
    /// finite and positive.
    pub fn for_radius(points: &[[f64; 3]], radius_m: f64) -> Result<Self, CoreError> {
        if !(radius_m.is_finite() && radius_m > 0.0) {
            return Err(CoreError::invalid("radius_m", radius_m, "must be finite and > 0"));
        }
        Self::new(points, radius_m * (1.0 + 1e-5))
    }

    /// A grid for `k`-nearest queries: the cell chosen so that a typical point's cell holds
    /// about `k / 4` points (each query then grows its block to the ring that holds
    /// [`KNN_BLOCK_FILL`] `k` points),
    /// estimated from a first, coarse count.
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn for_knn(points: &[[f64; 3]], k: usize) -> Result<Self, CoreError> {
        let (finite, lo, hi) = finite_rows(points)?;
        let n = finite.len();
        let extent: [f64; 3] = std::array::from_fn(|a| hi[a] - lo[a]);
        let max_extent = extent.iter().copied().fold(0.0f64, f64::max);
        if max_extent == 0.0 {
            return Ok(Self::build(points, finite, lo, hi, 1.0));
        }
        // About one cell per point over the bounding box, then the point-weighted mean
        // occupancy `sum m^2 / n` of that grid; clouds are surfaces, so occupancy grows as the
        // cell squared.
        let volume: f64 = extent.iter().map(|e| e.max(max_extent * 1e-3)).product();
        let coarse = feasible_cell(&lo, &hi, (volume / n as f64).cbrt(), n);
        let d = grid_dims(&lo, &hi, coarse);
        let key = |row: u32| {
            let c = cell_of(&points[row as usize], &lo, coarse, &d);
            (c[0] * d[1] + c[1]) * d[2] + c[2]
        };
        let total = d[0].saturating_mul(d[1]).saturating_mul(d[2]);
        let occupancy = if total <= 16 * n + 4096 {
            let mut counts = vec![0u32; total];
            finite.iter().for_each(|&row| counts[key(row)] += 1);
            counts.iter().map(|&m| f64::from(m) * f64::from(m)).sum::<f64>()
        } else {
            let mut counts = std::collections::HashMap::<usize, u32>::with_capacity(n);
            finite.iter().for_each(|&row| *counts.entry(key(row)).or_insert(0) += 1);
            counts.values().map(|&m| f64::from(m) * f64::from(m)).sum::<f64>()
        } / n as f64;
        let target = (k as f64 * KNN_CELL_FILL).max(2.0);
        let cell_m = coarse * (target / occupancy).sqrt().clamp(1e-3, 1e3);
        let grid = Self::build(points, finite.clone(), lo, hi, cell_m);
        // The coarse cells mix surfaces: one correction from the grid's own occupancy.
        let occupancy = grid.occupancy();
        if occupancy > 1.5 * target || occupancy < target / 1.5 {
            let cell_m = grid.cell_m * (target / occupancy).sqrt().clamp(0.1, 10.0);
            return Ok(Self::build(points, finite, lo, hi, cell_m));
        }
        Ok(grid)
    }

    fn build(points: &[[f64; 3]], finite: Vec<u32>, lo: [f64; 3], hi: [f64; 3], cell_m: f64) -> Self {
        let n = finite.len();
        let cell_m = feasible_cell(&lo, &hi, cell_m, n);
        let dims = grid_dims(&lo, &hi, cell_m);
        let n_columns = dims[0] * dims[1];
        // Counting sort by column (stable: rows increase), then by z cell within each column.
        let keys: Vec<(u32, u32)> = finite
            .iter()
            .map(|&row| {
                let c = cell_of(&points[row as usize], &lo, cell_m, &dims);
                ((c[0] * dims[1] + c[1]) as u32, c[2] as u32)
            })
            .collect();
        let mut column_start = vec![0u32; n_columns + 1];
        for &(col, _) in &keys {
            column_start[col as usize + 1] += 1;
        }
        for c in 0..n_columns {
            column_start[c + 1] += column_start[c];
        }
        let mut fill = column_start.clone();
        let mut order = vec![(0u32, 0u32); n]; // (z cell, index into finite)
        for (i, &(col, z)) in keys.iter().enumerate() {
            let at = &mut fill[col as usize];
            order[*at as usize] = (z, i as u32);
            *at += 1;
        }
        let mut columns = Vec::with_capacity(n_columns + 1);
        let mut cells = Vec::new();
        for c in 0..n_columns {
            columns.push(cells.len() as u32);
            let (a, b) = (column_start[c] as usize, column_start[c + 1] as usize);
            let slice = &mut order[a..b];
            if slice.len() > 1 {
                slice.sort_unstable(); // (z, index): index breaks ties, so rows stay increasing
            }
            let mut last = None;
            for (s, &(z, _)) in slice.iter().enumerate() {
                if last != Some(z) {
                    cells.push(Cell { column: c as u32, z, start: (a + s) as u32 });
                    last = Some(z);
                }
            }
        }
        columns.push(cells.len() as u32);
        cells.push(Cell { column: u32::MAX, z: u32::MAX, start: n as u32 });
        let rows: Vec<u32> = order.iter().map(|&(_, i)| finite[i as usize]).collect();
        let sorted = rows.iter().map(|&r| points[r as usize]).collect();
        Self {
            cell_m,
            origin: lo,
            dims,
            points: sorted,
            rows,
            columns,
            cells,
            n_rows: points.len(),
            tree: std::sync::OnceLock::new(),
        }
    }

    /// Number of finite points (the ones searched).
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// The point-weighted mean number of points in a point's cell, `sum m^2 / n`.
    fn occupancy(&self) -> f64 {
        let sum: f64 = self.cells.windows(2).map(|w| f64::from(w[1].start - w[0].start).powi(2)).sum();
        sum / self.points.len() as f64
    }

    /// Always false: a grid holds at least one finite point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Number of rows of the input, non-finite ones included.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// Width of a cell, in metres (at least the one asked for).
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// The finite points in slot order (sorted by cell).
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// `rows()[slot]`: the input row of the point in `slot`.
    pub fn rows(&self) -> &[u32] {
        &self.rows
    }

    /// The slot ranges of the block of cells within `ring` cells of `cell` along each axis:
    /// one contiguous range per column (a column's cells are consecutive slots).
    fn block(&self, cell: &Cell, ring: usize, out: &mut Vec<std::ops::Range<usize>>) {
        out.clear();
        let (cx, cy) = (cell.column as usize / self.dims[1], cell.column as usize % self.dims[1]);
        let z_lo = (cell.z as usize).saturating_sub(ring) as u32;
        let z_hi = (cell.z as usize + ring) as u32;
        for x in cx.saturating_sub(ring)..=(cx + ring).min(self.dims[0] - 1) {
            for y in cy.saturating_sub(ring)..=(cy + ring).min(self.dims[1] - 1) {
                let col = x * self.dims[1] + y;
                let (a, b) = (self.columns[col] as usize, self.columns[col + 1] as usize);
                if a == b {
                    continue;
                }
                let cells = &self.cells[a..b];
                let first = a + cells.partition_point(|c| c.z < z_lo);
                let last = a + cells.partition_point(|c| c.z <= z_hi);
                if first < last {
                    out.push(self.cells[first].start as usize..self.cells[last].start as usize);
                    if (x, y) == (cx, cy) {
                        // The query's own column first: its k nearest tighten the bound sooner.
                        let end = out.len() - 1;
                        out.swap(0, end);
                    }
                }
            }
        }
    }

    /// The distance from `q` (in `cell`) to the nearest face of the block `ring` cells
    /// around it behind which a point may lie (faces at the grid's edge do not count),
    /// shrunk by 1e-6 relative for rounding; infinite when the block covers the grid.
    fn block_clearance(&self, q: &[f64; 3], cell: &Cell, ring: usize) -> f64 {
        let c = [cell.column as usize / self.dims[1], cell.column as usize % self.dims[1], cell.z as usize];
        let mut clearance = f64::INFINITY;
        for a in 0..3 {
            let t = (q[a] - self.origin[a]) / self.cell_m;
            if c[a] > ring {
                // Cells below c - ring exist.
                clearance = clearance.min((t - (c[a] - ring) as f64) * self.cell_m);
            }
            if c[a] + ring + 1 < self.dims[a] {
                clearance = clearance.min(((c[a] + ring + 1) as f64 - t) * self.cell_m);
            }
        }
        clearance * (1.0 - 1e-6)
    }

    /// Calls `f(slot, block)` for every slot, the cells in parallel (rayon): `block` holds the
    /// slot ranges of the 3 x 3 x 3 cells around the slot's cell (every point within one cell
    /// width). Returns the results in slot order; bit-identical for any thread count.
    pub fn map_blocks<T, F>(&self, f: F) -> Vec<T>
    where
        T: Send,
        F: Fn(usize, &[std::ops::Range<usize>]) -> T + Sync,
    {
        self.map_cells(
            || (),
            |(), cell, block, out: &mut Vec<T>| {
                for slot in self.cells[cell].start as usize..self.cells[cell + 1].start as usize {
                    out.push(f(slot, block));
                }
            },
        )
    }

    /// Runs `body(scratch, cell, block, out)` for every non-empty cell in parallel chunks, the
    /// cell's results appended to `out`; concatenates in cell (= slot) order.
    fn map_cells<T, S, I, B>(&self, init: I, body: B) -> Vec<T>
    where
        T: Send,
        I: Fn() -> S + Sync,
        B: Fn(&mut S, usize, &[std::ops::Range<usize>], &mut Vec<T>) + Sync,
    {
        const CHUNK_SLOTS: usize = 2048;
        let n_cells = self.cells.len() - 1;
        // Chunks of about CHUNK_SLOTS points each, cut at cell boundaries (fixed by the
        // data, not the thread count).
        let mut bounds = vec![0usize];
        let mut next = CHUNK_SLOTS;
        for (i, cell) in self.cells[..n_cells].iter().enumerate() {
            if cell.start as usize >= next {
                bounds.push(i);
                next = cell.start as usize + CHUNK_SLOTS;
            }
        }
        bounds.push(n_cells);
        let parts: Vec<Vec<T>> = bounds
            .par_windows(2)
            .map(|w| {
                let mut scratch = init();
                let mut block = Vec::with_capacity(9);
                let slots = self.cells[w[1]].start as usize - self.cells[w[0]].start as usize;
                let mut out = Vec::with_capacity(slots);
                for cell in w[0]..w[1] {
                    self.block(&self.cells[cell], 1, &mut block);
                    body(&mut scratch, cell, &block, &mut out);
                }
                out
            })
            .collect();
        let mut all = Vec::with_capacity(self.points.len());
        for part in parts {
            all.extend(part);
        }
        all
    }

    /// `f(slot, neighbours)` for every slot, `neighbours` the `min(k, len)` nearest finite
    /// points of the slot's point, exactly as [`NeighborIndex::knn`] gives them (sorted by
    /// squared distance then row, [`Neighbor::index`] the input row). Results in slot order;
    /// cells in parallel, bit-identical for any thread count.
    pub fn map_knn<T, F>(&self, k: usize, f: F) -> Vec<T>
    where
        T: Send,
        F: Fn(usize, &[Neighbor]) -> T + Sync,
    {
        let k = k.min(self.points.len());
        self.map_cells(
            || (Vec::<Neighbor>::new(), Vec::new()),
            |(scratch, wide), cell, block, out| {
                let c = self.cells[cell];
                // The smallest ring whose block holds enough points that most of the cell's
                // queries settle in it (the cloud's density varies: a near table, a far floor).
                let mut ring = 1;
                let mut own = block;
                while ring < MAX_RING && own.iter().map(|r| r.len()).sum::<usize>() < KNN_BLOCK_FILL * k {
                    ring += 1;
                    self.block(&c, ring, wide);
                    own = wide;
                }
                let own: Vec<std::ops::Range<usize>> = own.to_vec();
                for slot in c.start as usize..self.cells[cell + 1].start as usize {
                    self.knn_in_blocks(slot, &c, k, ring, &own, scratch, wide);
                    out.push(f(slot, scratch));
                }
            },
        )
    }

    /// The k nearest of the point in `slot` (in `cell`) into `out`: from `block` (the cells
    /// within `ring`) if that settles it, else from wider rings, else from the k-d tree.
    #[allow(clippy::too_many_arguments)] // one query's state, kept off the heap
    fn knn_in_blocks(
        &self,
        slot: usize,
        cell: &Cell,
        k: usize,
        ring: usize,
        block: &[std::ops::Range<usize>],
        out: &mut Vec<Neighbor>,
        wide: &mut Vec<std::ops::Range<usize>>,
    ) {
        let q = self.points[slot];
        if k == 0 {
            out.clear();
            return;
        }
        if self.nearest_in(&q, k, block, out) && out[k - 1].distance_sq_m2 < sq(self.block_clearance(&q, cell, ring)) {
            return;
        }
        for ring in ring + 1..=MAX_RING {
            self.block(cell, ring, wide);
            if self.nearest_in(&q, k, wide, out) && out[k - 1].distance_sq_m2 < sq(self.block_clearance(&q, cell, ring))
            {
                return;
            }
        }
        match self.tree.get_or_init(|| self.kd_tree()) {
            Ok(tree) => tree.knn(&q, k, out),
            // Unreachable (the grid's rows are finite and few enough); brute force is exact.
            Err(_) => {
                self.nearest_in(&q, k, std::slice::from_ref(&(0..self.points.len())), out);
            }
        }
    }

    /// The `k` smallest (d2, row) among the slots of `ranges` into `out`, sorted; false (and
    /// `out` unspecified) if the ranges hold fewer than `k` points.
    ///
    /// A sorted top-k by insertion: once `k` are held, a candidate costs one comparison with
    /// the k-th unless it is nearer (the order is total, so the set is the sort's).
    fn nearest_in(&self, q: &[f64; 3], k: usize, ranges: &[std::ops::Range<usize>], out: &mut Vec<Neighbor>) -> bool {
        out.clear();
        for r in ranges {
            for slot in r.clone() {
                let d2 = distance_sq(&self.points[slot], q);
                insert_nearest(out, k, Neighbor { index: self.rows[slot] as usize, distance_sq_m2: d2 });
            }
        }
        out.len() == k
    }

    /// The k-d tree over the same points, rows as in the input.
    fn kd_tree(&self) -> Result<NeighborIndex, CoreError> {
        let mut rows = vec![[f64::NAN; 3]; self.n_rows];
        for (slot, &row) in self.rows.iter().enumerate() {
            rows[row as usize] = self.points[slot];
        }
        NeighborIndex::new(&rows)
    }

    /// `f(slot, neighbours)` for every slot, `neighbours` every finite point with squared
    /// distance `< radius_m^2`, exactly as [`NeighborIndex::radius`] gives them (sorted by
    /// squared distance then row). `radius_m` must not exceed [`Self::cell_m`] (a grid from
    /// [`Self::for_radius`] with that radius or a larger one).
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] naming `radius_m` if it is not finite and positive or
    /// wider than the cells.
    pub fn map_radius<T, F>(&self, radius_m: f64, f: F) -> Result<Vec<T>, CoreError>
    where
        T: Send,
        F: Fn(usize, &[Neighbor]) -> T + Sync,
    {
        if !(radius_m.is_finite() && radius_m > 0.0 && radius_m * (1.0 + 1e-6) <= self.cell_m) {
            return Err(CoreError::invalid(
                "radius_m",
                radius_m,
                format!("must be finite, > 0 and within the grid's {} m cells", self.cell_m),
            ));
        }
        let r2 = radius_m * radius_m;
        Ok(self.map_cells(Vec::<Neighbor>::new, |scratch, cell, block, out| {
            for slot in self.cells[cell].start as usize..self.cells[cell + 1].start as usize {
                let q = self.points[slot];
                scratch.clear();
                for r in block {
                    for s in r.clone() {
                        let d2 = distance_sq(&self.points[s], &q);
                        if d2 < r2 {
                            scratch.push(Neighbor { index: self.rows[s] as usize, distance_sq_m2: d2 });
                        }
                    }
                }
                scratch.sort_unstable_by(by_distance_then_row);
                out.push(f(slot, scratch));
            }
        }))
    }
}

#[inline]
fn sq(x: f64) -> f64 {
    x * x
}

/// The cell of `p` (clamped to the grid: `p` is inside its bounding box).
#[inline]
fn cell_of(p: &[f64; 3], lo: &[f64; 3], cell_m: f64, dims: &[usize; 3]) -> [usize; 3] {
    std::array::from_fn(|a| (((p[a] - lo[a]) / cell_m).floor().max(0.0) as usize).min(dims[a] - 1))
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

    /// Every slot's grid neighbourhood against the brute-force definition, by input row.
    fn check_grid(points: &[[f64; 3]], grid: &GridIndex, k: Option<usize>, radius_m: Option<f64>, what: &str) {
        let got: Vec<(u32, Vec<Neighbor>)> = match (k, radius_m) {
            (Some(k), _) => grid.map_knn(k, |slot, nb| (grid.rows()[slot], nb.to_vec())),
            (_, Some(r)) => grid.map_radius(r, |slot, nb| (grid.rows()[slot], nb.to_vec())).expect("radius fits"),
            _ => unreachable!("one search"),
        };
        assert_eq!(got.len(), points.iter().filter(|p| is_finite_point(p)).count(), "{what}");
        for (row, nb) in got {
            let q = points[row as usize];
            let want = match (k, radius_m) {
                (Some(k), _) => {
                    let mut all = brute(points, &q, |_| true);
                    all.truncate(k);
                    all
                }
                (_, Some(r)) => brute(points, &q, |d| d < r * r),
                _ => unreachable!("one search"),
            };
            assert_eq!(nb, want, "{what}: row {row}");
        }
    }

    #[test]
    fn grid_knn_and_radius_equal_brute_force() -> Result<(), CoreError> {
        for seed in 0..3 {
            let points = random_cloud(2500, seed);
            for k in [1, 3, 16, 40] {
                let grid = GridIndex::for_knn(&points, k)?;
                check_grid(&points, &grid, Some(k), None, &format!("knn {k} seed {seed}"));
            }
            for radius_m in [0.02, 0.08, 0.3] {
                let grid = GridIndex::for_radius(&points, radius_m)?;
                check_grid(&points, &grid, None, Some(radius_m), &format!("radius {radius_m} seed {seed}"));
                // A grid of wider cells answers a smaller radius too.
                let coarse = GridIndex::new(&points, 2.0 * radius_m)?;
                check_grid(&points, &coarse, None, Some(radius_m), &format!("coarse radius {radius_m} seed {seed}"));
            }
            // Cells far too small for k: every query needs wider rings or the k-d tree.
            let tiny = GridIndex::new(&points, 0.004)?;
            check_grid(&points, &tiny, Some(10), None, &format!("tiny cells seed {seed}"));
        }
        Ok(())
    }

    #[test]
    fn grid_ties_outliers_and_small_clouds() -> Result<(), CoreError> {
        // A regular grid (exact ties at the boundary) with rows reversed.
        let mut points = Vec::new();
        for i in 0..12 {
            for j in 0..12 {
                points.push([f64::from(i) * 0.25, f64::from(j) * 0.25, 0.0]);
            }
        }
        points.reverse();
        for k in [2, 5, 9, 13, 144, 500] {
            check_grid(&points, &GridIndex::for_knn(&points, k)?, Some(k), None, &format!("lattice knn {k}"));
            for cell_m in [0.1, 0.25, 0.5, 7.0] {
                check_grid(&points, &GridIndex::new(&points, cell_m)?, Some(k), None, &format!("lattice {cell_m} {k}"));
            }
        }
        check_grid(&points, &GridIndex::for_radius(&points, 0.5)?, None, Some(0.5), "lattice radius");
        // Far outliers (cells widened to bound the columns; lone points need the tree).
        let mut far = random_cloud(500, 9);
        far.extend([[1e4, 0.0, 0.0], [-1e4, 3e3, 1.0], [0.0, 0.0, 5e3], [1e4, 0.0, 0.001]]);
        check_grid(&far, &GridIndex::for_knn(&far, 8)?, Some(8), None, "outliers knn");
        check_grid(&far, &GridIndex::new(&far, 1e-3)?, Some(3), None, "outliers tiny cells");
        check_grid(&far, &GridIndex::for_radius(&far, 0.05)?, None, Some(0.05), "outliers radius");
        // One point, coincident points, NaN rows.
        let one = [[f64::NAN, 0.0, 0.0], [1.0, 2.0, 3.0]];
        check_grid(&one, &GridIndex::for_knn(&one, 3)?, Some(3), None, "one point");
        let same = [[0.5; 3]; 7];
        check_grid(&same, &GridIndex::for_knn(&same, 4)?, Some(4), None, "coincident");
        check_grid(&same, &GridIndex::for_radius(&same, 0.1)?, None, Some(0.1), "coincident radius");
        Ok(())
    }

    #[test]
    fn grid_refuses_what_the_tree_refuses() -> Result<(), CoreError> {
        for points in [vec![], vec![[f64::NAN, 0.0, 0.0]]] {
            match GridIndex::for_knn(&points, 3) {
                Err(CoreError::InvalidParameter { name, .. }) => assert_eq!(name, "points"),
                other => panic!("expected an error naming points, got {other:?}"),
            }
        }
        let points = random_cloud(100, 1);
        for r in [0.0, -1.0, f64::NAN] {
            assert!(matches!(GridIndex::for_radius(&points, r), Err(CoreError::InvalidParameter { .. })));
        }
        let grid = GridIndex::for_radius(&points, 0.1)?;
        assert!(grid.map_radius(0.2, |_, _| ()).is_err(), "a radius wider than the cells");
        Ok(())
    }

    #[test]
    fn grid_results_are_bit_identical_for_one_and_two_threads() -> Result<(), Box<dyn std::error::Error>> {
        let points = random_cloud(20_000, 4);
        let grid = GridIndex::for_knn(&points, 16)?;
        let run = |threads: usize| -> Result<Vec<Vec<Neighbor>>, Box<dyn std::error::Error>> {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
            Ok(pool.install(|| grid.map_knn(16, |_, nb| nb.to_vec())))
        };
        assert_eq!(run(1)?, run(2)?);
        Ok(())
    }
}
