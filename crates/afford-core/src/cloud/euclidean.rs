//! Euclidean cluster extraction (PCL EuclideanClusterExtraction).
//!
//! # Definition (PCL 1.13, `pcl::EuclideanClusterExtraction`)
//!
//! PCL grows a region from every unprocessed point through radius neighbours
//! (`radiusSearch(tolerance)`, strictly closer than the tolerance), so a cluster is a connected
//! component of the graph joining two finite points when `d^2 < tolerance_m^2`. Components
//! with fewer than `min_size` or more than `max_size` points are dropped (not split). Each
//! cluster lists its input rows ascending (PCL sorts them); clusters come largest first (PCL's
//! final `std::sort` by size), equal sizes by their smallest row (PCL leaves that order to an
//! unstable sort). Non-finite rows belong to no cluster.
//!
//! # Computation
//!
//! Not by region growing: the points are binned in cubes of side just under
//! `tolerance_m / sqrt(3)`, so two points in one cube are always closer than the tolerance and
//! each cube is connected at once; neighbouring cubes (offsets up to 2 per axis, nearest
//! first) are joined by a union-find as soon as one pair of their points is closer than the
//! tolerance (pairs checked with the [exact distance](super::neighbors::distance_sq), points
//! farther than the tolerance from the other cube's bounding box skipped, pairs already joined
//! not checked). The partition is the same as region growing's; the work is per cube pair, not
//! per neighbour, which on dense Kinect clouds (a thousand points inside 5 cm) is most of the
//! saving. Cubes are numbered in order of their first point (one hash per point with a
//! multiply-xorshift hash, then a counting sort, instead of sorting the keys), and the cube
//! pairs are checked in parts over rayon, each with its own union-find, the parts' joins then
//! applied in one: the components, hence the result, are the same for any thread count.
//! [`euclidean_clusters_reference`] keeps the previous single-threaded implementation.
//!
//! # Example
//! ```
//! use afford_core::cloud::euclidean::euclidean_clusters;
//! let points = [[0.0, 0.0, 0.0], [0.04, 0.0, 0.0], [0.08, 0.0, 0.0], [1.0, 0.0, 0.0], [f64::NAN; 3]];
//! let clusters = euclidean_clusters(&points, 0.05, 1, 100)?;
//! assert_eq!(clusters, [vec![0, 1, 2], vec![3]]);
//! # Ok::<(), afford_core::CoreError>(())
//! ```

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};

use rayon::prelude::*;

use super::neighbors::{distance_sq, is_finite_point};
use crate::error::CoreError;

/// The cluster sizes of seed 002 section 3.2.1 (objects of 100 to 500 points), meant for
/// a cloud voxel-downsampled at [`SEED_002_VOXEL_M`]; see [`euclidean_clusters`].
pub const SEED_002_MIN_SIZE: usize = 100;
/// See [`SEED_002_MIN_SIZE`].
pub const SEED_002_MAX_SIZE: usize = 500;
/// The cluster tolerance of seed 002 section 3.2.1: 5 cm.
pub const SEED_002_TOLERANCE_M: f64 = 0.05;
/// The cloud resolution the seed-002 sizes are read for: 5 mm voxels (the thesis names no
/// resolution; at 5 mm a 100-500 point cluster is 25-125 cm² of visible surface, a can, a mug
/// or an apple at a metre, while a raw 640 x 480 frame puts 2,000 points on a mug).
pub const SEED_002_VOXEL_M: f64 = 0.005;

/// Cube side as a fraction of `tolerance / sqrt(3)`: a hair under 1 so that rounding can never
/// put two points farther apart than the tolerance in one cube.
const SHRINK: f64 = 1.0 - 1e-9;

