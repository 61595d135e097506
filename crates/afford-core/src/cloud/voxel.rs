//! Voxel-grid downsampling (PCL VoxelGrid: the centroid of each occupied voxel).
//!
//! # Definition (PCL 1.13, `pcl::VoxelGrid<PointXYZ>` with a cubic leaf)
//!
//! - Non-finite rows are skipped.
//! - The leaf index of a point is `floor(x * (1 / voxel_m)) - floor(min_x * (1 / voxel_m))` per
//!   axis, evaluated in `float` as PCL does (the coordinates, the leaf size and its inverse
//!   rounded to `float`), so that a point within a `float` rounding of a voxel face falls in
//!   the voxel PCL puts it in; `min_x` is the smallest finite coordinate.
//! - Each occupied voxel gives one point, the mean of its points (summed in `f64`, in row
//!   order; PCL sums in `float`, so centroids agree to `float` rounding, about 1e-7 m).
//! - Output order is PCL's: ascending `i + j * nx + k * nx * ny`, i.e. by `(k, j, i)`.
//!
//! PCL refuses grids of more than `2^31` voxels (it returns the input unchanged with a
//! warning); here the index is 64-bit and any grid works.
//!
//! # Example
//! ```
//! use afford_core::cloud::voxel::voxel_downsample;
//! let points = [[0.01, 0.01, 0.0], [0.03, 0.01, 0.0], [0.15, 0.0, 0.0], [f64::NAN, 0.0, 0.0]];
//! let grid = voxel_downsample(&points, 0.1)?;
//! assert_eq!(grid.centroids.len(), 2);
//! assert!((grid.centroids[0][0] - 0.02).abs() < 1e-12);
//! assert_eq!(grid.voxel_of_row, [Some(0), Some(0), Some(1), None]);
//! # Ok::<(), afford_core::CoreError>(())
//! ```

use rayon::prelude::*;

use super::neighbors::is_finite_point;
use crate::error::CoreError;

/// A downsampled cloud: one centroid per occupied voxel, in PCL's order.
#[derive(Debug, Clone, PartialEq)]
pub struct VoxelGrid {
    /// The centroid of each occupied voxel, in metres.
    pub centroids: Vec<[f64; 3]>,
    /// How many input points each voxel holds.
    pub counts: Vec<usize>,
    /// For each input row, the voxel (index into `centroids`) it fell in; `None` for
    /// non-finite rows.
    pub voxel_of_row: Vec<Option<usize>>,
}

