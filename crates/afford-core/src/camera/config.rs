//! [`CameraConfig`]: the pinhole geometry, the mount on the robot and the stereo error model.

use std::f64::consts::FRAC_PI_2;

use crate::error::{finite, positive_at_most, CoreError};
use crate::scanner::{pinhole_focal_px, MAX_IMAGE_SIDE};

/// Geometry, mount and error model of the stereo-like camera of seed 003 (Kim et al.: a stereo
/// head giving 192 x 256 range + grey images).
///
/// # Geometry
/// A pinhole camera, square pixels, principal point at the image centre, focal length
/// `f = (width / 2) / tan(h_fov_rad / 2)` (182.8 px at the defaults, so the vertical field of
/// view is 55.4 deg). Pixel `(row, col)` looks through its centre, row 0 at the top (see
/// [`crate::scanner::pinhole_directions`]).
///
/// # Mount
/// The optical centre sits `mount_forward_m` ahead of and `mount_height_m` above the robot base
/// pose (in the robot's own frame, so it tilts with the robot's pitch and roll), and the optical
/// axis is pitched `mount_pitch_down_rad` below the robot's heading.
///
/// # Stereo error model
/// * **Depth noise**: a stereo rig of baseline `b` and focal length `f` turns a disparity error of
///   `sigma_d` pixels into a depth error `sigma_z = z^2 sigma_d / (f b)`: it grows with the
///   square of the depth `z` (along the optical axis). The defaults (`b` = 0.12 m,
///   `sigma_d` = 0.1 px) give `k = sigma_d / (f b)` = 0.0046 / m: 4.6 mm at 1 m, 11 cm at 5 m,
///   46 cm at 10 m. The error moves the point along its ray (range error `sigma_z / cos` of
///   the angle to the axis).
/// * **Dropouts** (pixels with no stereo return): independent per pixel with probability
///   `1 - (1 - p_base)(1 - p_range)(1 - p_texture)`, where
///   `p_range = dropout_far * (range / max_range_m)^2` and
///   `p_texture = dropout_untextured * exp(-contrast / texture_contrast_ref)`, with `contrast`
///   the mean absolute grey difference to the 4 neighbours (stereo matching fails on uniform
///   surfaces). Returns beyond `max_range_m` and rays that hit nothing are invalid too.
/// * The **grey image** has no noise and no dropouts.
///
/// Noise is drawn from ChaCha8 streams keyed by `(seed, frame_index)`, one stream per row, like
/// the scanner's: frames differ, and a frame repeats bit-identically at any thread count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraConfig {
    /// Columns (pixels); the paper's 256.
    pub width: usize,
    /// Rows (pixels); the paper's 192.
    pub height: usize,
    /// Horizontal field of view (rad), in (0, 170 deg].
    pub h_fov_rad: f64,
    /// Optical centre ahead of the robot base along its heading (m).
    pub mount_forward_m: f64,
    /// Optical centre above the robot base (m).
    pub mount_height_m: f64,
    /// Optical axis below the robot's heading (rad), in (-pi/2, pi/2).
    pub mount_pitch_down_rad: f64,
    /// Stereo returns beyond this range are invalid (m).
    pub max_range_m: f64,
    /// Grey levels are rendered up to this range; beyond it a pixel reads as sky (m).
    pub render_range_m: f64,
    /// Stereo baseline (m), for the depth-noise model.
    pub baseline_m: f64,
    /// Disparity noise (pixels, one standard deviation); 0 disables depth noise.
    pub disparity_noise_px: f64,
    /// Dropout probability of every pixel, in [0, 1].
    pub dropout_base: f64,
    /// Extra dropout probability at `max_range_m`, growing with the squared range, in [0, 1].
    pub dropout_far: f64,
    /// Dropout probability of a perfectly uniform (untextured) pixel, in [0, 1].
    pub dropout_untextured: f64,
    /// Grey contrast at which the untextured dropout falls to `1/e` of its value (> 0).
    pub texture_contrast_ref: f64,
    /// Root seed of the noise and dropouts.
    pub seed: u64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        CameraConfig {
            width: 256,
            height: 192,
            h_fov_rad: 70.0_f64.to_radians(),
            mount_forward_m: 0.3,
            mount_height_m: 1.0,
            mount_pitch_down_rad: 20.0_f64.to_radians(),
            max_range_m: 12.0,
            render_range_m: 40.0,
            baseline_m: 0.12,
            disparity_noise_px: 0.1,
            dropout_base: 0.02,
            dropout_far: 0.3,
            dropout_untextured: 0.5,
            texture_contrast_ref: 0.01,
            seed: 0,
        }
    }
}

fn probability(name: &str, v: f64) -> Result<(), CoreError> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(CoreError::invalid(name, v, "must be a probability in [0, 1]"))
    }
}

impl CameraConfig {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), CoreError> {
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if !(2..=MAX_IMAGE_SIDE).contains(&v) {
                return Err(CoreError::invalid(name, v, format!("must be in [2, {MAX_IMAGE_SIDE}]")));
            }
        }
        positive_at_most("h_fov_rad", self.h_fov_rad, 170.0_f64.to_radians())?;
        if !self.mount_forward_m.is_finite() || self.mount_forward_m.abs() > 10.0 {
            return Err(CoreError::invalid("mount_forward_m", self.mount_forward_m, "must be finite, within +-10 m"));
        }
        if !self.mount_height_m.is_finite() || self.mount_height_m.abs() > 100.0 {
            return Err(CoreError::invalid("mount_height_m", self.mount_height_m, "must be finite, within +-100 m"));
        }
        let pitch = self.mount_pitch_down_rad;
        if !(pitch.is_finite() && pitch.abs() < FRAC_PI_2) {
            return Err(CoreError::invalid("mount_pitch_down_rad", pitch, "must be in (-pi/2, pi/2)"));
        }
        positive_at_most("max_range_m", self.max_range_m, 1.0e4)?;
        positive_at_most("render_range_m", self.render_range_m, 1.0e5)?;
        if self.render_range_m < self.max_range_m {
            return Err(CoreError::invalid("render_range_m", self.render_range_m, "must be at least max_range_m"));
        }
        positive_at_most("baseline_m", self.baseline_m, 100.0)?;
        finite("disparity_noise_px", self.disparity_noise_px)?;
        if !(0.0..=100.0).contains(&self.disparity_noise_px) {
            return Err(CoreError::invalid("disparity_noise_px", self.disparity_noise_px, "must be in [0, 100]"));
        }
        probability("dropout_base", self.dropout_base)?;
        probability("dropout_far", self.dropout_far)?;
        probability("dropout_untextured", self.dropout_untextured)?;
        positive_at_most("texture_contrast_ref", self.texture_contrast_ref, 1.0e3)?;
        Ok(())
    }

    /// Focal length (pixels).
    pub fn focal_px(&self) -> f64 {
        pinhole_focal_px(self.width, self.h_fov_rad)
    }

    /// The depth-noise factor `k = disparity_noise_px / (focal_px baseline_m)` (1/m): the depth
    /// error at depth `z` is `k z^2` (one standard deviation).
    pub fn depth_noise_per_m(&self) -> f64 {
        self.disparity_noise_px / (self.focal_px() * self.baseline_m)
    }
}
