//! [`CameraRig`]: the Kinect and the HD camera on one rigid mount (seed 002, eqs. 3.4-3.6), and
//! the projection of a Kinect pixel box into the HD image (eqs. 3.7-3.12).

use super::cameras::{ColorCamera, KinectCamera};
use super::frame::RgbdFrame;
use super::pose::{checked_rotation, CameraPose};
use super::render::RenderOptions;
use crate::error::CoreError;
use crate::scanner::{compose, rotate, Rotation3};
use crate::scene::Scene;

/// Seed 002's Kinect-to-camera rotation `R_Kinect2Cam` (eq. 3.5), as printed.
pub const RIG_ROTATION: Rotation3 = [[0.9996, -0.0123, -0.0262], [0.0125, 0.9999, 0.0072], [0.0261, -0.0075, 0.9996]];

/// Seed 002's Kinect-to-camera translation `T_Kinect2Cam` (eq. 3.5) in metres. The thesis prints
/// `(14.7016, 40.8244, 0.6894)` without units; millimetres is the reading that fits (the
/// Matlab calibration toolbox it used reports T in the unit of the checkerboard squares, given
/// in mm; metres would put the cameras 43 m apart, centimetres 43 cm, wider than the robot's
/// head): the HD camera's centre sits 4.3 cm from the Kinect's.
pub const RIG_TRANSLATION_M: [f64; 3] = [0.0147016, 0.0408244, 0.0006894];

/// A Kinect and an HD camera on one mount: `X_camera = R X_kinect + T` (eq. 3.6) for a point's
/// coordinates in the two camera frames (OpenCV axes both).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraRig {
    kinect: KinectCamera,
    color: ColorCamera,
    /// R as given (the projection of eqs. 3.10-3.12 uses it as printed).
    rotation: Rotation3,
    /// The nearest exact rotation to R (rendering needs a rigid transform).
    rotation_exact: Rotation3,
    translation_m: [f64; 3],
}

impl Default for CameraRig {
    fn default() -> Self {
        // The printed R is within 1e-4 of a rotation; the fallback is never taken.
        let exact = checked_rotation("rotation", &RIG_ROTATION).unwrap_or(RIG_ROTATION);
        CameraRig {
            kinect: KinectCamera::default(),
            color: ColorCamera::default(),
            rotation: RIG_ROTATION,
            rotation_exact: exact,
            translation_m: RIG_TRANSLATION_M,
        }
    }
}

fn finite3(name: &str, v: [f64; 3]) -> Result<(), CoreError> {
    if v.iter().any(|x| !x.is_finite() || x.abs() > 10.0) {
        return Err(CoreError::invalid(
            name,
            format!("({}, {}, {})", v[0], v[1], v[2]),
            "must be three finite numbers within +-10 m",
        ));
    }
    Ok(())
}

fn finite(name: &str, v: f64) -> Result<f64, CoreError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(CoreError::invalid(name, v, "must be finite"))
    }
}

impl CameraRig {
    /// A validated rig; `rotation` must be a rotation to within
    /// [`super::ROTATION_TOLERANCE`], `translation_m` within 10 m.
    pub fn new(
        kinect: KinectCamera,
        color: ColorCamera,
        rotation: Rotation3,
        translation_m: [f64; 3],
    ) -> Result<Self, CoreError> {
        let rotation_exact = checked_rotation("rotation", &rotation)?;
        finite3("translation_m", translation_m)?;
        Ok(CameraRig { kinect, color, rotation, rotation_exact, translation_m })
    }

    /// The Kinect.
    pub fn kinect(&self) -> &KinectCamera {
        &self.kinect
    }

    /// The HD camera.
    pub fn color(&self) -> &ColorCamera {
        &self.color
    }

    /// R as given.
    pub fn rotation(&self) -> &Rotation3 {
        &self.rotation
    }

    /// T (m).
    pub fn translation_m(&self) -> [f64; 3] {
        self.translation_m
    }

