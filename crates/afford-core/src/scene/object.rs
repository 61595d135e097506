use parry3d_f64::math::{Pose, Rotation, Vector};
use std::f64::consts::{FRAC_PI_2, PI};

use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, SharedShape};

use serde::Serialize;

use super::{Appearance, Shape, Texture, DEFAULT_COLOR};
use crate::error::{finite, positive_at_most, CoreError};

/// Largest accepted object extent (m). Larger values are almost surely unit mistakes.
pub const MAX_SIZE_M: f64 = 100.0;
/// Largest accepted |x| or |y| of an object centre (m).
pub const MAX_COORDINATE_M: f64 = 10_000.0;
/// Largest accepted |z| of an object's base (m).
pub const MAX_BASE_HEIGHT_M: f64 = 1_000.0;

/// One primitive (or a compound of them) whose base rests at height `z` (0: the ground; a table
/// top: its height) at `(x, y)`, with heading `yaw` (rad), an appearance and whether physics may
/// move it. As a compound's part it is placed in the compound's frame and may be tilted.
///
/// Serialises as one scene-file object record (the optional fields only when not default).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(into = "ObjectRecord")]
pub struct SceneObject {
    /// Its shape and size.
    pub shape: Shape,
    /// Centre x in the world frame (m).
    pub x: f64,
    /// Centre y in the world frame (m).
    pub y: f64,
    /// Heading about z (rad); for a lying cylinder, the direction of its axis.
    pub yaw: f64,
    /// Tilt about the (yawed) y axis, positive nose down (rad); compound parts only.
    pub pitch: f64,
    /// Tilt about the (yawed, pitched) x axis (rad); compound parts only.
    pub roll: f64,
    /// Height its base rests at (m): 0 on the ground, a support's top height on a support.
    pub z: f64,
    /// Never moves in physics (seed 001's object fixed to the table; static scenery).
    pub fixed: bool,
    /// Colour and texture (what a camera sees; the scanner ignores it).
    pub appearance: Appearance,
}

impl SceneObject {
    /// An object; call [`SceneObject::validate`] (or build a [`super::Scene`]) to check it.
    /// It rests on the ground, is free to move and is the default grey.
    pub fn new(shape: Shape, x: f64, y: f64, yaw: f64) -> Self {
        SceneObject { shape, x, y, yaw, pitch: 0.0, roll: 0.0, z: 0.0, fixed: false, appearance: Appearance::default() }
    }

    /// The same object tilted by `pitch_rad` and `roll_rad` after its yaw (as a compound's part:
    /// a mug's handle standing sideways).
    #[must_use]
    pub fn tilted(mut self, pitch_rad: f64, roll_rad: f64) -> Self {
        self.pitch = pitch_rad;
        self.roll = roll_rad;
        self
    }

    /// Whether it is tilted (non-zero pitch or roll).
    pub fn is_tilted(&self) -> bool {
        self.pitch != 0.0 || self.roll != 0.0
    }

    /// The same object with its base at height `z_m` (m).
    #[must_use]
    pub fn at_height(mut self, z_m: f64) -> Self {
        self.z = z_m;
        self
    }

    /// The same object, fixed (`true`) or free.
    #[must_use]
    pub fn with_fixed(mut self, fixed: bool) -> Self {
        self.fixed = fixed;
        self
    }

    /// The same object with `appearance`.
    #[must_use]
    pub fn with_appearance(mut self, appearance: Appearance) -> Self {
        self.appearance = appearance;
        self
    }

