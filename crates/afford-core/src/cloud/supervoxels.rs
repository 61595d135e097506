//! VCCS supervoxels (PCL SupervoxelClustering) and seed 001's 39-D supervoxel features.
//!
//! Seed 001 (section III-A) over-segments the tabletop cloud with Papon et al.'s Voxel Cloud
//! Connectivity Segmentation (CVPR 2013) as PCL implements it; this is PCL 1.13's
//! `SupervoxelClustering<PointXYZRGB>` with input normals, `extract()` without refinement, on an
//! unorganised cloud (an organised one would make PCL switch to its x/z, y/z, log z transform),
//! step for step and in `f32` as PCL computes:
//!
//! 1. **Voxels.** An adjacency octree of side `voxel_m` over the finite points: its bounding box
//!    is the points' box grown evenly to a power-of-two number of voxels (PCL's
//!    `getKeyBitSize`), a point's voxel `floor((p - min) / voxel_m)`. Each voxel holds the mean
//!    position and mean colour of its points (input order, `f32`) and the normalised sum of its
//!    points' normals. Voxels are numbered in the octree's depth-first order (Morton order,
//!    x the most significant bit of each level). Each voxel's neighbours are the occupied voxels
//!    of its 3 x 3 x 3 block (26-adjacency).
//! 2. **Seeds.** An octree of side `seed_m` over the voxel centroids, grown point by point as
//!    PCL's `adoptBoundingBoxToPoint` grows it; for each occupied cell, in depth-first order,
//!    the voxel nearest its centre; kept if more than `0.05 pi (seed_m / 2)^2 / voxel_m^2`
//!    voxel centroids lie within `seed_m / 2` of it. Seed `i` (from 0) gets label `i + 1`.
//! 3. **Flow-constrained expansion**, `int(1.8 seed_m / voxel_m) - 1` passes. In each pass every
//!    supervoxel, in label order, looks at the neighbours of its voxels and takes each one whose
//!    distance to its centroid is below the distance recorded by the voxel's current owner:
//!    `D = normal_importance (1 - |n_c . n_v|) + color_importance |rgb_c - rgb_v| / 255 +
//!    spatial_importance |x_c - x_v| / seed_m`. Then supervoxels left empty are dropped and the
//!    others' centroids (mean position, mean colour, normalised normal sum) are recomputed.
//!    As in PCL the first pass measures from an all-zero centroid (the centroid is first computed
//!    after it), a seed voxel keeps the "infinite" distance (any neighbour may take it), and a
//!    voxel remembers the distance from when it was taken.
//! 4. **Adjacency**: two supervoxels are adjacent when a voxel of one neighbours a voxel of the
//!    other.
//!
//! Differences from PCL, by definition: a point whose normal is not finite still adds its
//! position and colour to its voxel but not its normal (PCL would make the voxel's normal NaN and
//! the voxel unreachable); supervoxel colours are the float means (PCL's `Supervoxel` truncates
//! them to 8 bits). Voxels no supervoxel reached, and non-finite points, have label 0.
//!
//! [`supervoxel_features`] gives seed 001's `[x, y, z, L, a, b, FPFH_1..33]` per supervoxel
//! (its definition of a supervoxel's FPFH is on the function).

use std::cmp::Ordering;
use std::collections::{BTreeSet, HashMap};

use rayon::prelude::*;

use crate::cloud::fpfh::{fpfh, FPFH_LEN};
use crate::error::CoreError;

/// PCL's importance defaults (`SupervoxelClustering`'s constructor): colour, spatial, normal.
pub const SUPERVOXEL_IMPORTANCE_DEFAULTS: (f64, f64, f64) = (0.1, 0.4, 1.0);

/// The parameters of [`supervoxels`].
#[derive(Clone, Debug, PartialEq)]
pub struct SupervoxelParams {
    /// Voxel side (m), > 0.
    pub voxel_m: f64,
    /// Seed resolution (m): seed cell side and the spatial distance's unit; > `voxel_m / 0.9`
    /// so that at least one expansion pass runs.
    pub seed_m: f64,
    /// Weight of the colour distance (RGB / 255), >= 0.
    pub color_importance: f64,
    /// Weight of the spatial distance (metres / `seed_m`), >= 0.
    pub spatial_importance: f64,
    /// Weight of the normal distance (1 - |cos|), >= 0.
    pub normal_importance: f64,
}

impl SupervoxelParams {
    /// `voxel_m`, `seed_m` and PCL's default importances.
    pub fn new(voxel_m: f64, seed_m: f64) -> Self {
        let (color_importance, spatial_importance, normal_importance) = SUPERVOXEL_IMPORTANCE_DEFAULTS;
        SupervoxelParams { voxel_m, seed_m, color_importance, spatial_importance, normal_importance }
    }
}