/// Connected components of `points` under `d < tolerance_m`, sizes in `[min_size, max_size]`;
/// see the [module docs](self). Runs on rayon's current pool; the result is the same for any
/// thread count (the components are a fixed function of the cloud).
///
/// # Errors
/// [`CoreError::InvalidParameter`] naming `tolerance_m` (not finite and positive, or so
/// small the cloud's extent overflows the cube index), `max_size` (below `min_size`) or
/// `points` (no finite row).
pub fn euclidean_clusters(
    points: &[[f64; 3]],
    tolerance_m: f64,
    min_size: usize,
    max_size: usize,
) -> Result<Vec<Vec<usize>>, CoreError> {
    if !(tolerance_m.is_finite() && tolerance_m > 0.0) {
        return Err(CoreError::invalid("tolerance_m", tolerance_m, "must be finite and > 0"));
    }
    if max_size < min_size {
        return Err(CoreError::invalid("max_size", max_size, format!("must be at least min_size = {min_size}")));
    }
    let side = tolerance_m / 3f64.sqrt() * SHRINK;
    let tol2 = tolerance_m * tolerance_m;
    let grid = Grid::new(points, side, tolerance_m)?;
    let n_cubes = grid.keys.len();
    // Nearest first: face neighbours join most often, and a joined pair is not checked again.
    let mut offsets = half_neighbourhood(tol2 / (side * side));
    offsets.sort_by_key(|o| (o.iter().map(|v| v * v).sum::<i64>(), *o));
    // Each part joins the cube pairs of its own cubes with its own union-find (skipping a pair
    // already joined in that part); the global union-find then applies every part's joins. The
    // components do not depend on the split, so neither does the result.
    let threads = rayon::current_num_threads();
    let parts = if threads > 1 { (4 * threads).min(n_cubes) } else { 1 };
    let per_part = n_cubes.div_ceil(parts.max(1));
    let joins: Vec<Vec<(usize, usize)>> = (0..parts)
        .into_par_iter()
        .map(|part| {
            let mut sets = UnionFind::new(n_cubes);
            let mut out = Vec::new();
            for c in part * per_part..((part + 1) * per_part).min(n_cubes) {
                let k = grid.keys[c];
                for o in &offsets {
                    let Some(n) = grid.lookup(Key([k.0[0] + o[0], k.0[1] + o[1], k.0[2] + o[2]])) else { continue };
                    if sets.find(c) != sets.find(n) && grid.touch(c, n, tol2) {
                        sets.union(c, n);
                        out.push((c, n));
                    }
                }
            }
            out
        })
        .collect();
    let mut sets = UnionFind::new(n_cubes);
    for &(a, b) in joins.iter().flatten() {
        sets.union(a, b);
    }
    // Gather the rows of each component (cubes in grid order, rows sorted at the end).
    let mut slot_of_root: Vec<usize> = vec![usize::MAX; n_cubes];
    let mut clusters: Vec<Vec<usize>> = Vec::new();
    for c in 0..n_cubes {
        let root = sets.find(c);
        if slot_of_root[root] == usize::MAX {
            slot_of_root[root] = clusters.len();
            clusters.push(Vec::new());
        }
        clusters[slot_of_root[root]].extend_from_slice(grid.rows(c));
    }
    let mut kept: Vec<Vec<usize>> = clusters
        .into_iter()
        .filter(|c| c.len() >= min_size && c.len() <= max_size)
        .map(|mut c| {
            c.sort_unstable();
            c
        })
        .collect();
    kept.sort_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
    Ok(kept)
}

