use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::shape::{Ball, Cuboid, Cylinder, SharedShape};

use super::Shape;
use crate::error::{finite, positive_at_most, CoreError};

/// Largest accepted object extent (m). Larger values are almost surely unit mistakes.
pub const MAX_SIZE_M: f64 = 100.0;
/// Largest accepted |x| or |y| of an object centre (m).
pub const MAX_COORDINATE_M: f64 = 10_000.0;

/// One primitive resting on the ground at `(x, y)` with heading `yaw` (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneObject {
    /// Its shape and size.
    pub shape: Shape,
    /// Centre x in the world frame (m).
    pub x: f64,
    /// Centre y in the world frame (m).
    pub y: f64,
    /// Heading about z (rad); for a lying cylinder, the direction of its axis.
    pub yaw: f64,
}

impl SceneObject {
    /// An object; call [`SceneObject::validate`] (or build a [`super::Scene`]) to check it.
    pub fn new(shape: Shape, x: f64, y: f64, yaw: f64) -> Self {
        SceneObject { shape, x, y, yaw }
    }

    /// Checks sizes, position and heading; `name` prefixes parameter names in errors.
    pub fn validate(&self, name: &str) -> Result<(), CoreError> {
        match self.shape {
            Shape::Box { size } => {
                for (axis, v) in ["lx", "ly", "lz"].iter().zip(size) {
                    positive_at_most(&format!("{name}size.{axis}"), v, MAX_SIZE_M)?;
                }
            }
            Shape::Sphere { radius } => {
                positive_at_most(&format!("{name}radius"), radius, MAX_SIZE_M)?;
            }
            Shape::Cylinder { radius, length, .. } => {
                positive_at_most(&format!("{name}radius"), radius, MAX_SIZE_M)?;
                positive_at_most(&format!("{name}length"), length, MAX_SIZE_M)?;
            }
        }
        for (axis, v) in [("x", self.x), ("y", self.y)] {
            finite(&format!("{name}{axis}"), v)?;
            if v.abs() > MAX_COORDINATE_M {
                return Err(CoreError::invalid(
                    format!("{name}{axis}"),
                    v,
                    format!("must be within +-{MAX_COORDINATE_M} m"),
                ));
            }
        }
        finite(&format!("{name}yaw"), self.yaw)?;
        Ok(())
    }

    /// World position of the shape's centre (m).
    pub fn center_m(&self) -> [f64; 3] {
        [self.x, self.y, self.shape.rest_height_m()]
    }

    /// The pose of the parry shape from [`SceneObject::parry_shape`] in the world frame.
    pub fn parry_pose(&self) -> Pose {
        let [x, y, z] = self.center_m();
        let rotation = match self.shape {
            Shape::Box { .. } | Shape::Sphere { .. } => Rotation::from_rotation_z(self.yaw),
            // parry's cylinders run along their local y axis.
            Shape::Cylinder { lying: false, .. } => {
                Rotation::from_rotation_z(self.yaw) * Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2)
            }
            Shape::Cylinder { lying: true, .. } => Rotation::from_rotation_z(self.yaw - std::f64::consts::FRAC_PI_2),
        };
        Pose::from_parts(Vector::new(x, y, z), rotation)
    }

    /// The object as a parry shape, centred at the origin of its local frame.
    pub fn parry_shape(&self) -> SharedShape {
        match self.shape {
            Shape::Box { size } => {
                SharedShape::new(Cuboid::new(Vector::new(0.5 * size[0], 0.5 * size[1], 0.5 * size[2])))
            }
            Shape::Sphere { radius } => SharedShape::new(Ball::new(radius)),
            Shape::Cylinder { radius, length, .. } => SharedShape::new(Cylinder::new(0.5 * length, radius)),
        }
    }
}
