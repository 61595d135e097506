//! Seed 002's localisation of a Kinect frame (section 3.2) in one call: the pass-through
//! filter, the planes removed, the rest voxel-downsampled, Euclidean clusters, each cluster's
//! pixel box in the Kinect image (eq. 3.7) and median depth.
//!
//! The same kernels in the same order as `afford.tabletop.localise` ran them one Python call
//! after another (so the same candidates bit for bit); one call saves the float64 copy of the
//! whole frame, the boolean masks and gathers, and the inlier arrays' round trip through Python.
//! Carrying the boxes into the HD image (eqs. 3.8-3.12) stays with the rig, in Python.

use rayon::prelude::*;

use crate::cloud::euclidean::euclidean_clusters;
use crate::cloud::ransac::{segment_planes, PlaneConfig};
use crate::cloud::voxel::voxel_downsample;
use crate::error::CoreError;
use crate::rgbd::Intrinsics;

/// The settings of [`localise_frame`] (`afford.tabletop.LOCALISE_DEFAULTS`).
#[derive(Clone, Debug, PartialEq)]
pub struct LocaliseConfig {
    /// Points farther than this along the optical axis are dropped first (m).
    pub max_depth_m: f64,
    /// The RANSAC planes (seed 002: 2 cm, 100 iterations, 400 inliers, 40 %).
    pub planes: PlaneConfig,
    /// The voxel grid of the off-plane points (m).
    pub voxel_m: f64,
    /// Euclidean cluster tolerance (m).
    pub tolerance_m: f64,
    /// Smallest cluster kept (voxel points).
    pub min_size: usize,
    /// Largest cluster kept (voxel points).
    pub max_size: usize,
}

/// One object candidate: its voxel points, Kinect pixel box and median depth.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// The cluster's voxel centroids, camera frame (m), in the cluster's order.
    pub points: Vec<[f64; 3]>,
    /// `(u0, v0, u1, v1)`: floor of the smallest and ceiling of the largest projected pixel
    /// coordinates (eq. 3.7), inclusive.
    pub kinect_box: [i64; 4],
    /// The median of the points' depths (numpy's: the mean of the two middle values for an
    /// even count), m.
    pub depth_m: f64,
}

/// The object candidates of a Kinect frame's camera-frame points (`(H * W)` rows, NaN where
/// not valid), largest cluster first, with the Kinect's intrinsics `[fx, fy, cx, cy]`.
///
/// Empty when nothing but planes is left (a real outcome, not an error).
///
/// # Errors
/// No row with `z <= max_depth_m` (named `kinect_frame`), or a bad setting (named as its
/// keyword).
pub fn localise_frame(
    points: &[[f32; 3]],
    config: &LocaliseConfig,
    intrinsics: [f64; 4],
) -> Result<Vec<Candidate>, CoreError> {
    // NaN rows (holes) fail the comparison and go with the far points.
    let near: Vec<[f64; 3]> =
        points.iter().filter(|p| f64::from(p[2]) <= config.max_depth_m).map(|p| p.map(f64::from)).collect();
    localise_near(near, points.len(), config, intrinsics)
}

/// [`localise_frame`] from the frame's depth image itself (`depth_m`, row-major `height x
/// width` with `intrinsics`' size, NaN where not valid): the same candidates bit for bit as
/// `localise_frame(&frame.points_camera(), ..)`, without making the points of the pixels the
/// pass-through drops (about 40 % of the standard tabletop's): a kept pixel's point is
/// [`RgbdFrame::points_camera`](crate::rgbd::RgbdFrame::points_camera)'s, unprojected in `f64`
/// and rounded to `f32`. Image rows over rayon, gathered in order.
///
/// # Errors
/// As [`localise_frame`]; [`Intrinsics::validate`]'s; `depth_m` (named) when its length is
/// not `width x height`.
pub fn localise_depth(
    depth_m: &[f32],
    intrinsics: &Intrinsics,
    config: &LocaliseConfig,
) -> Result<Vec<Candidate>, CoreError> {
    intrinsics.validate()?;
    let (width, height) = (intrinsics.width, intrinsics.height);
    if depth_m.len() != width * height {
        return Err(CoreError::invalid(
            "depth_m",
            format!("{} pixels", depth_m.len()),
            format!("must hold width x height = {width} x {height} pixels"),
        ));
    }
    let max_depth_m = config.max_depth_m;
    let near: Vec<[f64; 3]> = depth_m
        .par_chunks(width)
        .enumerate()
        .flat_map_iter(|(v, row)| {
            // NaN (holes) fails the comparison, as in `localise_frame`.
            row.iter()
                .enumerate()
                .filter(move |(_, &z)| f64::from(z) <= max_depth_m)
                .map(move |(u, &z)| intrinsics.unproject(u as f64, v as f64, f64::from(z)).map(|c| f64::from(c as f32)))
        })
        .collect();
    localise_near(near, depth_m.len(), config, [intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy])
}