    /// The HD camera's pose when the Kinect is at `kinect_pose`: from `X_c = R X_k + T`,
    /// world-from-camera rotation `R_wk R^T` and centre `p_k - R_wk R^T T` (R replaced by its
    /// nearest rotation).
    pub fn color_pose(&self, kinect_pose: &CameraPose) -> Result<CameraPose, CoreError> {
        let r = &self.rotation_exact;
        let rt = [[r[0][0], r[1][0], r[2][0]], [r[0][1], r[1][1], r[2][1]], [r[0][2], r[1][2], r[2][2]]];
        let rotation = compose(kinect_pose.rotation(), &rt);
        let offset = rotate(&rotation, self.translation_m);
        let p = kinect_pose.position_m();
        CameraPose::new([p[0] - offset[0], p[1] - offset[1], p[2] - offset[2]], rotation)
    }

    /// Both frames with the Kinect at `kinect_pose`: `(kinect, color)`.
    pub fn render(
        &self,
        scene: &Scene,
        kinect_pose: &CameraPose,
        options: &RenderOptions,
    ) -> Result<(RgbdFrame, RgbdFrame), CoreError> {
        let color_pose = self.color_pose(kinect_pose)?;
        Ok((self.kinect.render(scene, kinect_pose, options)?, self.color.render(scene, &color_pose, options)?))
    }

    /// Kinect pixel `(u, v)` at depth `depth_m` in the HD image, by seed 002's eqs. 3.8-3.12
    /// exactly: `X_kw = (u - c_kx) / f_kx Z`, `Y_kw = (v - c_ky) / f_ky Z` (3.8, 3.9);
    /// `[X_cw, Y_cw] = [R | T] [X_kw, Y_kw, Z, 1]` (first two rows of 3.10, with R as printed and
    /// T in m); `x = X_cw / Z f_cx + c_cx`, `y = Y_cw / Z f_cy + c_cy` (3.11, 3.12). The divisor
    /// is the Kinect's `Z`, not the third row of 3.10: the thesis assumes both cameras see a
    /// point at the same depth (their image planes are parallel), so eq. 3.10's third row,
    /// printed as 1, is not used.
    pub fn project_pixel(&self, u: f64, v: f64, depth_m: f64) -> Result<(f64, f64), CoreError> {
        finite("u", u)?;
        finite("v", v)?;
        if !(depth_m.is_finite() && depth_m > 0.0) {
            return Err(CoreError::invalid("depth_m", depth_m, "must be finite and > 0"));
        }
        let k = self.kinect.intrinsics();
        let c = self.color.intrinsics();
        let (xk, yk) = ((u - k.cx) / k.fx * depth_m, (v - k.cy) / k.fy * depth_m);
        let (r, t) = (&self.rotation, self.translation_m);
        let xc = r[0][0] * xk + r[0][1] * yk + r[0][2] * depth_m + t[0];
        let yc = r[1][0] * xk + r[1][1] * yk + r[1][2] * depth_m + t[1];
        Ok((xc / depth_m * c.fx + c.cx, yc / depth_m * c.fy + c.cy))
    }

    /// The HD-image box `(x0, y0, x1, y1)` of the Kinect pixel box `u0..u1` x `v0..v1` at depth
    /// `depth_m`: the four corners through [`CameraRig::project_pixel`] (the "4 points
    /// corresponding to the boundary" of section 3.2.3), then their min and max.
    pub fn project_box(&self, u0: f64, v0: f64, u1: f64, v1: f64, depth_m: f64) -> Result<[f64; 4], CoreError> {
        let mut out = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
        for (name, value) in [("u0", u0), ("v0", v0), ("u1", u1), ("v1", v1)] {
            finite(name, value)?;
        }
        for (u, v) in [(u0, v0), (u1, v0), (u0, v1), (u1, v1)] {
            let (x, y) = self.project_pixel(u, v, depth_m)?;
            out = [out[0].min(x), out[1].min(y), out[2].max(x), out[3].max(y)];
        }
        Ok(out)
    }
}
