//! The scene as the camera casts it: the parts of the analytic ray core
//! ([`crate::geometry::CastScene`]) with the world-to-local rotation each frame's rays need, and
//! the parry reference (the core's `_reference` twins plus the floor half-space).

use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::{Ray, RayCast};
use parry3d_f64::shape::HalfSpace;

use crate::geometry::{CastPart, CastScene};
use crate::scanner::Rotation3;

/// One part of the scene, ready to cast.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Part {
    pub(crate) inner: CastPart,
    /// World-to-local rotation (the transpose of the part's world-from-local).
    to_local: Rotation3,
}

#[inline(always)]
pub(crate) fn mul(m: &Rotation3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

impl Part {
    /// Index of its object in the scene.
    pub(crate) fn object(&self) -> usize {
        self.inner.object
    }

    /// Entry of the ray `o + t d` given in the part's local frame, `t` in units of `d` (any
    /// length): the core's primitive cast on the unit direction, scaled back; infinity for a miss.
    #[inline(always)]
    pub(crate) fn cast_local(&self, o: [f64; 3], d: [f64; 3]) -> f64 {
        let inv = 1.0 / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        match self.inner.primitive.cast_local(o, d.map(|v| v * inv)) {
            Some((t, _)) => t * inv,
            None => f64::INFINITY,
        }
    }

    /// The outward unit normal (world) where the local ray `o + t d` enters (`[0, 0, 1]` if it
    /// misses, which the caller rules out).
    pub(crate) fn normal_world(&self, o: [f64; 3], d: [f64; 3]) -> [f64; 3] {
        let inv = 1.0 / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        match self.inner.primitive.cast_local(o, d.map(|v| v * inv)) {
            Some((_, n)) => crate::scanner::rotate(&self.inner.rotation, n),
            None => [0.0, 0.0, 1.0],
        }
    }

    /// The albedo at local point `p`.
    #[inline]
    pub(crate) fn albedo(&self, p: [f64; 3]) -> [f64; 3] {
        self.inner.appearance.albedo_rgb(p)
    }

    /// A world point in this part's local frame.
    #[inline]
    pub(crate) fn local_point(&self, p: [f64; 3]) -> [f64; 3] {
        let c = self.inner.center_m;
        mul(&self.to_local, [p[0] - c[0], p[1] - c[1], p[2] - c[2]])
    }

    /// A world direction in this part's local frame.
    #[inline]
    pub(crate) fn local_direction(&self, d: [f64; 3]) -> [f64; 3] {
        mul(&self.to_local, d)
    }
}

/// Every part of `scene`'s cast core, in its order (grouped by object).
pub(crate) fn parts(scene: &CastScene) -> Vec<Part> {
    scene
        .parts()
        .iter()
        .map(|p| {
            let r = &p.rotation;
            let to_local = [[r[0][0], r[1][0], r[2][0]], [r[0][1], r[1][1], r[2][1]], [r[0][2], r[1][2], r[2][2]]];
            Part { inner: *p, to_local }
        })
        .collect()
}

/// Nearest hit of the ray `o + t d` (`d` unit, world) through parry: `(t, code)` with code the
/// part index or [`super::render::HIT_FLOOR`] (the solid half-space z <= 0: 0 from inside, like
/// the fast path), or `None`.
pub(crate) fn cast_reference(scene: &CastScene, o: [f64; 3], d: [f64; 3]) -> Option<(f64, i32)> {
    let ray = Ray::new(Vector::new(o[0], o[1], o[2]), Vector::new(d[0], d[1], d[2]));
    let floor =
        HalfSpace::new(Vector::Z).cast_ray(&Pose::IDENTITY, &ray, 1.0e9, true).map(|t| (t, super::render::HIT_FLOOR));
    let part = scene.cast_reference(o, d).map(|h| (h.t_m, h.part as i32));
    match (floor, part) {
        (Some(f), Some(p)) => Some(if p.0 < f.0 { p } else { f }),
        (f, p) => f.or(p),
    }
}