/// The previous [`euclidean_clusters`] (cubes sorted by key, std `HashMap`, one thread), kept
/// as the reference of the equality tests and benches.
///
/// # Errors
/// As [`euclidean_clusters`].
pub fn euclidean_clusters_reference(
    points: &[[f64; 3]],
    tolerance_m: f64,
    min_size: usize,
    max_size: usize,
) -> Result<Vec<Vec<usize>>, CoreError> {
    if !(tolerance_m.is_finite() && tolerance_m > 0.0) {
        return Err(CoreError::invalid("tolerance_m", tolerance_m, "must be finite and > 0"));
    }
    if max_size < min_size {
        return Err(CoreError::invalid("max_size", max_size, format!("must be at least min_size = {min_size}")));
    }
    let side = tolerance_m / 3f64.sqrt() * SHRINK;
    let tol2 = tolerance_m * tolerance_m;
    // Cube of every finite point, sorted so each cube's points are contiguous.
    let mut keyed: Vec<([i64; 3], usize)> = Vec::with_capacity(points.len());
    for (row, p) in points.iter().enumerate() {
        if !is_finite_point(p) {
            continue;
        }
        let mut key = [0i64; 3];
        for a in 0..3 {
            let c = (p[a] / side).floor();
            if c.abs() >= 2f64.powi(52) {
                return Err(CoreError::invalid(
                    "tolerance_m",
                    tolerance_m,
                    format!("is too small for a cloud reaching {} m", p[a]),
                ));
            }
            key[a] = c as i64;
        }
        keyed.push((key, row));
    }
    if keyed.is_empty() {
        return Err(CoreError::invalid(
            "points",
            format!("{} rows, none finite", points.len()),
            "must have at least one finite row",
        ));
    }
    keyed.sort_unstable();
    let cubes = ReferenceCubes::new(points, &keyed);
    let mut sets = UnionFind::new(cubes.keys.len());
    let offsets = half_neighbourhood(tol2 / (side * side));
    for c in 0..cubes.keys.len() {
        for o in &offsets {
            let key = [cubes.keys[c][0] + o[0], cubes.keys[c][1] + o[1], cubes.keys[c][2] + o[2]];
            let Some(&n) = cubes.lookup.get(&key) else { continue };
            if sets.find(c) != sets.find(n) && cubes.touch(points, c, n, tol2) {
                sets.union(c, n);
            }
        }
    }
    // Gather the rows of each component (cubes in key order, rows sorted at the end).
    let mut by_root: HashMap<usize, usize> = HashMap::new();
    let mut clusters: Vec<Vec<usize>> = Vec::new();
    for c in 0..cubes.keys.len() {
        let root = sets.find(c);
        let slot = *by_root.entry(root).or_insert_with(|| {
            clusters.push(Vec::new());
            clusters.len() - 1
        });
        clusters[slot].extend(cubes.rows(c));
    }
    let mut kept: Vec<Vec<usize>> = clusters
        .into_iter()
        .filter(|c| c.len() >= min_size && c.len() <= max_size)
        .map(|mut c| {
            c.sort_unstable();
            c
        })
        .collect();
    kept.sort_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
    Ok(kept)
}

/// Offsets `o` (lexicographically positive, so each cube pair is seen once) of the cubes that
/// can hold a point closer than the tolerance: `sum max(|o_a| - 1, 0)^2 < (tolerance / side)^2`.
fn half_neighbourhood(ratio_sq: f64) -> Vec<[i64; 3]> {
    let reach = ratio_sq.sqrt().ceil() as i64 + 1;
    let mut out = Vec::new();
    for dx in -reach..=reach {
        for dy in -reach..=reach {
            for dz in -reach..=reach {
                let o = [dx, dy, dz];
                if o <= [0, 0, 0] {
                    continue;
                }
                let gap: f64 = o.iter().map(|&v| ((v.abs() - 1).max(0) as f64).powi(2)).sum();
                if gap < ratio_sq {
                    out.push(o);
                }
            }
        }
    }
    out
}

/// The reference's occupied cubes: key, the slice of `keyed` holding their rows, a bounding box.
struct ReferenceCubes<'a> {
    keyed: &'a [([i64; 3], usize)],
    keys: Vec<[i64; 3]>,
    starts: Vec<usize>,
    boxes: Vec<([f64; 3], [f64; 3])>,
    lookup: HashMap<[i64; 3], usize>,
}

