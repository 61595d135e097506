use crate::error::{finite, CoreError};

/// A planar robot pose in the world frame: position (m) and heading about z (rad).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotPose {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Heading (rad); 0 faces +x.
    pub yaw: f64,
}

impl RobotPose {
    /// A pose; [`RobotPose::validate`] checks it.
    pub fn new(x: f64, y: f64, yaw: f64) -> Self {
        RobotPose { x, y, yaw }
    }

    /// Rejects NaN or infinite components.
    pub fn validate(&self) -> Result<(), CoreError> {
        finite("robot_pose.x", self.x)?;
        finite("robot_pose.y", self.y)?;
        finite("robot_pose.yaw", self.yaw)?;
        Ok(())
    }
}