/// The result of [`supervoxels`]. Voxels are in PCL's order (see the module doc); supervoxels
/// in ascending label order. Labels start at 1; 0 means "no supervoxel".
#[derive(Clone, Debug, PartialEq)]
pub struct Supervoxels {
    /// Mean position of each voxel's points (m).
    pub voxel_centroids: Vec<[f64; 3]>,
    /// Mean colour of each voxel's points (0..255).
    pub voxel_colors: Vec<[f64; 3]>,
    /// Unit normal of each voxel (zero when none of its points had a finite normal).
    pub voxel_normals: Vec<[f64; 3]>,
    /// Supervoxel label of each voxel.
    pub voxel_labels: Vec<u32>,
    /// Each input point's voxel, -1 for a non-finite point.
    pub point_voxels: Vec<i64>,
    /// Each input point's supervoxel label.
    pub point_labels: Vec<u32>,
    /// The supervoxels' labels, ascending (gaps where a seed's supervoxel emptied).
    pub labels: Vec<u32>,
    /// Each supervoxel's centroid (mean of its voxel centroids, m).
    pub centroids: Vec<[f64; 3]>,
    /// Each supervoxel's mean voxel colour (0..255).
    pub colors: Vec<[f64; 3]>,
    /// Each supervoxel's unit normal (normalised sum of its voxel normals).
    pub normals: Vec<[f64; 3]>,
    /// Each supervoxel's number of voxels.
    pub sizes: Vec<usize>,
    /// Each supervoxel's adjacent labels, ascending.
    pub adjacency: Vec<Vec<u32>>,
    /// Expansion passes run (`int(1.8 seed_m / voxel_m) - 1`).
    pub iterations: usize,
}

/// A voxel's or a centroid's data, `f32` as PCL's `VoxelData`.
#[derive(Clone, Copy, Debug, Default)]
struct VoxelData {
    xyz: [f32; 3],
    rgb: [f32; 3],
    normal: [f32; 4],
}

const F32_EPS: f64 = f32::EPSILON as f64;

fn norm3(a: [f32; 3], b: [f32; 3]) -> f32 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// Eigen's SSE dot product of two `Vector4f`: lanes (0 + 2) + (1 + 3).
fn dot4(a: &[f32; 4], b: &[f32; 4]) -> f32 {
    let p = [a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3]];
    (p[0] + p[2]) + (p[1] + p[3])
}

/// Eigen's `normalize()`: a zero vector stays zero.
fn normalize4(v: &mut [f32; 4]) {
    let z = dot4(v, v);
    if z > 0.0 {
        let n = z.sqrt();
        v.iter_mut().for_each(|c| *c /= n);
    }
}

/// Octree keys in depth-first order: the dimension whose keys differ in the highest bit
/// decides, x before y before z at the same bit.
fn morton_cmp(a: &[u32; 3], b: &[u32; 3]) -> Ordering {
    let less_msb = |x: u32, y: u32| x < y && x < (x ^ y);
    let mut dim = 0;
    let mut best = 0u32;
    for k in 0..3 {
        let y = a[k] ^ b[k];
        if less_msb(best, y) {
            dim = k;
            best = y;
        }
    }
    a[dim].cmp(&b[dim])
}

/// PCL's `getKeyBitSize` for an empty octree: the box grown evenly to `2^depth` cells, as
/// (min, max, depth).
fn octree_box(min: [f64; 3], max: [f64; 3], res: f64) -> ([f64; 3], [f64; 3], u32) {
    let max_key = |k: usize| ((max[k] - min[k] - F32_EPS) / res).ceil().max(0.0) as u64;
    let max_voxels = max_key(0).max(max_key(1)).max(max_key(2)).max(2);
    let depth = ((max_voxels as f64).log2() - F32_EPS).ceil().clamp(0.0, 32.0) as u32;
    let side = (1u64 << depth) as f64 * res;
    let (mut lo, mut hi) = (min, max);
    for k in 0..3 {
        let over = (side - (max[k] - min[k])) / 2.0;
        if over > F32_EPS {
            lo[k] -= over;
            hi[k] += over;
        }
    }
    (lo, hi, depth)
}

fn key_of(p: [f32; 3], min: [f64; 3], res: f64) -> [u32; 3] {
    [0, 1, 2].map(|k| ((f64::from(p[k]) - min[k]) / res) as u32)
}

