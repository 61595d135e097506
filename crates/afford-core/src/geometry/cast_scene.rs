use crate::scanner::{rotate, rotate_inverse, rotation_zyx, Rotation3};
use crate::scene::{Appearance, Scene, SceneObject, Shape};

use super::primitive::{dot, Primitive};
use super::reference::reference_cast_local;

/// Where a ray first meets a part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// Distance along the (unit) ray direction (m); 0 when the origin is inside the part.
    pub t_m: f64,
    /// Unit surface normal in the world frame, facing the ray (`normal_world . dir <= 0`); for
    /// an origin inside a part, `-dir`.
    pub normal_world: [f64; 3],
    /// The hit point in the part's own frame (centred on the part, its axis along local z):
    /// what [`Appearance::albedo_rgb`] takes.
    pub point_local: [f64; 3],
    /// Index of the scene object the part belongs to (`Scene::objects()`).
    pub object: usize,
    /// Index of the part in [`CastScene::parts`].
    pub part: usize,
}

/// One primitive of a prepared scene, posed in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CastPart {
    /// Index of the scene object it belongs to.
    pub object: usize,
    /// Its index among that object's parts (0 for a single primitive).
    pub part_in_object: usize,
    /// The primitive in its local frame.
    pub primitive: Primitive,
    /// World position of the local origin (the primitive's centre) (m).
    pub center_m: [f64; 3],
    /// World-from-local rotation.
    pub rotation: Rotation3,
    /// Centre of a world bounding sphere (m): the part lies inside it.
    pub bound_center_m: [f64; 3],
    /// Radius of that bounding sphere (m).
    pub bound_radius_m: f64,
    /// Its colour and texture.
    pub appearance: Appearance,
}

/// Maps a lying shape's local frame (across, up, along its axis) onto the world: local z (the
/// axis) to x, local x to y, local y to z; yaw then turns it about z.
const LYING: Rotation3 = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
const IDENTITY: Rotation3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn compose(a: &Rotation3, b: &Rotation3) -> Rotation3 {
    crate::scanner::compose(a, b)
}

/// The primitive of a single shape and the rotation from its local frame to the shape's frame
/// (`None` for a compound).
fn primitive_of(shape: &Shape) -> Option<(Primitive, Rotation3)> {
    Some(match *shape {
        Shape::Compound { .. } => return None,
        Shape::Box { size } => (Primitive::Box { half_m: [0.5 * size[0], 0.5 * size[1], 0.5 * size[2]] }, IDENTITY),
        Shape::Sphere { radius } => (Primitive::Sphere { radius_m: radius }, IDENTITY),
        Shape::Cylinder { radius, length, lying } => (
            Primitive::Cylinder { radius_m: radius, half_length_m: 0.5 * length },
            if lying { LYING } else { IDENTITY },
        ),
        Shape::Capsule { radius, length, lying } => (
            Primitive::Capsule { radius_m: radius, half_segment_m: (0.5 * length - radius).max(0.0) },
            if lying { LYING } else { IDENTITY },
        ),
        Shape::Ellipsoid { semi_axes } => (Primitive::Ellipsoid { semi_axes_m: semi_axes }, IDENTITY),
        Shape::HollowCylinder { outer_radius, height, wall_thickness, bottom_thickness } => (
            Primitive::HollowCylinder {
                outer_radius_m: outer_radius,
                inner_radius_m: outer_radius - wall_thickness,
                half_height_m: 0.5 * height,
                floor_z_m: -0.5 * height + bottom_thickness,
            },
            IDENTITY,
        ),
        Shape::Frustum { bottom_radius, top_radius, height } => (
            Primitive::Frustum {
                bottom_radius_m: bottom_radius,
                top_radius_m: top_radius,
                half_height_m: 0.5 * height,
            },
            IDENTITY,
        ),
    })
}

impl CastPart {
    /// `shape_object` (a single shape) placed in a frame at `origin_m` turned by `frame`
    /// (the world for an object, its compound's frame for a part).
    fn placed(
        object: usize,
        part_in_object: usize,
        shape_object: &SceneObject,
        frame: &Rotation3,
        origin_m: [f64; 3],
    ) -> Option<Self> {
        let (primitive, base) = primitive_of(&shape_object.shape)?;
        let local = compose(&rotation_zyx(shape_object.yaw, shape_object.pitch, shape_object.roll), &base);
        let rotation = compose(frame, &local);
        let c = rotate(frame, shape_object.center_m());
        let center_m = [origin_m[0] + c[0], origin_m[1] + c[1], origin_m[2] + c[2]];
        Some(CastPart {
            object,
            part_in_object,
            primitive,
            center_m,
            rotation,
            bound_center_m: center_m,
            bound_radius_m: primitive.bounding_radius_m(),
            appearance: shape_object.appearance,
        })
    }

    /// `origin` and `dir` in the part's local frame.
    fn ray_in_local(&self, origin: [f64; 3], dir: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        let rel = [origin[0] - self.center_m[0], origin[1] - self.center_m[1], origin[2] - self.center_m[2]];
        (rotate_inverse(&self.rotation, rel), rotate_inverse(&self.rotation, dir))
    }