    /// Checks sizes, position and heading; `name` prefixes parameter names in errors.
    pub fn validate(&self, name: &str) -> Result<(), CoreError> {
        match self.shape {
            Shape::Compound { ref parts } => {
                if parts.is_empty() {
                    return Err(CoreError::invalid(format!("{name}parts"), "[]", "a compound needs at least one part"));
                }
                for (j, part) in parts.iter().enumerate() {
                    let at = format!("{name}parts[{j}].");
                    if matches!(part.shape, Shape::Compound { .. }) {
                        return Err(CoreError::invalid(
                            format!("{at}kind"),
                            "compound",
                            "a compound's parts are single shapes (add the inner parts directly)",
                        ));
                    }
                    if part.fixed {
                        return Err(CoreError::invalid(
                            format!("{at}fixed"),
                            true,
                            "parts move with their compound: set fixed on the compound",
                        ));
                    }
                    part.validate(&at)?;
                }
                if self.appearance != Appearance::default() {
                    return Err(CoreError::invalid(
                        format!("{name}color"),
                        format!("{:?}", self.appearance.color),
                        "a compound has no appearance of its own: give each part its colour and texture",
                    ));
                }
            }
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
            Shape::Ellipsoid { semi_axes } => {
                for (axis, v) in ["a", "b", "c"].iter().zip(semi_axes) {
                    positive_at_most(&format!("{name}semi_axes.{axis}"), v, MAX_SIZE_M)?;
                }
            }
            Shape::Capsule { radius, length, .. } => {
                positive_at_most(&format!("{name}radius"), radius, MAX_SIZE_M)?;
                positive_at_most(&format!("{name}length"), length, MAX_SIZE_M)?;
                if length < 2.0 * radius {
                    return Err(CoreError::invalid(
                        format!("{name}length"),
                        length,
                        format!("a capsule's length (tip to tip) must be at least 2 * radius = {}", 2.0 * radius),
                    ));
                }
            }
            Shape::HollowCylinder { outer_radius, height, wall_thickness, bottom_thickness } => {
                positive_at_most(&format!("{name}outer_radius"), outer_radius, MAX_SIZE_M)?;
                positive_at_most(&format!("{name}height"), height, MAX_SIZE_M)?;
                finite(&format!("{name}wall_thickness"), wall_thickness)?;
                if !(wall_thickness > 0.0 && wall_thickness < outer_radius) {
                    return Err(CoreError::invalid(
                        format!("{name}wall_thickness"),
                        wall_thickness,
                        format!("must be in (0, outer_radius = {outer_radius})"),
                    ));
                }
                finite(&format!("{name}bottom_thickness"), bottom_thickness)?;
                if !(bottom_thickness > 0.0 && bottom_thickness < height) {
                    return Err(CoreError::invalid(
                        format!("{name}bottom_thickness"),
                        bottom_thickness,
                        format!("must be in (0, height = {height})"),
                    ));
                }
            }
            Shape::Frustum { bottom_radius, top_radius, height } => {
                for (field, v) in [("bottom_radius", bottom_radius), ("top_radius", top_radius)] {
                    finite(&format!("{name}{field}"), v)?;
                    if !(0.0..=MAX_SIZE_M).contains(&v) {
                        return Err(CoreError::invalid(
                            format!("{name}{field}"),
                            v,
                            format!("must be in [0, {MAX_SIZE_M}]"),
                        ));
                    }
                }
                if bottom_radius == 0.0 && top_radius == 0.0 {
                    return Err(CoreError::invalid(
                        format!("{name}top_radius"),
                        top_radius,
                        "the bottom and top radii cannot both be 0",
                    ));
                }
                positive_at_most(&format!("{name}height"), height, MAX_SIZE_M)?;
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
        finite(&format!("{name}pitch"), self.pitch)?;
        finite(&format!("{name}roll"), self.roll)?;
        finite(&format!("{name}z"), self.z)?;
        if self.z.abs() > MAX_BASE_HEIGHT_M {
            return Err(CoreError::invalid(
                format!("{name}z"),
                self.z,
                format!("must be within +-{MAX_BASE_HEIGHT_M} m"),
            ));
        }
        self.appearance.validate(name)?;
        Ok(())
    }

    /// World position of the shape's centre (m): its base height plus its rest height.
    pub fn center_m(&self) -> [f64; 3] {
        [self.x, self.y, self.z + self.shape.rest_height_m()]
    }

    /// The pose of the parry shape from [`SceneObject::parry_shape`] in the world frame.
    pub fn parry_pose(&self) -> Pose {
        let [x, y, z] = self.center_m();
        let rotation = match self.shape {
            // parry's cylinders and capsules run along their local y axis.
            Shape::Cylinder { lying: false, .. } | Shape::Capsule { lying: false, .. } => {
                Rotation::from_rotation_z(self.yaw) * Rotation::from_rotation_x(FRAC_PI_2)
            }
            Shape::Cylinder { lying: true, .. } | Shape::Capsule { lying: true, .. } => {
                Rotation::from_rotation_z(self.yaw - FRAC_PI_2)
            }
            // The others (and the pieces of the hollow cylinder, frustum and compound) are
            // built in the object's own frame, axis along z.
            _ => Rotation::from_rotation_z(self.yaw),
        };
        let tilt = self.tilt_rotation();
        let rotation = match tilt {
            // Untilted objects keep their rotation bit for bit.
            None => rotation,
            Some(t) => {
                let base = Rotation::from_rotation_z(self.yaw).inverse() * rotation;
                Rotation::from_rotation_z(self.yaw) * t * base
            }
        };
        Pose::from_parts(Vector::new(x, y, z), rotation)
    }

    /// `Ry(pitch) Rx(roll)` when tilted.
    fn tilt_rotation(&self) -> Option<Rotation> {
        self.is_tilted().then(|| Rotation::from_rotation_y(self.pitch) * Rotation::from_rotation_x(self.roll))
    }

    /// The object as a parry shape, centred at the origin of its local frame (placed by
    /// [`SceneObject::parry_pose`]). Exact for box, sphere, cylinder and capsule; the ellipsoid
    /// and frustum are convex hulls of points on their surfaces and the hollow cylinder a
    /// compound of such hulls (wall segments) and a disc (its bottom), all inscribed: for
    /// overlap checks and collisions, where a fraction of a millimetre does not matter.
    pub fn parry_shape(&self) -> SharedShape {
        match local_pieces(&self.shape) {
            Piece::One(shape) => shape,
            Piece::Many(pieces) => SharedShape::compound(pieces),
        }
    }

    /// The object as convex parry pieces posed in the world (the same geometry as
    /// [`SceneObject::parry_shape`]).
    pub fn parry_pieces(&self) -> Vec<(Pose, SharedShape)> {
        let pose = self.parry_pose();
        self.parry_local_pieces().into_iter().map(|(p, s)| (pose * p, s)).collect()
    }

    /// The convex parry pieces in the frame of [`SceneObject::parry_pose`] (what a physics
    /// engine attaches to the object's body): parry's own shape for the classic primitives and
    /// the capsule, convex hulls (`ConvexPolyhedron`) and a cylinder for the others.
    pub fn parry_local_pieces(&self) -> Vec<(Pose, SharedShape)> {
        match local_pieces(&self.shape) {
            Piece::One(shape) => vec![(Pose::IDENTITY, shape)],
            Piece::Many(pieces) => pieces,
        }
    }
}

enum Piece {
    One(SharedShape),
    Many(Vec<(Pose, SharedShape)>),
}

/// Points around a circle of `radius` at height `z`, `n` of them.
fn ring(radius: f64, z: f64, n: usize) -> impl Iterator<Item = Vector> {
    (0..n).map(move |i| {
        let (s, c) = (2.0 * PI * i as f64 / n as f64).sin_cos();
        Vector::new(radius * c, radius * s, z)
    })
}

/// The convex hull of `points`, or a tiny ball when they are degenerate (never for valid shapes).
fn hull(points: &[Vector]) -> SharedShape {
    SharedShape::convex_hull(points).unwrap_or_else(|| SharedShape::new(Ball::new(1e-9)))
}

/// Segments of a hull approximation around a circle.
const HULL_SEGMENTS: usize = 32;

fn local_pieces(shape: &Shape) -> Piece {
    match *shape {
        Shape::Compound { ref parts } => Piece::Many(parts.iter().flat_map(SceneObject::parry_pieces).collect()),
        Shape::Box { size } => {
            Piece::One(SharedShape::new(Cuboid::new(Vector::new(0.5 * size[0], 0.5 * size[1], 0.5 * size[2]))))
        }
        Shape::Sphere { radius } => Piece::One(SharedShape::new(Ball::new(radius))),
        Shape::Cylinder { radius, length, .. } => Piece::One(SharedShape::new(Cylinder::new(0.5 * length, radius))),
        Shape::Capsule { radius, length, .. } => {
            Piece::One(SharedShape::new(Capsule::new_y((0.5 * length - radius).max(0.0), radius)))
        }
        Shape::Ellipsoid { semi_axes: [a, b, c] } => {
            let mut points = vec![Vector::new(0.0, 0.0, c), Vector::new(0.0, 0.0, -c)];
            for k in 1..HULL_SEGMENTS / 2 {
                let (s, z) = (PI * k as f64 / (HULL_SEGMENTS / 2) as f64).sin_cos();
                points.extend(ring(1.0, z * c, HULL_SEGMENTS).map(|p| Vector::new(p.x * s * a, p.y * s * b, p.z)));
            }
            Piece::One(hull(&points))
        }
        Shape::Frustum { bottom_radius, top_radius, height } => {
            let points: Vec<_> = ring(bottom_radius, -0.5 * height, HULL_SEGMENTS)
                .chain(ring(top_radius, 0.5 * height, HULL_SEGMENTS))
                .collect();
            Piece::One(hull(&points))
        }
        Shape::HollowCylinder { outer_radius, height, wall_thickness, bottom_thickness } => {
            let h = 0.5 * height;
            let inner = outer_radius - wall_thickness;
            let mut pieces: Vec<(Pose, SharedShape)> = (0..HULL_SEGMENTS)
                .map(|i| {
                    let angles = [i, i + 1].map(|k| 2.0 * PI * k as f64 / HULL_SEGMENTS as f64);
                    let mut points = Vec::with_capacity(8);
                    for angle in angles {
                        let (s, c) = angle.sin_cos();
                        for r in [outer_radius, inner] {
                            for z in [-h, h] {
                                points.push(Vector::new(r * c, r * s, z));
                            }
                        }
                    }
                    (Pose::IDENTITY, hull(&points))
                })
                .collect();
            let bottom = Pose::from_parts(
                Vector::new(0.0, 0.0, -h + 0.5 * bottom_thickness),
                Rotation::from_rotation_x(FRAC_PI_2),
            );
            pieces.push((bottom, SharedShape::new(Cylinder::new(0.5 * bottom_thickness, outer_radius))));
            Piece::Many(pieces)
        }
    }
}

/// The scene-file spelling of one object or part.
#[derive(Serialize)]
struct ObjectRecord {
    #[serde(flatten)]
    shape: Shape,
    x: f64,
    y: f64,
    #[serde(skip_serializing_if = "is_zero")]
    z: f64,
    #[serde(skip_serializing_if = "is_zero")]
    yaw: f64,
    #[serde(skip_serializing_if = "is_zero")]
    pitch: f64,
    #[serde(skip_serializing_if = "is_zero")]
    roll: f64,
    #[serde(skip_serializing_if = "is_false")]
    fixed: bool,
    #[serde(skip_serializing_if = "is_default_color")]
    color: [f64; 3],
    #[serde(skip_serializing_if = "is_uniform")]
    texture: Texture,
    #[serde(skip_serializing_if = "is_zero_seed")]
    seed: u64,
}

impl From<SceneObject> for ObjectRecord {
    fn from(o: SceneObject) -> Self {
        ObjectRecord {
            shape: o.shape,
            x: o.x,
            y: o.y,
            z: o.z,
            yaw: o.yaw,
            pitch: o.pitch,
            roll: o.roll,
            fixed: o.fixed,
            color: o.appearance.color,
            texture: o.appearance.texture,
            seed: o.appearance.seed,
        }
    }
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_false(v: &bool) -> bool {
    !*v
}

fn is_default_color(c: &[f64; 3]) -> bool {
    *c == DEFAULT_COLOR
}

fn is_uniform(t: &Texture) -> bool {
    *t == Texture::Uniform
}

fn is_zero_seed(s: &u64) -> bool {
    *s == 0
}