impl<'a> ReferenceCubes<'a> {
    fn new(points: &[[f64; 3]], keyed: &'a [([i64; 3], usize)]) -> Self {
        let mut keys = Vec::new();
        let mut starts = Vec::new();
        let mut boxes: Vec<([f64; 3], [f64; 3])> = Vec::new();
        for (i, (key, row)) in keyed.iter().enumerate() {
            let p = points[*row];
            if keys.last() != Some(key) {
                keys.push(*key);
                starts.push(i);
                boxes.push((p, p));
            } else if let Some(b) = boxes.last_mut() {
                for (a, &v) in p.iter().enumerate() {
                    b.0[a] = b.0[a].min(v);
                    b.1[a] = b.1[a].max(v);
                }
            }
        }
        starts.push(keyed.len());
        let lookup = keys.iter().enumerate().map(|(i, k)| (*k, i)).collect();
        Self { keyed, keys, starts, boxes, lookup }
    }

    fn rows(&self, c: usize) -> impl Iterator<Item = usize> + '_ {
        self.keyed[self.starts[c]..self.starts[c + 1]].iter().map(|(_, row)| *row)
    }

    /// Whether some point of cube `a` is closer than the tolerance to some point of cube `b`.
    fn touch(&self, points: &[[f64; 3]], a: usize, b: usize, tol2: f64) -> bool {
        let (lo, hi) = self.boxes[b];
        for pa in self.rows(a).map(|r| points[r]) {
            // Squared distance from pa to b's box: a lower bound on its distance to b's points.
            let mut box_d2 = 0.0;
            for k in 0..3 {
                let d = (lo[k] - pa[k]).max(pa[k] - hi[k]).max(0.0);
                box_d2 += d * d;
            }
            if box_d2 >= tol2 {
                continue;
            }
            if self.rows(b).any(|r| distance_sq(&pa, &points[r]) < tol2) {
                return true;
            }
        }
        false
    }
}

/// A cube index, hashed by one multiply-xorshift mix (std's SipHash was a third of the time).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Key([i64; 3]);

impl Hash for Key {
    fn hash<H: Hasher>(&self, state: &mut H) {
        let k = self.0.map(|v| v as u64);
        let mut h = k[0].wrapping_mul(0x9E37_79B9_7F4A_7C15);
        h = (h ^ k[1]).wrapping_mul(0xC2B2_AE3D_27D4_EB4F).rotate_left(29);
        h = (h ^ k[2]).wrapping_mul(0x1656_67B1_9E37_79F9);
        state.write_u64(h ^ (h >> 32));
    }
}

/// Passes the one `u64` that [`Key`] writes through unchanged.
#[derive(Default)]
struct KeyHasher(u64);

impl Hasher for KeyHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        // Not used by Key; a plain FNV step keeps it a valid hasher.
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01B3);
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = v;
    }
}

type KeyMap = HashMap<Key, usize, BuildHasherDefault<KeyHasher>>;

/// The occupied cubes, numbered in order of their first point; each cube's points (and rows)
/// contiguous, with a bounding box.
struct Grid {
    keys: Vec<Key>,
    /// `starts[c]..starts[c + 1]` indexes `points` and `rows` for cube `c`.
    starts: Vec<usize>,
    points: Vec<[f64; 3]>,
    rows: Vec<usize>,
    boxes: Vec<([f64; 3], [f64; 3])>,
    lookup: KeyMap,
}