/// The occupied cells of PCL's `OctreePointCloudSearch(seed_m)` over `points`, grown point by
/// point (`adoptBoundingBoxToPoint`), as cell centres in depth-first order.
fn seed_cell_centres(points: &[[f32; 3]], res: f64) -> Vec<[f32; 3]> {
    let mut keys: HashMap<[u32; 3], ()> = HashMap::new();
    let (mut min, mut max) = ([0.0f64; 3], [0.0f64; 3]);
    let mut depth = 0u32;
    let mut defined = false;
    for p in points {
        let pd = p.map(f64::from);
        loop {
            let lower = [0, 1, 2].map(|k| pd[k] < min[k]);
            let upper = [0, 1, 2].map(|k| pd[k] >= max[k]);
            if defined && !lower.iter().chain(&upper).any(|v| *v) {
                break;
            }
            if !defined {
                for k in 0..3 {
                    min[k] = pd[k] - res / 2.0;
                    max[k] = pd[k] + res / 2.0;
                }
                (min, max, depth) = octree_box(min, max, res);
                defined = true;
                continue;
            }
            // A new root level: the old tree becomes the child on the side away from the point.
            let old_side = (1u64 << depth) as f64 * res;
            let mut shift = [0u32; 3];
            for k in 0..3 {
                if !upper[k] {
                    min[k] -= old_side;
                    shift[k] = 1 << depth;
                }
            }
            depth += 1;
            let side = (1u64 << depth) as f64 * res - F32_EPS;
            for k in 0..3 {
                max[k] = min[k] + side;
            }
            keys = keys.into_keys().map(|key| ([0, 1, 2].map(|k| key[k] + shift[k]), ())).collect();
        }
        keys.insert(key_of(*p, min, res), ());
    }
    let mut sorted: Vec<[u32; 3]> = keys.into_keys().collect();
    sorted.sort_by(morton_cmp);
    sorted.iter().map(|key| [0, 1, 2].map(|k| ((f64::from(key[k]) + 0.5) * res + min[k]) as f32)).collect()
}

/// A uniform hash grid over the voxel centroids for the seed searches.
struct Grid<'a> {
    points: &'a [[f32; 3]],
    cell: f64,
    cells: HashMap<[i64; 3], Vec<u32>>,
}

impl<'a> Grid<'a> {
    fn new(points: &'a [[f32; 3]], cell: f64) -> Self {
        let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        for (i, p) in points.iter().enumerate() {
            cells.entry(Self::cell_of(p, cell)).or_default().push(i as u32);
        }
        Grid { points, cell, cells }
    }

    fn cell_of(p: &[f32; 3], cell: f64) -> [i64; 3] {
        p.map(|v| (f64::from(v) / cell).floor() as i64)
    }

    fn sq(a: &[f32; 3], b: &[f32; 3]) -> f32 {
        let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
    }

    /// Points strictly within `sqrt(r2)` (`r2 <= cell^2`), counted: FLANN keeps `d2 < r2`, as PCL uses it.
    fn count_within(&self, q: &[f32; 3], r2: f32) -> usize {
        let c = Self::cell_of(q, self.cell);
        let mut n = 0;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(ids) = self.cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        n += ids.iter().filter(|&&i| Self::sq(&self.points[i as usize], q) < r2).count();
                    }
                }
            }
        }
        n
    }

    /// The nearest point (lowest index on ties), searching rings of cells outwards.
    fn nearest(&self, q: &[f32; 3]) -> usize {
        let c = Self::cell_of(q, self.cell);
        let mut best = (f32::INFINITY, usize::MAX);
        for ring in 0i64.. {
            for dx in -ring..=ring {
                for dy in -ring..=ring {
                    for dz in -ring..=ring {
                        if dx.abs().max(dy.abs()).max(dz.abs()) != ring {
                            continue;
                        }
                        if let Some(ids) = self.cells.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                            for &i in ids {
                                let d = Self::sq(&self.points[i as usize], q);
                                if d < best.0 || (d == best.0 && (i as usize) < best.1) {
                                    best = (d, i as usize);
                                }
                            }
                        }
                    }
                }
            }
            // Anything in ring + 1 is at least ring cells away.
            let reach = ring as f64 * self.cell;
            if best.1 != usize::MAX && f64::from(best.0) < reach * reach {
                break;
            }
            if ring > 1 << 20 {
                break;
            }
        }
        best.1
    }
}

