use serde::{Deserialize, Serialize};

/// The shape of a scene object; sizes are full extents in metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Shape {
    /// A rectangular box with full extents `size = [lx, ly, lz]` along its local axes.
    Box {
        /// Full extents (m).
        size: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder, upright (axis z) or lying on its side (axis horizontal along the yaw).
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along the axis (m).
        length: f64,
        /// Lying on its side instead of standing upright.
        #[serde(default)]
        lying: bool,
    },
}

impl Shape {
    /// The lowercase kind name used in JSON and in Python (`"box"`, `"sphere"`, `"cylinder"`).
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Box { .. } => "box",
            Shape::Sphere { .. } => "sphere",
            Shape::Cylinder { .. } => "cylinder",
        }
    }

    /// Height of the shape's centre above the ground when it rests there (m).
    pub fn rest_height_m(&self) -> f64 {
        match *self {
            Shape::Box { size } => 0.5 * size[2],
            Shape::Sphere { radius } => radius,
            Shape::Cylinder { radius, length, lying } => {
                if lying {
                    radius
                } else {
                    0.5 * length
                }
            }
        }
    }

    /// Radius of the smallest sphere about the centre that contains the shape (m).
    pub fn bounding_radius_m(&self) -> f64 {
        match *self {
            Shape::Box { size } => 0.5 * (size[0] * size[0] + size[1] * size[1] + size[2] * size[2]).sqrt(),
            Shape::Sphere { radius } => radius,
            Shape::Cylinder { radius, length, .. } => (radius * radius + 0.25 * length * length).sqrt(),
        }
    }
}