/// The pipeline after the pass-through: `near` holds the kept rows in frame order, `pixels`
/// is the frame's size (for the error message).
fn localise_near(
    near: Vec<[f64; 3]>,
    pixels: usize,
    config: &LocaliseConfig,
    intrinsics: [f64; 4],
) -> Result<Vec<Candidate>, CoreError> {
    if near.is_empty() {
        return Err(CoreError::invalid(
            "kinect_frame",
            format!("{pixels} pixels"),
            format!("has no valid depth pixel within max_depth_m = {}", config.max_depth_m),
        ));
    }
    let mut keep = vec![true; near.len()];
    if near.len() >= 3 {
        for plane in segment_planes(&near, &config.planes)? {
            for r in plane.inliers {
                keep[r] = false;
            }
        }
    }
    let rest: Vec<[f64; 3]> = near.iter().zip(&keep).filter(|(_, k)| **k).map(|(p, _)| *p).collect();
    if rest.is_empty() {
        return Ok(Vec::new());
    }
    let voxels = voxel_downsample(&rest, config.voxel_m)?.centroids;
    if voxels.len() < config.min_size {
        return Ok(Vec::new());
    }
    let clusters = euclidean_clusters(&voxels, config.tolerance_m, config.min_size, config.max_size)?;
    let [fx, fy, cx, cy] = intrinsics;
    Ok(clusters
        .into_iter()
        .map(|rows| {
            let obj: Vec<[f64; 3]> = rows.iter().map(|&r| voxels[r]).collect();
            let (mut u0, mut v0, mut u1, mut v1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
            for p in &obj {
                let (u, v) = (p[0] / p[2] * fx + cx, p[1] / p[2] * fy + cy); // eq. 3.7
                (u0, v0, u1, v1) = (u0.min(u), v0.min(v), u1.max(u), v1.max(v));
            }
            let kinect_box = [u0.floor(), v0.floor(), u1.ceil(), v1.ceil()].map(|x| x as i64);
            Candidate { kinect_box, depth_m: median(obj.iter().map(|p| p[2]).collect()), points: obj }
        })
        .collect())
}

/// numpy's median of finite values: the middle one, or the mean `(a + b) / 2` of the two middle
/// ones for an even count.
fn median(mut z: Vec<f64>) -> f64 {
    z.sort_unstable_by(f64::total_cmp);
    let n = z.len();
    if n % 2 == 1 {
        z[n / 2]
    } else {
        (z[n / 2 - 1] + z[n / 2]) / 2.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_on_a_table_is_one_candidate_with_its_projected_box() {
        // A 1 m x 1 m table 0.9 m away (one plane), a 6 cm cube in front of it, a hole, a far
        // point beyond max_depth_m; pixel boxes and depths checked by hand-rolled sums.
        let mut points: Vec<[f32; 3]> = Vec::new();
        for i in 0..100 {
            for j in 0..100 {
                points.push([i as f32 * 0.01 - 0.5, j as f32 * 0.01 - 0.5, 0.9]);
            }
        }
        let mut cube = Vec::new();
        for i in 0..13 {
            for j in 0..13 {
                cube.push([0.1025 + i as f32 * 0.005, 0.0525 + j as f32 * 0.005, 0.8]);
                // voxel centres
            }
        }
        points.extend(&cube);
        points.push([f32::NAN; 3]);
        points.push([0.0, 0.0, 3.0]);
        let config = LocaliseConfig {
            max_depth_m: 1.5,
            planes: PlaneConfig::default(),
            voxel_m: 0.005,
            tolerance_m: 0.05,
            min_size: 100,
            max_size: 20_000,
        };
        let k = [500.0, 500.0, 320.0, 240.0];
        let found = localise_frame(&points, &config, k).expect("valid");
        assert_eq!(found.len(), 1);
        let c = &found[0];
        assert_eq!(c.points.len(), cube.len());
        assert!(c.points.iter().all(|p| (p[2] - 0.8).abs() < 1e-6));
        let u = |x: f64, z: f64| x / z * 500.0 + 320.0;
        let v = |y: f64, z: f64| y / z * 500.0 + 240.0;
        let z = f64::from(0.8f32);
        let (lo, hi) = ([0.1025f32, 0.0525].map(f64::from), [0.1625f32, 0.1125].map(f64::from));
        let want = [u(lo[0], z).floor(), v(lo[1], z).floor(), u(hi[0], z).ceil(), v(hi[1], z).ceil()];
        let got = c.kinect_box.map(|x| x as f64);
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= 1.0, "{got:?} vs {want:?}"); // voxel centroids move by < 1 px
        }
        assert!((c.depth_m - z).abs() < 1e-6);
        // Nothing near: an error naming the frame.
        let far = [[0.0f32, 0.0, 3.0], [f32::NAN; 3]];
        assert!(localise_frame(&far, &config, k).expect_err("far").to_string().contains("kinect_frame"));
        assert!(localise_frame(&points, &LocaliseConfig { voxel_m: 0.0, ..config }, k)
            .expect_err("voxel")
            .to_string()
            .contains("voxel_m"));
    }

    #[test]
    fn from_the_depth_image_equals_from_the_points_on_the_standard_tabletop() -> Result<(), Box<dyn std::error::Error>>
    {
        // The standard tabletop (`afford bench perception`'s frame) at half size, every Kinect
        // effect on: the same candidates bit for bit from the depth image as from the frame's
        // points, on 1 and 2 threads.
        use crate::rgbd::{look_at, KinectCamera, KinectEffects, RenderOptions};
        let text = include_str!("../../../../python/afford/data/standard_tabletop.json");
        let scene = crate::scene::scene_from_json(text)?;
        let pose = look_at([0.0, 0.0, 1.4], [0.85, 0.0, 0.75], [0.0, 0.0, 1.0])?;
        let camera = KinectCamera::new(Intrinsics::KINECT.scaled(0.5), KinectEffects::default())?;
        let frame = camera.render(&scene, &pose, &RenderOptions::default())?;
        let k = frame.intrinsics;
        let config = LocaliseConfig {
            max_depth_m: 1.5,
            planes: PlaneConfig::default(),
            voxel_m: 0.005,
            tolerance_m: 0.05,
            min_size: 30,
            max_size: 20_000,
        };
        let bits = |found: &[Candidate]| -> Vec<(Vec<u64>, [i64; 4], u64)> {
            found
                .iter()
                .map(|c| (c.points.iter().flatten().map(|v| v.to_bits()).collect(), c.kinect_box, c.depth_m.to_bits()))
                .collect()
        };
        let want = bits(&localise_frame(&frame.points_camera(), &config, [k.fx, k.fy, k.cx, k.cy])?);
        assert!(want.len() >= 3, "{} candidates", want.len());
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
            let got = pool.install(|| localise_depth(&frame.depth_m, &k, &config))?;
            assert!(bits(&got) == want, "{threads} threads");
        }
        // A depth image of the wrong size, bad intrinsics: named.
        let err = localise_depth(&frame.depth_m[1..], &k, &config).expect_err("size").to_string();
        assert!(err.contains("depth_m"), "{err}");
        let err = localise_depth(&frame.depth_m, &Intrinsics { fx: f64::NAN, ..k }, &config).expect_err("fx");
        assert!(err.to_string().contains("fx"), "{err}");
        Ok(())
    }

    #[test]
    fn median_is_numpys() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(median(vec![0.1, 0.2]), (0.1 + 0.2) / 2.0);
    }
}