fn check_params(p: &SupervoxelParams) -> Result<(), CoreError> {
    if !(p.voxel_m.is_finite() && p.voxel_m > 0.0) {
        return Err(CoreError::invalid("voxel_m", p.voxel_m, "must be finite and > 0"));
    }
    if !(p.seed_m.is_finite() && p.seed_m > 0.0) {
        return Err(CoreError::invalid("seed_m", p.seed_m, "must be finite and > 0"));
    }
    for (name, v) in [
        ("color_importance", p.color_importance),
        ("spatial_importance", p.spatial_importance),
        ("normal_importance", p.normal_importance),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(CoreError::invalid(name, v, "must be finite and >= 0"));
        }
    }
    Ok(())
}

/// Expansion passes PCL runs: `int(1.8f * seed / voxel) - 1` in `f32`.
fn passes(p: &SupervoxelParams) -> usize {
    let depth = (1.8f32 * (p.seed_m as f32) / (p.voxel_m as f32)) as i64;
    (depth - 1).max(0) as usize
}

/// VCCS supervoxels of `points` with per-point `colors` (0..255) and `normals` (see the module
/// doc). Rows of `points` with a non-finite coordinate are skipped.
pub fn supervoxels(
    points: &[[f64; 3]],
    colors: &[[f64; 3]],
    normals: &[[f64; 3]],
    params: &SupervoxelParams,
) -> Result<Supervoxels, CoreError> {
    check_params(params)?;
    let n = points.len();
    for (name, len) in [("colors", colors.len()), ("normals", normals.len())] {
        if len != n {
            return Err(CoreError::Shape {
                name: name.into(),
                got: format!("({len}, 3)"),
                expected: format!("({n}, 3), one row per point"),
            });
        }
    }
    let iterations = passes(params);
    if iterations == 0 {
        return Err(CoreError::invalid(
            "seed_m",
            params.seed_m,
            format!(
                "must exceed voxel_m / 0.9 = {} (PCL runs int(1.8 seed_m / voxel_m) - 1 expansion passes)",
                params.voxel_m / 0.9
            ),
        ));
    }
    // PCL reads float32 clouds: every kernel step below is in f32, the octree boxes in f64.
    let mut finite: Vec<usize> = Vec::with_capacity(n);
    let mut p32: Vec<[f32; 3]> = Vec::with_capacity(n);
    for (i, p) in points.iter().enumerate() {
        let q = p.map(|v| v as f32);
        if q.iter().all(|v| v.is_finite()) {
            let c = colors[i];
            if let Some(k) = (0..3).find(|&k| !(c[k].is_finite() && (0.0..=255.0).contains(&c[k]))) {
                return Err(CoreError::invalid(format!("colors[{i}, {k}]"), c[k], "must be in [0, 255]"));
            }
            finite.push(i);
        } else if p.iter().any(|v| v.is_finite() && (v.abs() > f64::from(f32::MAX))) {
            return Err(CoreError::invalid(format!("points[{i}]"), format!("{p:?}"), "is beyond float32 range"));
        }
        p32.push(q);
    }
    if finite.is_empty() {
        return Err(CoreError::invalid("points", format!("{n} rows"), "has no finite point"));
    }
    let voxel_res = f64::from(params.voxel_m as f32);
    let seed_res = f64::from(params.seed_m as f32);

    // 1. Voxels.
    let mut lo = [f64::MAX; 3];
    let mut hi = [f64::MIN; 3];
    for &i in &finite {
        for k in 0..3 {
            lo[k] = lo[k].min(f64::from(p32[i][k]));
            hi[k] = hi[k].max(f64::from(p32[i][k]));
        }
    }
    let (min, _, _) = octree_box(lo, hi, voxel_res);
    let mut first_seen: HashMap<[u32; 3], usize> = HashMap::new();
    let mut keys: Vec<[u32; 3]> = Vec::new();
    let mut sums: Vec<(VoxelData, u32)> = Vec::new();
    let mut point_tmp = vec![usize::MAX; n];
    for &i in &finite {
        let key = key_of(p32[i], min, voxel_res);
        let t = *first_seen.entry(key).or_insert_with(|| {
            keys.push(key);
            sums.push((VoxelData::default(), 0));
            keys.len() - 1
        });
        point_tmp[i] = t;
        let (data, count) = &mut sums[t];
        *count += 1;
        let c = colors[i].map(|v| v as f32);
        for k in 0..3 {
            data.xyz[k] += p32[i][k];
            data.rgb[k] += c[k];
        }
        let nv = normals[i].map(|v| v as f32);
        if nv.iter().all(|v| v.is_finite()) {
            data.normal.iter_mut().zip(nv).for_each(|(s, v)| *s += v);
        }
    }
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|a, b| morton_cmp(&keys[*a], &keys[*b]));
    let mut rank = vec![0usize; keys.len()];
    for (r, &t) in order.iter().enumerate() {
        rank[t] = r;
    }
    let voxels: Vec<VoxelData> = order
        .iter()
        .map(|&t| {
            let (mut d, count) = sums[t];
            let c = count as f32;
            for k in 0..3 {
                d.rgb[k] /= c;
                d.xyz[k] /= c;
            }
            normalize4(&mut d.normal);
            d
        })
        .collect();
    let nv = voxels.len();
    let index: HashMap<[u32; 3], u32> = order.iter().enumerate().map(|(r, &t)| (keys[t], r as u32)).collect();
    // 26-adjacency (PCL's lists include the voxel itself, which never changes the outcome).
    let neighbours: Vec<Vec<u32>> = order
        .par_iter()
        .map(|&t| {
            let key = keys[t];
            let mut out = Vec::with_capacity(27);
            for dx in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dz in -1i64..=1 {
                        let q = [i64::from(key[0]) + dx, i64::from(key[1]) + dy, i64::from(key[2]) + dz];
                        if q.iter().any(|v| *v < 0 || *v > i64::from(u32::MAX)) {
                            continue;
                        }
                        if let Some(&j) = index.get(&q.map(|v| v as u32)) {
                            out.push(j);
                        }
                    }
                }
            }
            out
        })
        .collect();

    // 2. Seeds.
    let centroids: Vec<[f32; 3]> = voxels.iter().map(|v| v.xyz).collect();
    let centres = seed_cell_centres(&centroids, seed_res);
    let radius = 0.5f32 * params.seed_m as f32;
    let vres = params.voxel_m as f32;
    // PCL writes 3.1415926536f, which is f32's PI.
    let min_points = 0.05f32 * radius * radius * std::f32::consts::PI / (vres * vres);
    let grid = Grid::new(&centroids, f64::from(radius));
    let seeds: Vec<usize> = centres
        .par_iter()
        .map(|c| grid.nearest(c))
        .collect::<Vec<_>>()
        .into_iter()
        .filter(|&s| grid.count_within(&centroids[s], radius * radius) as f32 > min_points)
        .collect();

    // 3. Expansion.
    let (ci, si, ni) =
        (params.color_importance as f32, params.spatial_importance as f32, params.normal_importance as f32);
    let seed32 = params.seed_m as f32;
    let distance = |c: &VoxelData, v: &VoxelData| -> f32 {
        let spatial = norm3(c.xyz, v.xyz) / seed32;
        let color = norm3(c.rgb, v.rgb) / 255.0;
        let dot = dot4(&c.normal, &v.normal);
        (1.0 - dot.abs()) * ni + color * ci + spatial * si
    };
    struct Helper {
        label: u32,
        leaves: BTreeSet<u32>,
        centroid: VoxelData,
        alive: bool,
    }
    let mut owner: Vec<Option<usize>> = vec![None; nv];
    let mut dist: Vec<f32> = vec![f32::MAX; nv];
    let mut helpers: Vec<Helper> = seeds
        .iter()
        .enumerate()
        .map(|(i, _)| Helper {
            label: i as u32 + 1,
            leaves: BTreeSet::new(),
            centroid: VoxelData::default(),
            alive: true,
        })
        .collect();
    for (h, &s) in seeds.iter().enumerate() {
        helpers[h].leaves.insert(s as u32);
        owner[s] = Some(h);
    }
    for _ in 0..iterations {
        for h in 0..helpers.len() {
            if !helpers[h].alive {
                continue;
            }
            let leaves = std::mem::take(&mut helpers[h].leaves);
            let centroid = helpers[h].centroid;
            let mut new_owned: Vec<u32> = Vec::new();
            for &leaf in &leaves {
                for &nb in &neighbours[leaf as usize] {
                    let nb_us = nb as usize;
                    if owner[nb_us] == Some(h) {
                        continue;
                    }
                    let d = distance(&centroid, &voxels[nb_us]);
                    if d < dist[nb_us] {
                        dist[nb_us] = d;
                        if let Some(old) = owner[nb_us] {
                            helpers[old].leaves.remove(&nb);
                        }
                        owner[nb_us] = Some(h);
                        new_owned.push(nb);
                    }
                }
            }
            helpers[h].leaves = leaves;
            helpers[h].leaves.extend(new_owned);
        }
        for helper in helpers.iter_mut().filter(|h| h.alive) {
            if helper.leaves.is_empty() {
                helper.alive = false;
                continue;
            }
            let mut c = VoxelData::default();
            for &leaf in &helper.leaves {
                let v = &voxels[leaf as usize];
                for k in 0..4 {
                    c.normal[k] += v.normal[k];
                }
                for k in 0..3 {
                    c.xyz[k] += v.xyz[k];
                    c.rgb[k] += v.rgb[k];
                }
            }
            normalize4(&mut c.normal);
            let size = helper.leaves.len() as f32;
            for k in 0..3 {
                c.xyz[k] /= size;
                c.rgb[k] /= size;
            }
            helper.centroid = c;
        }
    }

    // 4. Outputs.
    let label_of = |o: Option<usize>| o.map_or(0, |h| helpers[h].label);
    let voxel_labels: Vec<u32> = owner.iter().map(|o| label_of(*o)).collect();
    let point_voxels: Vec<i64> = point_tmp.iter().map(|&t| if t == usize::MAX { -1 } else { rank[t] as i64 }).collect();
    let point_labels: Vec<u32> =
        point_voxels.iter().map(|&v| if v < 0 { 0 } else { voxel_labels[v as usize] }).collect();
    let alive: Vec<&Helper> = helpers.iter().filter(|h| h.alive).collect();
    let adjacency: Vec<Vec<u32>> = alive
        .iter()
        .map(|h| {
            let mut set = BTreeSet::new();
            for &leaf in &h.leaves {
                for &nb in &neighbours[leaf as usize] {
                    let l = voxel_labels[nb as usize];
                    if l != 0 && l != h.label {
                        set.insert(l);
                    }
                }
            }
            set.into_iter().collect()
        })
        .collect();
    let widen = |v: [f32; 3]| v.map(f64::from);
    Ok(Supervoxels {
        voxel_centroids: voxels.iter().map(|v| widen(v.xyz)).collect(),
        voxel_colors: voxels.iter().map(|v| widen(v.rgb)).collect(),
        voxel_normals: voxels.iter().map(|v| widen([v.normal[0], v.normal[1], v.normal[2]])).collect(),
        voxel_labels,
        point_voxels,
        point_labels,
        labels: alive.iter().map(|h| h.label).collect(),
        centroids: alive.iter().map(|h| widen(h.centroid.xyz)).collect(),
        colors: alive.iter().map(|h| widen(h.centroid.rgb)).collect(),
        normals: alive
            .iter()
            .map(|h| widen([h.centroid.normal[0], h.centroid.normal[1], h.centroid.normal[2]]))
            .collect(),
        sizes: alive.iter().map(|h| h.leaves.len()).collect(),
        adjacency,
        iterations,
    })
}

