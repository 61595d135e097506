//! [`Intrinsics`]: a pinhole camera's image size, focal lengths and principal point (seed 002,
//! eqs. 3.2-3.3), with OpenCV's conventions.

use crate::error::CoreError;
use crate::scanner::MAX_IMAGE_SIDE;

/// A pinhole camera without distortion: image size and the matrix `A = [[fx, 0, cx], [0, fy,
/// cy], [0, 0, 1]]` of seed 002's eq. 3.2 (skew `gamma` = 0, as the calibration found).
///
/// Frames are OpenCV's: camera x right, y down, z forward (the optical axis); pixel `(u, v)` is
/// column `u`, row `v`, and its centre is at integer `(u, v)`, so a camera-frame point
/// `(x, y, z)` projects to `u = fx x / z + cx`, `v = fy y / z + cy` (eq. 3.7) and pixel
/// `(u, v)` looks along `((u - cx) / fx, (v - cy) / fy, 1)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Columns (pixels).
    pub width: usize,
    /// Rows (pixels).
    pub height: usize,
    /// Focal length along x (pixels).
    pub fx: f64,
    /// Focal length along y (pixels).
    pub fy: f64,
    /// Principal point, column (pixels).
    pub cx: f64,
    /// Principal point, row (pixels).
    pub cy: f64,
}

impl Intrinsics {
    /// The Kinect's depth / colour camera as seed 002 calibrated it (eq. 3.3, `A_kinect`):
    /// 640 x 480, fx 521.1204, fy 520.5478, cx 313.4031, cy 256.1400.
    pub const KINECT: Intrinsics =
        Intrinsics { width: 640, height: 480, fx: 521.1204, fy: 520.5478, cx: 313.4031, cy: 256.1400 };

    /// The HD camera as seed 002 calibrated it (eq. 3.3, `A_camera`): fx 990.2451,
    /// fy 989.2745, cx 670.8475, cy 418.1278. The thesis does not print the image size; 1280 x 960
    /// is the one that fits: 4:3 like the Kinect at twice its size, its field of view
    /// (65.8 x 51.8 deg) just contains the Kinect's (63.1 x 49.5 deg), which is what an HD camera
    /// mounted beside a Kinect to see the same objects needs, and the principal point lies within
    /// 31 and 62 pixels of the image centre, as calibrated principal points do. (1280 x 720 would
    /// crop the Kinect's view to 40 deg vertically.)
    pub const COLOR: Intrinsics =
        Intrinsics { width: 1280, height: 960, fx: 990.2451, fy: 989.2745, cx: 670.8475, cy: 418.1278 };

    /// Checks sizes in `[1, MAX_IMAGE_SIDE]`, positive finite focal lengths and a finite
    /// principal point, naming the first bad field.
    pub fn validate(&self) -> Result<(), CoreError> {
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if !(1..=MAX_IMAGE_SIDE).contains(&v) {
                return Err(CoreError::invalid(name, v, format!("must be in [1, {MAX_IMAGE_SIDE}] pixels")));
            }
        }
        for (name, v) in [("fx", self.fx), ("fy", self.fy)] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0e6) {
                return Err(CoreError::invalid(name, v, "must be a finite focal length in (0, 1e6] pixels"));
            }
        }
        for (name, v) in [("cx", self.cx), ("cy", self.cy)] {
            if !(v.is_finite() && v.abs() <= 1.0e6) {
                return Err(CoreError::invalid(name, v, "must be a finite pixel coordinate within +-1e6"));
            }
        }
        Ok(())
    }

    /// Number of pixels.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// True for a zero-size image (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Pixel `(u, v)` of a camera-frame point (eq. 3.7); not finite for `z = 0`.
    pub fn project(&self, p_camera: [f64; 3]) -> (f64, f64) {
        (self.fx * p_camera[0] / p_camera[2] + self.cx, self.fy * p_camera[1] / p_camera[2] + self.cy)
    }

    /// The camera-frame point at depth `z_m` along pixel `(u, v)`'s ray (eqs. 3.8-3.9).
    pub fn unproject(&self, u: f64, v: f64, z_m: f64) -> [f64; 3] {
        [(u - self.cx) / self.fx * z_m, (v - self.cy) / self.fy * z_m, z_m]
    }

    /// The same camera with its image scaled by `factor` (sizes rounded, focal lengths and
    /// principal point scaled about the top-left corner's pixel centre): small test images of
    /// the same field of view.
    pub fn scaled(&self, factor: f64) -> Intrinsics {
        let size = |n: usize| ((n as f64 * factor).round() as usize).max(1);
        Intrinsics {
            width: size(self.width),
            height: size(self.height),
            fx: self.fx * factor,
            fy: self.fy * factor,
            cx: (self.cx + 0.5) * factor - 0.5,
            cy: (self.cy + 0.5) * factor - 0.5,
        }
    }
}