impl Grid {
    fn new(points: &[[f64; 3]], side: f64, tolerance_m: f64) -> Result<Self, CoreError> {
        let mut lookup = KeyMap::default();
        let mut keys: Vec<Key> = Vec::new();
        // Cube of every finite row (counting sort by cube number below).
        let mut cube_of: Vec<(usize, usize)> = Vec::with_capacity(points.len());
        for (row, p) in points.iter().enumerate() {
            if !is_finite_point(p) {
                continue;
            }
            let mut key = [0i64; 3];
            for a in 0..3 {
                let c = (p[a] / side).floor();
                if c.abs() >= 2f64.powi(52) {
                    return Err(CoreError::invalid(
                        "tolerance_m",
                        tolerance_m,
                        format!("is too small for a cloud reaching {} m", p[a]),
                    ));
                }
                key[a] = c as i64;
            }
            let next = keys.len();
            let cube = *lookup.entry(Key(key)).or_insert(next);
            if cube == next {
                keys.push(Key(key));
            }
            cube_of.push((cube, row));
        }
        if cube_of.is_empty() {
            return Err(CoreError::invalid(
                "points",
                format!("{} rows, none finite", points.len()),
                "must have at least one finite row",
            ));
        }
        let mut starts = vec![0usize; keys.len() + 1];
        for &(cube, _) in &cube_of {
            starts[cube + 1] += 1;
        }
        for c in 0..keys.len() {
            starts[c + 1] += starts[c];
        }
        let mut fill = starts.clone();
        let mut rows = vec![0usize; cube_of.len()];
        for &(cube, row) in &cube_of {
            rows[fill[cube]] = row;
            fill[cube] += 1;
        }
        let gathered: Vec<[f64; 3]> = rows.iter().map(|&r| points[r]).collect();
        let boxes = (0..keys.len())
            .map(|c| {
                let cube = &gathered[starts[c]..starts[c + 1]];
                cube.iter().fold((cube[0], cube[0]), |(mut lo, mut hi), p| {
                    for a in 0..3 {
                        lo[a] = lo[a].min(p[a]);
                        hi[a] = hi[a].max(p[a]);
                    }
                    (lo, hi)
                })
            })
            .collect();
        Ok(Self { keys, starts, points: gathered, rows, boxes, lookup })
    }

    fn lookup(&self, key: Key) -> Option<usize> {
        self.lookup.get(&key).copied()
    }

    fn rows(&self, c: usize) -> &[usize] {
        &self.rows[self.starts[c]..self.starts[c + 1]]
    }

    fn points(&self, c: usize) -> &[[f64; 3]] {
        &self.points[self.starts[c]..self.starts[c + 1]]
    }

    /// Whether some point of cube `a` is closer than the tolerance to some point of cube `b`
    /// (the [exact distance](super::neighbors::distance_sq)).
    fn touch(&self, a: usize, b: usize, tol2: f64) -> bool {
        let (lo, hi) = self.boxes[b];
        let others = self.points(b);
        for pa in self.points(a) {
            // Squared distance from pa to b's box: a lower bound on its distance to b's points.
            let mut box_d2 = 0.0;
            for k in 0..3 {
                let d = (lo[k] - pa[k]).max(pa[k] - hi[k]).max(0.0);
                box_d2 += d * d;
            }
            if box_d2 >= tol2 {
                continue;
            }
            if others.iter().any(|q| distance_sq(pa, q) < tol2) {
                return true;
            }
        }
        false
    }
}

/// Union-find with path halving and union by size.
struct UnionFind {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl UnionFind {
    fn new(n: usize) -> Self {
        Self { parent: (0..n).collect(), size: vec![1; n] }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (mut ra, mut rb) = (self.find(a), self.find(b));
        if ra == rb {
            return;
        }
        if self.size[ra] < self.size[rb] {
            std::mem::swap(&mut ra, &mut rb);
        }
        self.parent[rb] = ra;
        self.size[ra] += self.size[rb];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cloud::neighbors::NeighborIndex;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// PCL's algorithm as written: region growing over radius neighbours, then its filters
    /// and order.
    fn region_growing(points: &[[f64; 3]], tol: f64, min: usize, max: usize) -> Vec<Vec<usize>> {
        let index = NeighborIndex::new(points).expect("test clouds have finite rows");
        let mut processed = vec![false; points.len()];
        let mut out = Vec::new();
        let mut nb = Vec::new();
        for &seed in index.rows() {
            if processed[seed] {
                continue;
            }
            let mut queue = vec![seed];
            processed[seed] = true;
            let mut i = 0;
            while i < queue.len() {
                index.radius(&points[queue[i]], tol, &mut nb);
                for n in &nb {
                    if !processed[n.index] {
                        processed[n.index] = true;
                        queue.push(n.index);
                    }
                }
                i += 1;
            }
            if queue.len() >= min && queue.len() <= max {
                queue.sort_unstable();
                out.push(queue);
            }
        }
        out.sort_by(|a: &Vec<usize>, b: &Vec<usize>| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
        out
    }

    fn blobs(seed: u64) -> Vec<[f64; 3]> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut points = Vec::new();
        for b in 0..40 {
            let centre = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(0.5..1.5)];
            let spread = rng.random_range(0.005..0.08);
            let n = rng.random_range(1..300);
            for _ in 0..n {
                points.push([
                    centre[0] + spread * rng.random_range(-1.0..1.0),
                    centre[1] + spread * rng.random_range(-1.0..1.0),
                    centre[2] + spread * rng.random_range(-1.0..1.0),
                ]);
            }
            if b % 7 == 0 {
                points.push([f64::NAN, 0.0, 0.0]);
            }
        }
        points
    }

