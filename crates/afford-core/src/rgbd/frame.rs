//! [`RgbdFrame`]: one rendered image, its depth and its points.

use super::intrinsics::Intrinsics;
use super::pose::CameraPose;

/// One frame, row-major `height x width` arrays, row `v` = 0 at the top, column `u` = 0 at the
/// left (OpenCV's image axes).
#[derive(Debug, Clone, PartialEq)]
pub struct RgbdFrame {
    /// The camera's intrinsics.
    pub intrinsics: Intrinsics,
    /// The camera's pose.
    pub pose: CameraPose,
    /// Depth along the optical axis (m) as the sensor reports it; NaN where not valid.
    pub depth_m: Vec<f32>,
    /// Colour (sRGB-free linear albedo x shading, 0-255).
    pub rgb: Vec<[u8; 3]>,
    /// What each ray really hit: the object's index in the scene, [`super::HIT_FLOOR`] or
    /// [`super::HIT_NOTHING`]. **Ground truth, for evaluation only; never an input to a learner.**
    pub object_index: Vec<i32>,
    /// Where `depth_m` holds a reading.
    pub valid: Vec<bool>,
}

impl RgbdFrame {
    /// Image width (pixels).
    pub fn width(&self) -> usize {
        self.intrinsics.width
    }

    /// Image height (pixels).
    pub fn height(&self) -> usize {
        self.intrinsics.height
    }

    /// The measured points in the camera frame (m), one per pixel in row-major order (pixel
    /// `(u, v)` is row `v * width + u`), NaN where not valid: `((u - cx) / fx z, (v - cy) / fy z, z)`.
    pub fn points_camera(&self) -> Vec<[f32; 3]> {
        self.points_in(|p| p)
    }

    /// The measured points in the world frame (m), ordered and NaN like
    /// [`RgbdFrame::points_camera`].
    pub fn points_world(&self) -> Vec<[f32; 3]> {
        self.points_in(|p| self.pose.to_world(p))
    }

    /// Every pixel's camera-frame point moved by `to_frame` (NaN rows where not valid).
    fn points_in(&self, to_frame: impl Fn([f64; 3]) -> [f64; 3]) -> Vec<[f32; 3]> {
        let w = self.width();
        self.depth_m
            .iter()
            .enumerate()
            .map(|(i, &z)| {
                if z.is_nan() {
                    [f32::NAN; 3]
                } else {
                    let q = to_frame(self.intrinsics.unproject((i % w) as f64, (i / w) as f64, f64::from(z)));
                    [q[0] as f32, q[1] as f32, q[2] as f32]
                }
            })
            .collect()
    }
}
