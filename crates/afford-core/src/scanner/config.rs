use std::f64::consts::{FRAC_PI_2, PI};

use crate::error::{positive_at_most, CoreError};

/// Largest accepted image width or height (pixels).
pub const MAX_IMAGE_SIDE: usize = 8192;

/// Geometry of the scanner and of its mount on the robot.
///
/// Pixel `(row, col)` looks along pitch `pitch_top_rad - (row + 0.5) * v_fov_rad / height` and
/// yaw `h_fov_rad / 2 - (col + 0.5) * h_fov_rad / width` in the robot frame, so row 0 is the top
/// and column 0 the far left. The defaults are the Kurt3D-like robot of seed 000
/// (0.45 x 0.33 x 0.47 m): a 720 x 720 sweep over 180 deg x 82.8 deg, from 10 deg above the
/// horizon down to 72.8 deg below it, mounted 0.18 m ahead of the body centre (the front top of
/// the body, which ends at 0.225 m) and 0.40 m above the ground, as in
/// `standard_scene.json`. The robot's own body is never seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScannerConfig {
    /// Columns (pixels).
    pub width: usize,
    /// Rows (pixels).
    pub height: usize,
    /// Horizontal field of view (rad), in (0, 2 pi].
    pub h_fov_rad: f64,
    /// Vertical field of view (rad), in (0, pi].
    pub v_fov_rad: f64,
    /// Pitch of the top edge of the image (rad); the bottom edge is `pitch_top_rad - v_fov_rad`.
    pub pitch_top_rad: f64,
    /// Rays that hit nothing within this range read it (m).
    pub max_range_m: f64,
    /// Scanner origin ahead of the robot's centre along its heading (m).
    pub mount_forward_m: f64,
    /// Scanner origin above the ground (m).
    pub mount_height_m: f64,
}

impl Default for ScannerConfig {
    fn default() -> Self {
        ScannerConfig {
            width: 720,
            height: 720,
            h_fov_rad: PI,
            v_fov_rad: 82.8_f64.to_radians(),
            pitch_top_rad: 10.0_f64.to_radians(),
            max_range_m: 10.0,
            mount_forward_m: 0.18,
            mount_height_m: 0.40,
        }
    }
}

impl ScannerConfig {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), CoreError> {
        for (name, v) in [("width", self.width), ("height", self.height)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                return Err(CoreError::invalid(name, v, format!("must be in [1, {MAX_IMAGE_SIDE}]")));
            }
        }
        positive_at_most("h_fov_rad", self.h_fov_rad, 2.0 * PI)?;
        positive_at_most("v_fov_rad", self.v_fov_rad, PI)?;
        let top = self.pitch_top_rad;
        if !top.is_finite() || top > FRAC_PI_2 || top - self.v_fov_rad < -FRAC_PI_2 - 1e-12 {
            return Err(CoreError::invalid(
                "pitch_top_rad",
                top,
                "the sweep [pitch_top_rad - v_fov_rad, pitch_top_rad] must lie within [-pi/2, pi/2]",
            ));
        }
        positive_at_most("max_range_m", self.max_range_m, 1.0e4)?;
        if !self.mount_forward_m.is_finite() || self.mount_forward_m.abs() > 10.0 {
            return Err(CoreError::invalid("mount_forward_m", self.mount_forward_m, "must be finite, within +-10 m"));
        }
        positive_at_most("mount_height_m", self.mount_height_m, 100.0)?;
        Ok(())
    }

    /// Angular pitch step between rows (rad).
    pub fn pitch_step_rad(&self) -> f64 {
        self.v_fov_rad / self.height as f64
    }

    /// Angular yaw step between columns (rad).
    pub fn yaw_step_rad(&self) -> f64 {
        self.h_fov_rad / self.width as f64
    }

    /// Pitch of row `row`'s rays (rad).
    pub fn row_pitch_rad(&self, row: usize) -> f64 {
        self.pitch_top_rad - (row as f64 + 0.5) * self.pitch_step_rad()
    }

    /// Yaw of column `col`'s rays in the robot frame (rad).
    pub fn col_yaw_rad(&self, col: usize) -> f64 {
        0.5 * self.h_fov_rad - (col as f64 + 0.5) * self.yaw_step_rad()
    }
}