/// Downsamples `points` to the centroids of the occupied voxels of side `voxel_m`; see the
/// [module docs](self).
///
/// # Errors
/// [`CoreError::InvalidParameter`] naming `voxel_m` (not finite and positive, or so small its
/// `float` inverse overflows) or `points` (no finite row).
pub fn voxel_downsample(points: &[[f64; 3]], voxel_m: f64) -> Result<VoxelGrid, CoreError> {
    let leaf = voxel_m as f32;
    if !(voxel_m.is_finite() && voxel_m > 0.0 && leaf > 0.0 && (1.0 / leaf).is_finite()) {
        return Err(CoreError::invalid("voxel_m", voxel_m, "must be finite and > 0 (and representable as a float)"));
    }
    let inverse = 1.0f32 / leaf;
    let (mut min_p, mut max_p) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    let mut finite = 0usize;
    for p in points.iter().filter(|p| is_finite_point(p)) {
        finite += 1;
        for a in 0..3 {
            min_p[a] = min_p[a].min(p[a] as f32);
            max_p[a] = max_p[a].max(p[a] as f32);
        }
    }
    if finite == 0 {
        return Err(CoreError::invalid(
            "points",
            format!("{} rows, none finite", points.len()),
            "must have at least one finite row",
        ));
    }
    let min_b = min_p.map(|m| (m * inverse).floor());
    // `floor(x * inverse)` is monotone in x, so the largest index per axis is the largest
    // coordinate's. PCL's order is ascending `i + j nx + k nx ny`; with the row in the low bits
    // one `u64` per point sorts to (voxel, row), the order of the reference's tuples.
    let extent: [f64; 3] = std::array::from_fn(|a| f64::from((max_p[a] * inverse).floor() - min_b[a]) + 1.0);
    let row_bits = usize::BITS - points.len().leading_zeros();
    let voxels = extent[0] * extent[1] * extent[2];
    if voxels.is_nan() || voxels >= 2f64.powi(63 - row_bits as i32) {
        return voxel_downsample_reference(points, voxel_m); // a grid too large to pack
    }
    let (nx, ny) = (extent[0] as u64, extent[1] as u64);
    let mut keyed: Vec<u64> = Vec::with_capacity(finite);
    keyed.extend(points.iter().enumerate().filter(|(_, p)| is_finite_point(p)).map(|(row, p)| {
        let ijk: [u64; 3] = std::array::from_fn(|a| ((p[a] as f32 * inverse).floor() - min_b[a]) as u64);
        ((ijk[0] + nx * (ijk[1] + ny * ijk[2])) << row_bits) | row as u64
    }));
    keyed.par_sort_unstable();
    let row_mask = (1u64 << row_bits) - 1;
    let mut centroids = Vec::new();
    let mut counts = Vec::new();
    let mut voxel_of_row = vec![None; points.len()];
    let mut start = 0;
    while start < keyed.len() {
        let voxel = keyed[start] >> row_bits;
        let mut end = start;
        let mut sum = [0.0f64; 3];
        while end < keyed.len() && keyed[end] >> row_bits == voxel {
            let row = (keyed[end] & row_mask) as usize;
            for a in 0..3 {
                sum[a] += points[row][a];
            }
            voxel_of_row[row] = Some(centroids.len());
            end += 1;
        }
        let n = (end - start) as f64;
        centroids.push(sum.map(|s| s / n));
        counts.push(end - start);
        start = end;
    }
    Ok(VoxelGrid { centroids, counts, voxel_of_row })
}

