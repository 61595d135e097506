use serde::{Deserialize, Serialize};

use super::SceneObject;

/// The shape of a scene object; sizes are full extents in metres (radii and semi-axes aside).
///
/// In JSON the `kind` is one of the object-kind names used everywhere else in afford (config
/// files, `--kinds`, results): `box`, `sphere`, `upright_cylinder`, `lying_cylinder`, and since
/// schema 3 `ellipsoid`, `upright_capsule`, `lying_capsule`, `hollow_cylinder`, `frustum`. Scene
/// files written before that spelling (`"kind": "cylinder"` with an optional `"lying": bool`)
/// still load.
///
/// Every shape's centre is its local origin; shapes with an axis have it along local z when
/// upright (a lying cylinder or capsule has it horizontal along the yaw). Resting on its base,
/// a shape's centre is [`Shape::rest_height_m`] above the base height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// An ellipsoid (apples, balls, eggs) with semi-axes along its local x, y, z.
    Ellipsoid {
        /// Semi-axes `[a, b, c]` (m); it rests on its c pole.
        semi_axes: [f64; 3],
    },
    /// A capsule: a cylinder with hemispherical ends, upright or lying like a cylinder.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Full length tip to tip (m), at least `2 * radius`.
        length: f64,
        /// Lying on its side instead of standing upright.
        lying: bool,
    },
    /// An open-topped hollow cylinder standing upright (cups, bowls, cans seen from above).
    HollowCylinder {
        /// Outer radius (m).
        outer_radius: f64,
        /// Full height (m).
        height: f64,
        /// Wall thickness (m), in (0, outer_radius).
        wall_thickness: f64,
        /// Bottom thickness (m), in (0, height).
        bottom_thickness: f64,
    },
    /// A cone frustum standing upright; one radius may be 0 (a cone).
    Frustum {
        /// Radius at the base (m).
        bottom_radius: f64,
        /// Radius at the top (m).
        top_radius: f64,
        /// Height (m).
        height: f64,
    },
    /// Rigid parts with one identity (a mug: a hollow cylinder and a handle; a table: a top and
    /// four legs). Each part is a non-compound [`SceneObject`] placed in the compound's frame
    /// (origin at the compound's `(x, y, z)`, turned by its yaw): its `x, y, z` and `yaw` are
    /// relative to that frame, and it may also be tilted (`pitch`, `roll`). Parts may overlap
    /// each other; `fixed` is the compound's, never a part's.
    Compound {
        /// The parts, at least one.
        parts: Vec<SceneObject>,
    },
}

/// The JSON spelling of a [`Shape`]: one `kind` per object kind, plus the older
/// `cylinder` + `lying` form, read only.
#[derive(Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
enum ShapeRecord {
    // Written through the scene file's writer (json.rs), read only by its walk.
    #[serde(skip_deserializing)]
    Compound {
        parts: Vec<SceneObject>,
    },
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
    Ellipsoid {
        semi_axes: [f64; 3],
    },
    UprightCapsule {
        radius: f64,
        length: f64,
    },
    LyingCapsule {
        radius: f64,
        length: f64,
    },
    HollowCylinder {
        outer_radius: f64,
        height: f64,
        wall_thickness: f64,
        bottom_thickness: f64,
    },
    Frustum {
        bottom_radius: f64,
        top_radius: f64,
        height: f64,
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
            ShapeRecord::Ellipsoid { semi_axes } => Shape::Ellipsoid { semi_axes },
            ShapeRecord::UprightCapsule { radius, length } => Shape::Capsule { radius, length, lying: false },
            ShapeRecord::LyingCapsule { radius, length } => Shape::Capsule { radius, length, lying: true },
            ShapeRecord::HollowCylinder { outer_radius, height, wall_thickness, bottom_thickness } => {
                Shape::HollowCylinder { outer_radius, height, wall_thickness, bottom_thickness }
            }
            ShapeRecord::Frustum { bottom_radius, top_radius, height } => {
                Shape::Frustum { bottom_radius, top_radius, height }
            }
            ShapeRecord::Compound { parts } => Shape::Compound { parts },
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
            Shape::Ellipsoid { semi_axes } => ShapeRecord::Ellipsoid { semi_axes },
            Shape::Capsule { radius, length, lying: false } => ShapeRecord::UprightCapsule { radius, length },
            Shape::Capsule { radius, length, lying: true } => ShapeRecord::LyingCapsule { radius, length },
            Shape::HollowCylinder { outer_radius, height, wall_thickness, bottom_thickness } => {
                ShapeRecord::HollowCylinder { outer_radius, height, wall_thickness, bottom_thickness }
            }
            Shape::Frustum { bottom_radius, top_radius, height } => {
                ShapeRecord::Frustum { bottom_radius, top_radius, height }
            }
            Shape::Compound { parts } => ShapeRecord::Compound { parts },
        }
    }
}