    #[test]
    fn equals_region_growing_on_random_blobs() -> Result<(), CoreError> {
        for seed in 0..6 {
            let points = blobs(seed);
            for (tol, min, max) in [(0.02, 1, usize::MAX), (0.05, 10, 400), (0.011, 3, 50)] {
                let got = euclidean_clusters(&points, tol, min, max)?;
                assert_eq!(got, region_growing(&points, tol, min, max), "seed {seed} tol {tol}");
            }
        }
        Ok(())
    }

    #[test]
    fn equals_the_reference_for_one_and_two_threads() -> Result<(), Box<dyn std::error::Error>> {
        for seed in 0..4 {
            let mut points = blobs(seed + 10);
            // Dense sheets too (Kinect-like: many points per cube, cubes that nearly touch).
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            for s in 0..3 {
                let x0 = 2.0 + 0.0501 * f64::from(s);
                for _ in 0..1500 {
                    points.push([
                        x0 + 0.0005 * rng.random_range(-1.0..1.0),
                        rng.random_range(0.0..0.3),
                        rng.random_range(0.0..0.3),
                    ]);
                }
            }
            for (tol, min, max) in [(0.05, 1, usize::MAX), (0.02, 10, 400), (0.0499, 3, 5000)] {
                let want = euclidean_clusters_reference(&points, tol, min, max)?;
                assert_eq!(want, region_growing(&points, tol, min, max), "seed {seed} tol {tol}");
                for threads in [1, 2] {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
                    let got = pool.install(|| euclidean_clusters(&points, tol, min, max))?;
                    assert_eq!(got, want, "seed {seed} tol {tol} {threads} threads");
                }
            }
        }
        Ok(())
    }

    #[test]
    fn the_tolerance_is_strict() -> Result<(), CoreError> {
        // 0.25 apart, tolerance 0.25: PCL's radius search keeps d < r, so they do not join.
        let points = [[0.0, 0.0, 0.0], [0.25, 0.0, 0.0], [0.5, 0.0, 0.0]];
        assert_eq!(euclidean_clusters(&points, 0.25, 1, 10)?, [vec![0], vec![1], vec![2]]);
        assert_eq!(euclidean_clusters(&points, 0.2500001, 1, 10)?, [vec![0, 1, 2]]);
        Ok(())
    }

    #[test]
    fn bad_input_is_named() {
        let name = |r: Result<Vec<Vec<usize>>, CoreError>| match r {
            Err(CoreError::InvalidParameter { name, .. }) => name,
            other => panic!("expected an error, got {other:?}"),
        };
        assert_eq!(name(euclidean_clusters(&[[0.0; 3]], 0.0, 1, 2)), "tolerance_m");
        assert_eq!(name(euclidean_clusters(&[[0.0; 3]], f64::INFINITY, 1, 2)), "tolerance_m");
        assert_eq!(name(euclidean_clusters(&[[0.0; 3]], 0.05, 3, 2)), "max_size");
        assert_eq!(name(euclidean_clusters(&[[f64::NAN; 3]], 0.05, 1, 2)), "points");
        assert_eq!(name(euclidean_clusters(&[[1e300, 0.0, 0.0]], 0.05, 1, 2)), "tolerance_m");
    }
}
