use serde::{Deserialize, Serialize};

/// The shape of a scene object; sizes are full extents in metres.
///
/// In JSON the `kind` is one of the object-kind names used everywhere else in afford (config
/// files, `--kinds`, results): `box`, `sphere`, `upright_cylinder`, `lying_cylinder`. Scene
/// files written before that spelling (`"kind": "cylinder"` with an optional `"lying": bool`)
/// still load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "ShapeRecord", into = "ShapeRecord")]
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
        lying: bool,
    },
}

/// The JSON spelling of a [`Shape`]: one `kind` per object kind, plus the older
/// `cylinder` + `lying` form, read only.
#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum ShapeRecord {
    Box {
        size: [f64; 3],
    },
    Sphere {
        radius: f64,
    },
    UprightCylinder {
        radius: f64,
        length: f64,
    },
    LyingCylinder {
        radius: f64,
        length: f64,
    },
    #[serde(skip_serializing)]
    Cylinder {
        radius: f64,
        length: f64,
        #[serde(default)]
        lying: bool,
    },
}

impl From<ShapeRecord> for Shape {
    fn from(record: ShapeRecord) -> Self {
        match record {
            ShapeRecord::Box { size } => Shape::Box { size },
            ShapeRecord::Sphere { radius } => Shape::Sphere { radius },
            ShapeRecord::UprightCylinder { radius, length } => Shape::Cylinder { radius, length, lying: false },
            ShapeRecord::LyingCylinder { radius, length } => Shape::Cylinder { radius, length, lying: true },
            ShapeRecord::Cylinder { radius, length, lying } => Shape::Cylinder { radius, length, lying },
        }
    }
}

impl From<Shape> for ShapeRecord {
    fn from(shape: Shape) -> Self {
        match shape {
            Shape::Box { size } => ShapeRecord::Box { size },
            Shape::Sphere { radius } => ShapeRecord::Sphere { radius },
            Shape::Cylinder { radius, length, lying: false } => ShapeRecord::UprightCylinder { radius, length },
            Shape::Cylinder { radius, length, lying: true } => ShapeRecord::LyingCylinder { radius, length },
        }
    }
}

impl Shape {
    /// The object-kind name used in JSON, config files and Python (`"box"`, `"sphere"`,
    /// `"upright_cylinder"`, `"lying_cylinder"`).
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Box { .. } => "box",
            Shape::Sphere { .. } => "sphere",
            Shape::Cylinder { lying: false, .. } => "upright_cylinder",
            Shape::Cylinder { lying: true, .. } => "lying_cylinder",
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

#[cfg(test)]
mod tests {
    use super::Shape;

    #[test]
    fn cylinders_are_spelled_by_kind_and_the_old_form_still_reads() {
        let lying = Shape::Cylinder { radius: 0.1, length: 0.5, lying: true };
        let upright = Shape::Cylinder { radius: 0.1, length: 0.5, lying: false };
        let json = serde_json::to_value(lying).expect("serialises");
        assert_eq!(json, serde_json::json!({"kind": "lying_cylinder", "radius": 0.1, "length": 0.5}));
        assert_eq!(serde_json::to_value(upright).expect("serialises")["kind"], "upright_cylinder");
        for (text, expected) in [
            (r#"{"kind": "lying_cylinder", "radius": 0.1, "length": 0.5}"#, lying),
            (r#"{"kind": "upright_cylinder", "radius": 0.1, "length": 0.5}"#, upright),
            (r#"{"kind": "cylinder", "radius": 0.1, "length": 0.5, "lying": true}"#, lying),
            (r#"{"kind": "cylinder", "radius": 0.1, "length": 0.5}"#, upright),
        ] {
            assert_eq!(serde_json::from_str::<Shape>(text).expect(text), expected, "{text}");
        }
        assert_eq!(lying.kind(), "lying_cylinder");
        assert_eq!(upright.kind(), "upright_cylinder");
    }
}
