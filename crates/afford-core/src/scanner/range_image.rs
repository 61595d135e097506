use super::{RobotPose, ScannerConfig};

/// `object_index` of a pixel whose ray hit the ground plane.
pub const OBJECT_INDEX_GROUND: i32 = -1;
/// `object_index` of a pixel whose ray hit nothing within `max_range_m`.
pub const OBJECT_INDEX_NOTHING: i32 = -2;
/// `object_index` of a pixel a cell-restricted scan did not cast.
pub const OBJECT_INDEX_UNSCANNED: i32 = -3;

/// One scan: row-major `height x width` arrays, row 0 at the top, column 0 at the far left.
///
/// A ray that hits nothing reads `max_range_m` with `hit = false`. In a cell-restricted scan
/// the pixels not cast read NaN with `object_index = OBJECT_INDEX_UNSCANNED` and
/// `scanned = false`; nothing else is ever NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeImage {
    /// The scanner that took it.
    pub config: ScannerConfig,
    /// The robot pose it was taken from.
    pub robot_pose: RobotPose,
    /// Range along each ray (m), `height * width`.
    pub ranges: Vec<f32>,
    /// Whether each ray hit a surface within `max_range_m`.
    pub hit: Vec<bool>,
    /// Index of the scene object hit, or one of the `OBJECT_INDEX_*` codes.
    pub object_index: Vec<i32>,
    /// Whether each pixel was cast (all true for a full scan).
    pub scanned: Vec<bool>,
}

impl RangeImage {
    /// Rows.
    pub fn height(&self) -> usize {
        self.config.height
    }

    /// Columns.
    pub fn width(&self) -> usize {
        self.config.width
    }

    /// The scanner origin in the world frame (m).
    pub fn origin_m(&self) -> [f64; 3] {
        sensor_origin_m(&self.config, &self.robot_pose)
    }

    /// Unit ray directions in the world frame, row-major `height * width`.
    pub fn directions_world(&self) -> Vec<[f64; 3]> {
        let (sin_yaw, cos_yaw) = self.robot_pose.yaw.sin_cos();
        let rows = (0..self.height()).map(|r| self.config.row_pitch_rad(r).sin_cos());
        let cols: Vec<_> = (0..self.width()).map(|c| self.config.col_yaw_rad(c).sin_cos()).collect();
        let mut out = Vec::with_capacity(self.height() * self.width());
        for (sp, cp) in rows {
            for &(sy, cy) in &cols {
                let (lx, ly) = (cp * cy, cp * sy);
                out.push([cos_yaw * lx - sin_yaw * ly, sin_yaw * lx + cos_yaw * ly, sp]);
            }
        }
        out
    }

    /// Whether every pixel was cast.
    pub fn is_full(&self) -> bool {
        self.scanned.iter().all(|&s| s)
    }
}

/// The scanner origin for a robot pose (m, world frame).
pub(crate) fn sensor_origin_m(config: &ScannerConfig, pose: &RobotPose) -> [f64; 3] {
    let (s, c) = pose.yaw.sin_cos();
    [pose.x + c * config.mount_forward_m, pose.y + s * config.mount_forward_m, config.mount_height_m]
}