    /// Whether the ray can touch the bounding sphere (slightly inflated against rounding).
    fn may_hit(&self, origin: [f64; 3], dir: [f64; 3]) -> bool {
        let c = [
            self.bound_center_m[0] - origin[0],
            self.bound_center_m[1] - origin[1],
            self.bound_center_m[2] - origin[2],
        ];
        let r = self.bound_radius_m * (1.0 + 1e-9) + 1e-12;
        let (cc, b) = (dot(c, c), dot(c, dir));
        if cc <= r * r {
            return true;
        }
        b > 0.0 && cc - b * b <= r * r
    }

    fn hit(&self, part: usize, t_m: f64, normal_local: [f64; 3], o: [f64; 3], d: [f64; 3]) -> RayHit {
        RayHit {
            t_m,
            normal_world: rotate(&self.rotation, normal_local),
            point_local: super::primitive::at(o, d, t_m),
            object: self.object,
            part,
        }
    }
}

/// A scene prepared for ray casting: every primitive part posed in the world.
///
/// # Example
/// ```
/// use afford_core::geometry::CastScene;
/// use afford_core::prelude::*;
/// let scene = Scene::new(vec![SceneObject::new(Shape::Sphere { radius: 0.5 }, 3.0, 0.0, 0.0)])?;
/// let cast = CastScene::new(&scene);
/// let hit = cast.cast([0.0, 0.0, 0.5], [1.0, 0.0, 0.0]).expect("straight ahead");
/// assert!((hit.t_m - 2.5).abs() < 1e-12 && hit.object == 0);
/// # Ok::<(), afford_core::CoreError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CastScene {
    parts: Vec<CastPart>,
}

impl CastScene {
    /// Poses every primitive of `scene` (the scene is valid by construction).
    pub fn new(scene: &Scene) -> Self {
        let parts = scene.objects().iter().enumerate().flat_map(|(i, o)| object_parts(i, o)).collect();
        CastScene { parts }
    }

    /// Every primitive part, grouped by object in scene order.
    pub fn parts(&self) -> &[CastPart] {
        &self.parts
    }

    /// The first hit of the ray `origin + t dir` (world frame, `dir` a unit vector) on part
    /// `part` (an index into [`CastScene::parts`]), analytically. Panics if `part` is out of range.
    pub fn cast_part(&self, part: usize, origin: [f64; 3], dir: [f64; 3]) -> Option<RayHit> {
        let p = &self.parts[part];
        if !p.may_hit(origin, dir) {
            return None;
        }
        let (o, d) = p.ray_in_local(origin, dir);
        let (t, n) = p.primitive.cast_local(o, d)?;
        Some(p.hit(part, t, n, o, d))
    }

    /// [`CastScene::cast_part`] through parry (the reference path).
    pub fn cast_part_reference(&self, part: usize, origin: [f64; 3], dir: [f64; 3]) -> Option<RayHit> {
        let p = &self.parts[part];
        let (o, d) = p.ray_in_local(origin, dir);
        let (t, n) = reference_cast_local(&p.primitive, o, d)?;
        Some(p.hit(part, t, n, o, d))
    }

    /// The nearest hit over all parts (ties go to the lower part index), analytically.
    pub fn cast(&self, origin: [f64; 3], dir: [f64; 3]) -> Option<RayHit> {
        nearest((0..self.parts.len()).filter_map(|i| self.cast_part(i, origin, dir)))
    }

    /// [`CastScene::cast`] through parry (the reference path).
    pub fn cast_reference(&self, origin: [f64; 3], dir: [f64; 3]) -> Option<RayHit> {
        nearest((0..self.parts.len()).filter_map(|i| self.cast_part_reference(i, origin, dir)))
    }
}

/// The parts of scene object `index`, posed in the world.
pub(crate) fn object_parts(index: usize, object: &SceneObject) -> Vec<CastPart> {
    match object.shape {
        Shape::Compound { ref parts } => {
            let frame = rotation_zyx(object.yaw, 0.0, 0.0);
            let origin = [object.x, object.y, object.z];
            parts.iter().enumerate().filter_map(|(j, p)| CastPart::placed(index, j, p, &frame, origin)).collect()
        }
        _ => CastPart::placed(index, 0, object, &IDENTITY, [0.0; 3]).into_iter().collect(),
    }
}

fn nearest(hits: impl Iterator<Item = RayHit>) -> Option<RayHit> {
    hits.fold(None, |best: Option<RayHit>, h| match best {
        Some(b) if b.t_m <= h.t_m => Some(b),
        _ => Some(h),
    })
}

/// Distance along `dir` (unit) from `origin` to the ground plane z = 0, seen from above: `None`
/// when the ray does not go down to it (or starts below it).
pub fn ground_t(origin: [f64; 3], dir: [f64; 3]) -> Option<f64> {
    if origin[2] < 0.0 {
        return None;
    }
    (dir[2] < 0.0).then(|| origin[2] / -dir[2])
}