impl Shape {
    /// The object-kind name used in JSON, config files and Python (`"box"`, `"sphere"`,
    /// `"upright_cylinder"`, `"lying_cylinder"`, `"ellipsoid"`, `"upright_capsule"`,
    /// `"lying_capsule"`, `"hollow_cylinder"`, `"frustum"`).
    pub fn kind(&self) -> &'static str {
        match self {
            Shape::Box { .. } => "box",
            Shape::Sphere { .. } => "sphere",
            Shape::Cylinder { lying: false, .. } => "upright_cylinder",
            Shape::Cylinder { lying: true, .. } => "lying_cylinder",
            Shape::Ellipsoid { .. } => "ellipsoid",
            Shape::Capsule { lying: false, .. } => "upright_capsule",
            Shape::Capsule { lying: true, .. } => "lying_capsule",
            Shape::HollowCylinder { .. } => "hollow_cylinder",
            Shape::Frustum { .. } => "frustum",
            Shape::Compound { .. } => "compound",
        }
    }

    /// Whether it is one of the four seed-000 primitives (box, sphere, cylinders), which the
    /// scanner's fast path and the seed-000 physics handle natively.
    pub fn is_classic(&self) -> bool {
        matches!(self, Shape::Box { .. } | Shape::Sphere { .. } | Shape::Cylinder { .. })
    }

    /// Height of the shape's centre above the ground when it rests there (m); 0 for a
    /// compound, whose origin is its base point.
    pub fn rest_height_m(&self) -> f64 {
        match *self {
            Shape::Box { size } => 0.5 * size[2],
            Shape::Sphere { radius } => radius,
            Shape::Cylinder { radius, length, lying } | Shape::Capsule { radius, length, lying } => {
                if lying {
                    radius
                } else {
                    0.5 * length
                }
            }
            Shape::Ellipsoid { semi_axes } => semi_axes[2],
            Shape::HollowCylinder { height, .. } | Shape::Frustum { height, .. } => 0.5 * height,
            Shape::Compound { .. } => 0.0,
        }
    }

    /// Radius of a sphere about the centre that contains the shape (m): the smallest for the
    /// single shapes, the parts' spheres' reach from the origin for a compound.
    pub fn bounding_radius_m(&self) -> f64 {
        match *self {
            Shape::Box { size } => 0.5 * (size[0] * size[0] + size[1] * size[1] + size[2] * size[2]).sqrt(),
            Shape::Sphere { radius } => radius,
            Shape::Cylinder { radius, length, .. } => (radius * radius + 0.25 * length * length).sqrt(),
            Shape::Ellipsoid { semi_axes: [a, b, c] } => a.max(b).max(c),
            Shape::Capsule { length, .. } => 0.5 * length,
            Shape::HollowCylinder { outer_radius, height, .. } => outer_radius.hypot(0.5 * height),
            Shape::Frustum { bottom_radius, top_radius, height } => bottom_radius.max(top_radius).hypot(0.5 * height),
            Shape::Compound { ref parts } => parts
                .iter()
                .map(|p| {
                    let [x, y, z] = p.center_m();
                    (x * x + y * y + z * z).sqrt() + p.shape.bounding_radius_m()
                })
                .fold(0.0, f64::max),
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
        let json = serde_json::to_value(&lying).expect("serialises");
        assert_eq!(json, serde_json::json!({"kind": "lying_cylinder", "radius": 0.1, "length": 0.5}));
        assert_eq!(serde_json::to_value(&upright).expect("serialises")["kind"], "upright_cylinder");
        for (text, expected) in [
            (r#"{"kind": "lying_cylinder", "radius": 0.1, "length": 0.5}"#, &lying),
            (r#"{"kind": "upright_cylinder", "radius": 0.1, "length": 0.5}"#, &upright),
            (r#"{"kind": "cylinder", "radius": 0.1, "length": 0.5, "lying": true}"#, &lying),
            (r#"{"kind": "cylinder", "radius": 0.1, "length": 0.5}"#, &upright),
        ] {
            assert_eq!(serde_json::from_str::<Shape>(text).expect(text), *expected, "{text}");
        }
        assert_eq!(lying.kind(), "lying_cylinder");
        assert_eq!(upright.kind(), "upright_cylinder");
    }
}