/// Length of seed 001's supervoxel feature: `[x, y, z, L, a, b]` and the 33 FPFH bins.
pub const SUPERVOXEL_FEATURE_LEN: usize = 6 + FPFH_LEN;

/// Seed 001's 39-D feature `[x, y, z, L, a, b, FPFH_1..33]` of each supervoxel of `sv` (in
/// `sv.labels` order), for the cloud `points` / `normals` that `sv` was computed from:
///
/// - `x, y, z`: the supervoxel's centroid (m);
/// - `L, a, b`: CIE L*a*b* of its mean colour / 255 ([`rgb_to_lab`], scikit-image's `rgb2lab`);
/// - `FPFH`: PCL's FPFH-33 ([`crate::cloud::fpfh::fpfh`], neighbours within `fpfh_radius_m`
///   over the whole cloud) of the supervoxel's *representative point*: of the input points the
///   supervoxel labels that have a finite normal, the one nearest its centroid (lowest row on
///   ties). A point of the cloud rather than the centroid itself, so the histogram describes
///   surface the sensor saw (a centroid of a curved patch lies off it) and is PCL's own value
///   for that point.
///
/// # Errors
/// [`CoreError::Shape`] when `points` / `normals` are not the rows `sv` was computed from;
/// [`CoreError::InvalidParameter`] for a bad `fpfh_radius_m`, or naming `normals` when a
/// supervoxel has no point with a finite normal.
pub fn supervoxel_features(
    sv: &Supervoxels,
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    fpfh_radius_m: f64,
) -> Result<Vec<[f64; SUPERVOXEL_FEATURE_LEN]>, CoreError> {
    if points.len() != sv.point_labels.len() {
        return Err(CoreError::Shape {
            name: "points".into(),
            got: format!("({}, 3)", points.len()),
            expected: format!("({}, 3), the cloud the supervoxels were computed from", sv.point_labels.len()),
        });
    }
    if !(fpfh_radius_m.is_finite() && fpfh_radius_m > 0.0) {
        return Err(CoreError::invalid("fpfh_radius_m", fpfh_radius_m, "must be finite and > 0"));
    }
    let slot: HashMap<u32, usize> = sv.labels.iter().enumerate().map(|(i, &l)| (l, i)).collect();
    let mut best: Vec<(f64, usize)> = vec![(f64::INFINITY, usize::MAX); sv.labels.len()];
    for (row, (&label, p)) in sv.point_labels.iter().zip(points).enumerate() {
        let Some(&i) = slot.get(&label) else { continue };
        if !normals.get(row).is_some_and(|n| n.iter().all(|v| v.is_finite())) {
            continue;
        }
        let c = sv.centroids[i];
        let d2 = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2);
        if d2 < best[i].0 {
            best[i] = (d2, row);
        }
    }
    if let Some(i) = best.iter().position(|b| b.1 == usize::MAX) {
        return Err(CoreError::invalid(
            "normals",
            format!("no finite normal among supervoxel {}'s points", sv.labels[i]),
            "every supervoxel needs one point with a finite normal for its FPFH",
        ));
    }
    let histograms = fpfh(points, normals, fpfh_radius_m)?;
    Ok(best
        .iter()
        .enumerate()
        .map(|(i, &(_, row))| {
            let mut f = [0.0; SUPERVOXEL_FEATURE_LEN];
            f[..3].copy_from_slice(&sv.centroids[i]);
            f[3..6].copy_from_slice(&rgb_to_lab(sv.colors[i].map(|v| v / 255.0)));
            for (out, h) in f[6..].iter_mut().zip(histograms[row]) {
                *out = f64::from(h);
            }
            f
        })
        .collect())
}

