//! The reference path: each primitive's ray cast through parry (solid casts), in the part's
//! local frame. parry's cylinders, cones and capsules run along their local y axis; the local
//! frame here has the axis along z, so rays are carried over by exact permutations.
//!
//! - box, sphere, cylinder, capsule: parry's own shape, one solid cast;
//! - ellipsoid: the ray moved into unit-sphere space (divided by the semi-axes, which keeps the
//!   line parameter) and cast against a unit parry `Ball`; the normal is mapped back;
//! - hollow cylinder: the spans of parry's outer cylinder and of the cavity (a parry cylinder
//!   from the floor to above the rim) along the line, then the same interval difference as the
//!   fast path (`hollow_entry`); a span comes from a forward cast from far before the origin and
//!   a backward cast from far beyond it;
//! - cylinders and cones are cast by parry's GJK, whose normals are only good to about 1e-4:
//!   the normal is re-derived from parry's closed-form point projection (`refined_cast`);
//! - frustum: the span of a parry `Cone` (the frustum extended to its apex) intersected with the
//!   span of a parry cylinder of the frustum's height and larger radius; a parry cylinder when
//!   both radii are equal.

use parry3d_f64::math::Vector;
use parry3d_f64::query::Ray;
use parry3d_f64::shape::{Ball, Capsule, Cone, Cuboid, Cylinder, Shape};

use super::primitive::{at, hollow_entry, inside_normal, norm, normalized, Primitive, Span};

/// Longest ray parry is asked to follow (m): far past any scene.
const MAX_TOI_M: f64 = 1.0e7;

fn to_parry_y_axis(v: [f64; 3]) -> Vector {
    Vector::new(v[0], v[2], -v[1])
}

fn from_parry_y_axis(v: Vector) -> [f64; 3] {
    [v.x, -v.z, v.y]
}

/// How a local frame maps onto a parry shape's frame.
#[derive(Clone, Copy)]
enum Frame {
    /// Local z is parry's +y.
    YUp,
    /// Local z is parry's -y: `(x, y, z) -> (x, -z, y)`.
    YDown,
}

impl Frame {
    fn to_parry(self, v: [f64; 3]) -> Vector {
        match self {
            Frame::YUp => to_parry_y_axis(v),
            Frame::YDown => Vector::new(v[0], -v[2], v[1]),
        }
    }

    fn vector_from_parry(self, v: Vector) -> [f64; 3] {
        match self {
            Frame::YUp => from_parry_y_axis(v),
            Frame::YDown => [v.x, v.z, -v.y],
        }
    }
}

/// A parry shape centred at `(0, 0, center_z)` of the local frame, its axes mapped by `frame`.
struct Placed<'a> {
    shape: &'a dyn Shape,
    frame: Frame,
    center_z: f64,
    /// Radius of a sphere about its centre that holds it (m).
    reach_m: f64,
}

impl Placed<'_> {
    /// One solid cast from `o` along `d` (local frame).
    fn cast(&self, o: [f64; 3], d: [f64; 3]) -> Option<(f64, [f64; 3])> {
        let o = [o[0], o[1], o[2] - self.center_z];
        let ray = Ray::new(self.frame.to_parry(o), self.frame.to_parry(d));
        let (toi, normal) = refined_cast(self.shape, &ray)?;
        Some((toi, self.frame.vector_from_parry(normal)))
    }

    /// The span of the whole line `o + t d` inside the shape: a cast from far before `o`
    /// forwards and one from far beyond it backwards.
    fn span(&self, o: [f64; 3], d: [f64; 3]) -> Option<Span> {
        let far = norm([o[0], o[1], o[2] - self.center_z]) + 2.0 * self.reach_m + 1.0;
        let (toi0, n0) = self.cast(at(o, d, -far), d)?;
        let (toi1, n1) = self.cast(at(o, d, far), [-d[0], -d[1], -d[2]])?;
        Some(Span { t0: toi0 - far, n0, t1: far - toi1, n1 })
    }
}

/// How far outside the surface (m) [`refined_cast`] steps back before projecting.
const REFINE_STEP_M: f64 = 1e-5;

/// A parry solid cast refined by parry's exact point projection.
///
/// parry casts rays on cylinders and cones with GJK, whose hit points and normals are good to
/// about 1e-7 m and 1e-4; its point projections onto them are closed-form. From the GJK hit,
/// a few Newton steps: step just outside the surface along the current normal, project that
/// point (the exact normal at a surface point), and move along the ray to that point's tangent
/// plane. Shapes with exact casts (ball, cuboid, capsule) pass through unchanged in effect.
fn refined_cast(shape: &dyn Shape, ray: &Ray) -> Option<(f64, Vector)> {
    let hit = shape.cast_local_ray_and_get_normal(ray, MAX_TOI_M, true)?;
    let (mut toi, mut normal) = (hit.time_of_impact, hit.normal);
    if toi == 0.0 {
        return Some((0.0, normal));
    }
    for _ in 0..REFINE_STEPS {
        let point = ray.point_at(toi);
        let outside = point + normal * REFINE_STEP_M;
        let projection = shape.project_local_point(outside, true);
        let n = (outside - projection.point).normalize_or_zero();
        let facing = n.dot(ray.dir);
        // A projection that does not separate (a corner) or a grazing ray: keep what we have.
        if n == Vector::ZERO || facing >= -1e-3 {
            break;
        }
        normal = n;
        toi += (projection.point - point).dot(n) / facing;
    }
    Some((toi, normal))
}