/// The previous [`voxel_downsample`] (a sort of `(k, j, i, row)` tuples), kept as the
/// equality tests' and benches' reference.
///
/// # Errors
/// As [`voxel_downsample`].
pub fn voxel_downsample_reference(points: &[[f64; 3]], voxel_m: f64) -> Result<VoxelGrid, CoreError> {
    let leaf = voxel_m as f32;
    if !(voxel_m.is_finite() && voxel_m > 0.0 && leaf > 0.0 && (1.0 / leaf).is_finite()) {
        return Err(CoreError::invalid("voxel_m", voxel_m, "must be finite and > 0 (and representable as a float)"));
    }
    let inverse = 1.0f32 / leaf;
    let mut min_p = [f32::INFINITY; 3];
    let mut any = false;
    for p in points.iter().filter(|p| is_finite_point(p)) {
        any = true;
        for a in 0..3 {
            min_p[a] = min_p[a].min(p[a] as f32);
        }
    }
    if !any {
        return Err(CoreError::invalid(
            "points",
            format!("{} rows, none finite", points.len()),
            "must have at least one finite row",
        ));
    }
    let min_b = min_p.map(|m| (m * inverse).floor());
    // (k, j, i, row): sorting these gives PCL's voxel order, rows ascending inside a voxel.
    let mut keyed: Vec<(i64, i64, i64, usize)> = points
        .iter()
        .enumerate()
        .filter(|(_, p)| is_finite_point(p))
        .map(|(row, p)| {
            let ijk: [i64; 3] = std::array::from_fn(|a| ((p[a] as f32 * inverse).floor() - min_b[a]) as i64);
            (ijk[2], ijk[1], ijk[0], row)
        })
        .collect();
    keyed.par_sort_unstable();
    let mut centroids = Vec::new();
    let mut counts = Vec::new();
    let mut voxel_of_row = vec![None; points.len()];
    let mut start = 0;
    while start < keyed.len() {
        let key = (keyed[start].0, keyed[start].1, keyed[start].2);
        let mut end = start;
        let mut sum = [0.0f64; 3];
        while end < keyed.len() && (keyed[end].0, keyed[end].1, keyed[end].2) == key {
            let row = keyed[end].3;
            for a in 0..3 {
                sum[a] += points[row][a];
            }
            voxel_of_row[row] = Some(centroids.len());
            end += 1;
        }
        let n = (end - start) as f64;
        centroids.push(sum.map(|s| s / n));
        counts.push(end - start);
        start = end;
    }
    Ok(VoxelGrid { centroids, counts, voxel_of_row })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::collections::BTreeMap;

    #[test]
    fn equals_a_hash_map_reference_with_pcl_order() -> Result<(), CoreError> {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let points: Vec<[f64; 3]> = (0..20_000)
            .map(|i| {
                if i % 97 == 0 {
                    [0.0, f64::NAN, 0.0]
                } else {
                    // Rounded to float, as fixture clouds are, so the float leaf rule is exact.
                    [rng.random_range(-0.7..0.9), rng.random_range(-0.3..0.2), rng.random_range(0.5..1.5)]
                        .map(|v: f64| f64::from(v as f32))
                }
            })
            .collect();
        let voxel_m = 0.05;
        let grid = voxel_downsample(&points, voxel_m)?;
        // Reference: absolute voxel coordinates (the offset by min does not change the order).
        let mut cells: BTreeMap<(i64, i64, i64), Vec<usize>> = BTreeMap::new();
        for (row, p) in points.iter().enumerate().filter(|(_, p)| is_finite_point(p)) {
            let c = |a: usize| (p[a] / voxel_m).floor() as i64;
            cells.entry((c(2), c(1), c(0))).or_default().push(row);
        }
        assert_eq!(grid.centroids.len(), cells.len());
        for (v, rows) in cells.values().enumerate() {
            assert_eq!(grid.counts[v], rows.len());
            for (a, &got) in grid.centroids[v].iter().enumerate() {
                let mean = rows.iter().map(|&r| points[r][a]).sum::<f64>() / rows.len() as f64;
                assert!((got - mean).abs() < 1e-12);
            }
            assert!(rows.iter().all(|&r| grid.voxel_of_row[r] == Some(v)));
        }
        Ok(())
    }

    #[test]
    fn equals_the_reference_bit_for_bit_packed_or_not() -> Result<(), CoreError> {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        // A Kinect-like cloud (f32 coordinates, many points per voxel, holes) on 1 and 2
        // threads, and one spread so wide that the packed key does not fit (the tuple path).
        let dense: Vec<[f64; 3]> = (0..30_000)
            .map(|i| {
                if i % 53 == 0 {
                    [f64::NAN; 3]
                } else {
                    [rng.random_range(-0.4..0.4), rng.random_range(-0.3..0.1), rng.random_range(0.6..1.4)]
                        .map(|v: f64| f64::from(v as f32))
                }
            })
            .collect();
        let mut wide = dense.clone();
        wide.push([1e9, -1e9, 1e9]);
        for (points, voxel_m) in [(&dense, 0.005), (&dense, 0.02), (&wide, 0.005)] {
            let want = voxel_downsample_reference(points, voxel_m)?;
            for threads in [1, 2] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
                let got = pool.install(|| voxel_downsample(points, voxel_m))?;
                assert_eq!(got.counts, want.counts);
                assert_eq!(got.voxel_of_row, want.voxel_of_row);
                let bits = |g: &VoxelGrid| g.centroids.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert!(bits(&got) == bits(&want));
            }
        }
        Ok(())
    }

    #[test]
    fn bad_input_is_named() {
        let name = |r: Result<VoxelGrid, CoreError>| match r {
            Err(CoreError::InvalidParameter { name, .. }) => name,
            other => panic!("expected an error, got {other:?}"),
        };
        assert_eq!(name(voxel_downsample(&[[0.0; 3]], 0.0)), "voxel_m");
        assert_eq!(name(voxel_downsample(&[[0.0; 3]], -1.0)), "voxel_m");
        assert_eq!(name(voxel_downsample(&[[0.0; 3]], f64::NAN)), "voxel_m");
        assert_eq!(name(voxel_downsample(&[[0.0; 3]], 1e-300)), "voxel_m");
        assert_eq!(name(voxel_downsample(&[], 0.01)), "points");
        assert_eq!(name(voxel_downsample(&[[f64::NAN; 3]], 0.01)), "points");
    }
}
