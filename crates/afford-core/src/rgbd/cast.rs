//! The scene as the camera casts it: each object prepared in its local frame (centre, rotation,
//! extents, bounding sphere, albedo), with the analytic ray casts of the fast path, the surface
//! normals for shading, and the parry reference cast it is tested against.

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::{HalfSpace, SharedShape};

use super::light::palette_albedo;
use crate::scanner::geometry::{ray_box, ray_cylinder_z};
use crate::scanner::Rotation3;
use crate::scene::{Scene, SceneObject, Shape};

/// A part's solid in its local frame (centred at the origin).
#[derive(Debug, Clone, Copy)]
pub(crate) enum LocalShape {
    Sphere {
        radius_sq: f64,
    },
    Box {
        half: [f64; 3],
    },
    /// Axis along local z.
    Cylinder {
        radius: f64,
        half_length: f64,
    },
}

/// One solid of the scene, ready to cast.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Part {
    /// Index of its object in the scene.
    pub(crate) object: usize,
    /// Centre (world, m).
    pub(crate) center: [f64; 3],
    /// World-to-local rotation: its rows are the local axes in the world frame.
    pub(crate) to_local: Rotation3,
    pub(crate) shape: LocalShape,
    /// Radius of a sphere about `center` containing the solid (m).
    pub(crate) bound_radius_m: f64,
    pub(crate) albedo: [f64; 3],
}

#[inline(always)]
pub(crate) fn mul(m: &Rotation3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

#[inline(always)]
fn mul_transpose(m: &Rotation3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

/// Entry `t` of `o + t d` into the sphere of squared radius `radius_sq` about the origin, for a
/// direction of any length (`t` in units of `d`); 0 inside, infinity for a miss.
#[inline(always)]
pub(crate) fn ray_sphere_any(o: [f64; 3], d: [f64; 3], radius_sq: f64) -> f64 {
    let a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    let b = -(o[0] * d[0] + o[1] * d[1] + o[2] * d[2]);
    let c = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] - radius_sq;
    if c <= 0.0 {
        return 0.0;
    }
    if b <= 0.0 {
        return f64::INFINITY;
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    // c / (b + sqrt) is the near root without cancellation.
    c / (b + disc.sqrt())
}

impl Part {
    fn of(object: usize, o: &SceneObject) -> Part {
        let (s, c) = o.yaw.sin_cos();
        let center = o.center_m();
        let yawed = [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]];
        let (to_local, shape) = match o.shape {
            Shape::Sphere { radius } => (yawed, LocalShape::Sphere { radius_sq: radius * radius }),
            Shape::Box { size } => (yawed, LocalShape::Box { half: size.map(|v| 0.5 * v) }),
            Shape::Cylinder { radius, length, lying: false } => {
                (yawed, LocalShape::Cylinder { radius, half_length: 0.5 * length })
            }
            // Local (across, up, along the axis).
            Shape::Cylinder { radius, length, lying: true } => (
                [[-s, c, 0.0], [0.0, 0.0, 1.0], [c, s, 0.0]],
                LocalShape::Cylinder { radius, half_length: 0.5 * length },
            ),
        };
        Part {
            object,
            center,
            to_local,
            shape,
            bound_radius_m: o.shape.bounding_radius_m(),
            albedo: palette_albedo(object),
        }
    }

    /// Entry `t` (units of `d_local`) of a ray given in this part's local frame.
    #[inline(always)]
    pub(crate) fn cast_local(&self, o: [f64; 3], d: [f64; 3]) -> f64 {
        match self.shape {
            LocalShape::Sphere { radius_sq } => ray_sphere_any(o, d, radius_sq),
            LocalShape::Box { half } => ray_box(o, d, half),
            LocalShape::Cylinder { radius, half_length } => ray_cylinder_z(o, d, radius, half_length),
        }
    }

    /// A world point in this part's local frame.
    #[inline]
    pub(crate) fn local_point(&self, p: [f64; 3]) -> [f64; 3] {
        mul(&self.to_local, [p[0] - self.center[0], p[1] - self.center[1], p[2] - self.center[2]])
    }

    /// A world direction in this part's local frame.
    #[inline]
    pub(crate) fn local_direction(&self, d: [f64; 3]) -> [f64; 3] {
        mul(&self.to_local, d)
    }

    /// The outward unit normal (world) at a surface point given in the local frame.
    pub(crate) fn normal_world(&self, p: [f64; 3]) -> [f64; 3] {
        let n_local = match self.shape {
            LocalShape::Sphere { .. } => {
                let n = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                if n > 0.0 {
                    p.map(|v| v / n)
                } else {
                    [0.0, 0.0, 1.0]
                }
            }
            LocalShape::Box { half } => {
                let mut best = (0, f64::NEG_INFINITY);
                for (k, (&v, &h)) in p.iter().zip(&half).enumerate() {
                    let f = v.abs() / h;
                    if f > best.1 {
                        best = (k, f);
                    }
                }
                let mut n = [0.0; 3];
                n[best.0] = p[best.0].signum();
                n
            }
            LocalShape::Cylinder { radius, half_length } => {
                let radial = (p[0] * p[0] + p[1] * p[1]).sqrt();
                if (p[2].abs() - half_length).abs() < (radial - radius).abs() || radial == 0.0 {
                    [0.0, 0.0, p[2].signum()]
                } else {
                    [p[0] / radial, p[1] / radial, 0.0]
                }
            }
        };
        mul_transpose(&self.to_local, n_local)
    }
}

/// Every object of `scene` as a [`Part`], in scene order.
pub(crate) fn parts(scene: &Scene) -> Vec<Part> {
    scene.objects().iter().enumerate().map(|(i, o)| Part::of(i, o)).collect()
}

/// The parry reference: each object's parry shape and pose plus the ground half-space.
pub(crate) struct ReferenceScene {
    shapes: Vec<(Pose, SharedShape)>,
}

impl ReferenceScene {
    pub(crate) fn new(scene: &Scene) -> Self {
        ReferenceScene { shapes: scene.objects().iter().map(|o| (o.parry_pose(), o.parry_shape())).collect() }
    }

    /// Nearest hit of the ray `o + t d` (`d` unit, world): `(t, code)` with code the object
    /// index or [`super::render::HIT_FLOOR`], or `None`. Solid casts (0 from inside), like the
    /// fast path.
    pub(crate) fn cast(&self, o: [f64; 3], d: [f64; 3]) -> Option<(f64, i32)> {
        let ray = Ray::new(Vector::new(o[0], o[1], o[2]), Vector::new(d[0], d[1], d[2]));
        let max_toi = 1.0e9;
        let mut best: Option<(f64, i32)> = HalfSpace::new(Vector::Z)
            .cast_ray(&Pose::IDENTITY, &ray, max_toi, true)
            .map(|t| (t, super::render::HIT_FLOOR));
        for (i, (pose, shape)) in self.shapes.iter().enumerate() {
            let limit = best.map_or(max_toi, |b| b.0);
            if let Some(t) = shape.cast_ray(pose, &ray, limit, true) {
                if best.is_none_or(|b| t < b.0) {
                    best = Some((t, i as i32));
                }
            }
        }
        best
    }
}