/// Newton steps of [`refined_cast`]: each squares the error.
const REFINE_STEPS: usize = 3;

/// A solid parry cast of `shape` (in parry's frame) from `o` along `d` (in the local frame).
fn solid_cast(shape: &dyn Shape, o: [f64; 3], d: [f64; 3], y_axis: bool) -> Option<(f64, [f64; 3])> {
    let (po, pd) = if y_axis {
        (to_parry_y_axis(o), to_parry_y_axis(d))
    } else {
        (Vector::new(o[0], o[1], o[2]), Vector::new(d[0], d[1], d[2]))
    };
    let (toi, normal) = refined_cast(shape, &Ray::new(po, pd))?;
    if toi == 0.0 {
        return Some((0.0, inside_normal(d)));
    }
    let n = if y_axis { from_parry_y_axis(normal) } else { [normal.x, normal.y, normal.z] };
    Some((toi, n))
}

/// [`Primitive::cast_local`] through parry.
pub(crate) fn reference_cast_local(primitive: &Primitive, o: [f64; 3], d: [f64; 3]) -> Option<(f64, [f64; 3])> {
    match *primitive {
        Primitive::Box { half_m } => {
            solid_cast(&Cuboid::new(Vector::new(half_m[0], half_m[1], half_m[2])), o, d, false)
        }
        Primitive::Sphere { radius_m } => solid_cast(&Ball::new(radius_m), o, d, false),
        Primitive::Cylinder { radius_m, half_length_m } => {
            solid_cast(&Cylinder::new(half_length_m, radius_m), o, d, true)
        }
        Primitive::Capsule { radius_m, half_segment_m } => {
            solid_cast(&Capsule::new_y(half_segment_m, radius_m), o, d, true)
        }
        Primitive::Ellipsoid { semi_axes_m: a } => {
            let (os, ds) = ([o[0] / a[0], o[1] / a[1], o[2] / a[2]], [d[0] / a[0], d[1] / a[1], d[2] / a[2]]);
            let (t, n) = solid_cast(&Ball::new(1.0), os, ds, false)?;
            if t == 0.0 {
                return Some((0.0, inside_normal(d)));
            }
            // The sphere's normal n_s is p_s = p / a; the ellipsoid's gradient is p / a^2 = n_s / a.
            Some((t, normalized([n[0] / a[0], n[1] / a[1], n[2] / a[2]])))
        }
        Primitive::HollowCylinder { outer_radius_m, inner_radius_m, half_height_m, floor_z_m } => {
            let outer_shape = Cylinder::new(half_height_m, outer_radius_m);
            let outer = Placed {
                shape: &outer_shape,
                frame: Frame::YUp,
                center_z: 0.0,
                reach_m: outer_radius_m.hypot(half_height_m),
            };
            // The cavity, closed well above the rim (only its part inside the outer cylinder matters).
            let top = 2.0 * half_height_m + 1.0;
            let cavity_half = 0.5 * (top - floor_z_m);
            let cavity_shape = Cylinder::new(cavity_half, inner_radius_m);
            let cavity = Placed {
                shape: &cavity_shape,
                frame: Frame::YUp,
                center_z: 0.5 * (top + floor_z_m),
                reach_m: inner_radius_m.hypot(cavity_half),
            };
            hollow_entry(outer.span(o, d)?, cavity.span(o, d), d)
        }
        Primitive::Frustum { bottom_radius_m, top_radius_m, half_height_m } => {
            let big = bottom_radius_m.max(top_radius_m);
            let slab_shape = Cylinder::new(half_height_m, big);
            let slab =
                Placed { shape: &slab_shape, frame: Frame::YUp, center_z: 0.0, reach_m: big.hypot(half_height_m) };
            if bottom_radius_m == top_radius_m {
                return solid_cast(&slab_shape, o, d, true);
            }
            // The cone through both rims, apex beyond the small end.
            let apex_height = 2.0 * half_height_m * big / (big - bottom_radius_m.min(top_radius_m));
            let cone_shape = Cone::new(0.5 * apex_height, big);
            let (frame, center_z) = if bottom_radius_m > top_radius_m {
                (Frame::YUp, -half_height_m + 0.5 * apex_height)
            } else {
                (Frame::YDown, half_height_m - 0.5 * apex_height)
            };
            let cone = Placed { shape: &cone_shape, frame, center_z, reach_m: big.hypot(0.5 * apex_height) };
            cone.span(o, d)?.intersect(slab.span(o, d)?)?.entry(d)
        }
    }
}