/// CIE L*a*b* (D65, 2-degree observer) of an sRGB colour in [0, 1], as scikit-image's
/// `rgb2lab`: the sRGB curve, its `xyz_from_rgb` matrix, the white (0.95047, 1, 1.08883) and the
/// 0.008856 / 7.787 linear segment.
pub fn rgb_to_lab(rgb: [f64; 3]) -> [f64; 3] {
    const M: [[f64; 3]; 3] =
        [[0.412453, 0.357580, 0.180423], [0.212671, 0.715160, 0.072169], [0.019334, 0.119193, 0.950227]];
    const WHITE: [f64; 3] = [0.95047, 1.0, 1.08883];
    let lin = rgb.map(|c| if c > 0.04045 { ((c + 0.055) / 1.055).powf(2.4) } else { c / 12.92 });
    let f = |k: usize| {
        let t = (M[k][0] * lin[0] + M[k][1] * lin[1] + M[k][2] * lin[2]) / WHITE[k];
        if t > 0.008856 {
            t.cbrt()
        } else {
            7.787 * t + 16.0 / 116.0
        }
    };
    let (fx, fy, fz) = (f(0), f(1), f(2));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Two parallel noisy planes 5 cm apart with different colours.
    type Cloud = (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<[f64; 3]>);

    fn two_planes(seed: u64) -> Cloud {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut p, mut c, mut n) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..6000 {
            let z = if i % 2 == 0 { 1.0 } else { 1.05 };
            p.push([rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3), z]);
            c.push(if i % 2 == 0 { [200.0, 20.0, 20.0] } else { [20.0, 20.0, 200.0] });
            n.push([rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05), -1.0]);
        }
        (p, c, n)
    }

    fn interleave(k: [u32; 3]) -> u128 {
        let mut m = 0u128;
        for bit in (0..32).rev() {
            for (d, v) in k.iter().enumerate() {
                m |= u128::from((v >> bit) & 1) << (bit * 3 + (2 - d as u32));
            }
        }
        m
    }

    #[test]
    fn morton_order_is_bit_interleaving_x_first() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..10_000 {
            let a = [0; 3].map(|_| rng.random_range(0..1u32 << 12));
            let b = [0; 3].map(|_| rng.random_range(0..1u32 << 12));
            assert_eq!(morton_cmp(&a, &b), interleave(a).cmp(&interleave(b)), "{a:?} {b:?}");
        }
    }

    #[test]
    fn octree_box_is_centred_power_of_two() {
        let (lo, hi, depth) = octree_box([0.0, 0.0, 0.0], [0.1, 0.05, 0.0], 0.01);
        assert_eq!(depth, 4);
        for k in 0..3 {
            assert!((hi[k] - lo[k] - 0.16).abs() < 1e-12, "{k}: {lo:?} {hi:?}");
        }
        assert!((lo[0] + 0.03).abs() < 1e-12 && (lo[1] + 0.055).abs() < 1e-12);
    }

    #[test]
    fn planes_apart_stay_apart() {
        let (p, c, n) = two_planes(2);
        let sv = supervoxels(&p, &c, &n, &SupervoxelParams::new(0.01, 0.04)).expect("valid input");
        let mut lower = BTreeSet::new();
        let mut upper = BTreeSet::new();
        for (i, &l) in sv.point_labels.iter().enumerate() {
            if l != 0 {
                if i % 2 == 0 {
                    lower.insert(l)
                } else {
                    upper.insert(l)
                };
            }
        }
        assert!(lower.len() > 5 && upper.len() > 5);
        assert!(lower.is_disjoint(&upper));
        for (i, label) in sv.labels.iter().enumerate() {
            let other = if lower.contains(label) { &upper } else { &lower };
            assert!(sv.adjacency[i].iter().all(|l| !other.contains(l)));
        }
    }

    #[test]
    fn same_bits_for_one_and_two_threads() {
        let (p, c, n) = two_planes(3);
        let params = SupervoxelParams::new(0.008, 0.05);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool")
                .install(|| supervoxels(&p, &c, &n, &params))
                .expect("valid input")
        };
        assert_eq!(run(1), run(2));
    }

    #[test]
    fn bad_input_names_the_parameter() {
        let (p, c, n) = two_planes(4);
        let e = supervoxels(&p, &c, &n, &SupervoxelParams::new(0.0, 0.05)).expect_err("zero voxel");
        assert!(e.to_string().contains("voxel_m"), "{e}");
        let e = supervoxels(&p, &c, &n, &SupervoxelParams::new(0.01, 0.01)).expect_err("no pass");
        assert!(e.to_string().contains("seed_m"), "{e}");
        let e = supervoxels(&p, &c[..3], &n, &SupervoxelParams::new(0.01, 0.05)).expect_err("short colours");
        assert!(e.to_string().contains("colors"), "{e}");
        let nan = vec![[f64::NAN; 3]; 4];
        let e = supervoxels(&nan, &c[..4], &n[..4], &SupervoxelParams::new(0.01, 0.05)).expect_err("no finite point");
        assert!(e.to_string().contains("points"), "{e}");
    }

    #[test]
    fn features_are_centroid_lab_and_a_member_points_fpfh() {
        let (p, c, n) = two_planes(5);
        let sv = supervoxels(&p, &c, &n, &SupervoxelParams::new(0.01, 0.05)).expect("valid input");
        let f = supervoxel_features(&sv, &p, &n, 0.03).expect("valid input");
        let all = fpfh(&p, &n, 0.03).expect("valid input");
        assert_eq!(f.len(), sv.labels.len());
        for (i, row) in f.iter().enumerate() {
            assert_eq!(row[..3], sv.centroids[i]);
            // Brute force: the labelled point nearest the centroid.
            let c = sv.centroids[i];
            let d2 = |q: &[f64; 3]| (0..3).map(|k| (q[k] - c[k]).powi(2)).sum::<f64>();
            let (rep, _) = p
                .iter()
                .enumerate()
                .filter(|(r, _)| sv.point_labels[*r] == sv.labels[i])
                .min_by(|a, b| d2(a.1).total_cmp(&d2(b.1)))
                .expect("non-empty supervoxel");
            assert!(row[6..].iter().zip(&all[rep]).all(|(a, b)| *a == f64::from(*b)));
            assert!(row[3] > 0.0 && row[3] < 100.0);
        }
        let e = supervoxel_features(&sv, &p[..10], &n[..10], 0.03).expect_err("other cloud");
        assert!(e.to_string().contains("points"), "{e}");
        let e = supervoxel_features(&sv, &p, &n, 0.0).expect_err("zero radius");
        assert!(e.to_string().contains("fpfh_radius_m"), "{e}");
    }

    #[test]
    fn lab_of_primaries() {
        // scikit-image 0.26's rgb2lab of white, red and black.
        let white = rgb_to_lab([1.0, 1.0, 1.0]);
        assert!((white[0] - 100.0).abs() < 1e-3 && white[1].abs() < 1e-2 && white[2].abs() < 1e-2, "{white:?}");
        let red = rgb_to_lab([1.0, 0.0, 0.0]);
        for (g, w) in red.iter().zip([53.240_587_9, 80.092_308_2, 67.202_751_0]) {
            assert!((g - w).abs() < 1e-6, "{red:?}");
        }
        let black = rgb_to_lab([0.0, 0.0, 0.0]);
        assert!(black.iter().all(|v| v.abs() < 1e-12), "{black:?}");
    }
}
