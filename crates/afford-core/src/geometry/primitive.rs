//! The primitives in their own frames and the analytic ray spans through them.
//!
//! Every primitive is centred at the origin of its local frame; those with an axis (cylinder,
//! capsule, hollow cylinder, frustum) have it along local z. A ray is `o + t d` in that frame.
//! A [`Span`] is the interval of `t` (over the whole line, negative values too) inside the solid
//! with the outward normals at both ends; the entry of a ray starting at `t = 0` follows from it
//! ([`Span::entry`]). For the hollow cylinder the line may cross the solid twice: its entry is
//! computed from the outer cylinder's span minus the cavity's (constructive solid geometry).

/// A primitive in its local frame (sizes in metres; `half_*` are half extents).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    /// An axis-aligned box with half extents `half_m`.
    Box {
        /// Half extents along x, y, z (m).
        half_m: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius_m: f64,
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Half its length (m).
        half_length_m: f64,
    },
    /// An ellipsoid with semi-axes along x, y, z.
    Ellipsoid {
        /// Semi-axes (m).
        semi_axes_m: [f64; 3],
    },
    /// A capsule along z: the points within `radius_m` of the segment `|z| <= half_segment_m`.
    Capsule {
        /// Radius (m).
        radius_m: f64,
        /// Half the length of the axis segment between the two hemisphere centres (m).
        half_segment_m: f64,
    },
    /// An open-topped hollow cylinder along z (a cup): the cylinder `outer_radius_m`,
    /// `|z| <= half_height_m`, minus the cavity of radius `inner_radius_m` above
    /// `z = floor_z_m` (the top of the bottom).
    HollowCylinder {
        /// Outer radius (m).
        outer_radius_m: f64,
        /// Inner radius (m): outer radius minus the wall thickness.
        inner_radius_m: f64,
        /// Half the height (m).
        half_height_m: f64,
        /// Height of the cavity floor in the local frame (m): `-half_height_m` plus the
        /// bottom thickness.
        floor_z_m: f64,
    },
    /// A cone frustum along z: radius `bottom_radius_m` at `z = -half_height_m`,
    /// `top_radius_m` at `+half_height_m`, linear between (either may be 0: a cone).
    Frustum {
        /// Radius of the bottom face (m).
        bottom_radius_m: f64,
        /// Radius of the top face (m).
        top_radius_m: f64,
        /// Half the height (m).
        half_height_m: f64,
    },
}

impl Primitive {
    /// Radius of the smallest sphere about the local origin that holds the primitive (m).
    pub fn bounding_radius_m(&self) -> f64 {
        match *self {
            Primitive::Box { half_m: [a, b, c] } => (a * a + b * b + c * c).sqrt(),
            Primitive::Sphere { radius_m } => radius_m,
            Primitive::Cylinder { radius_m, half_length_m } => radius_m.hypot(half_length_m),
            Primitive::Ellipsoid { semi_axes_m: [a, b, c] } => a.max(b).max(c),
            Primitive::Capsule { radius_m, half_segment_m } => radius_m + half_segment_m,
            Primitive::HollowCylinder { outer_radius_m, half_height_m, .. } => outer_radius_m.hypot(half_height_m),
            Primitive::Frustum { bottom_radius_m, top_radius_m, half_height_m } => {
                bottom_radius_m.max(top_radius_m).hypot(half_height_m)
            }
        }
    }

    /// Half extents (m) of the smallest local-axis-aligned box about the local origin that
    /// holds the primitive: a tighter bound than the sphere for long or flat parts (a camera
    /// projects its corners to bound the pixels the part can cover).
    pub fn half_extents_m(&self) -> [f64; 3] {
        match *self {
            Primitive::Box { half_m } => half_m,
            Primitive::Sphere { radius_m } => [radius_m; 3],
            Primitive::Cylinder { radius_m, half_length_m } => [radius_m, radius_m, half_length_m],
            Primitive::Ellipsoid { semi_axes_m } => semi_axes_m,
            Primitive::Capsule { radius_m, half_segment_m } => [radius_m, radius_m, radius_m + half_segment_m],
            Primitive::HollowCylinder { outer_radius_m, half_height_m, .. } => {
                [outer_radius_m, outer_radius_m, half_height_m]
            }
            Primitive::Frustum { bottom_radius_m, top_radius_m, half_height_m } => {
                let r = bottom_radius_m.max(top_radius_m);
                [r, r, half_height_m]
            }
        }
    }

    /// The entry of the ray `o + t d` (t >= 0) into the solid: `(t, outward unit normal)` in
    /// the local frame; `t = 0` with normal `-d` when `o` is inside; `None` for a miss.
    /// `d` must be a unit vector for `t` to be a distance.
    pub fn cast_local(&self, o: [f64; 3], d: [f64; 3]) -> Option<(f64, [f64; 3])> {
        match *self {
            Primitive::Box { half_m } => box_span(o, d, half_m)?.entry(d),
            Primitive::Sphere { radius_m } => sphere_span(o, d, radius_m)?.entry(d),
            Primitive::Cylinder { radius_m, half_length_m } => cylinder_span(o, d, radius_m, half_length_m)?.entry(d),
            Primitive::Ellipsoid { semi_axes_m } => ellipsoid_span(o, d, semi_axes_m)?.entry(d),
            Primitive::Capsule { radius_m, half_segment_m } => capsule_span(o, d, radius_m, half_segment_m)?.entry(d),
            Primitive::HollowCylinder { outer_radius_m, inner_radius_m, half_height_m, floor_z_m } => {
                let outer = cylinder_span(o, d, outer_radius_m, half_height_m)?;
                let cavity = cavity_span(o, d, inner_radius_m, floor_z_m);
                hollow_entry(outer, cavity, d)
            }
            Primitive::Frustum { bottom_radius_m, top_radius_m, half_height_m } => {
                frustum_span(o, d, bottom_radius_m, top_radius_m, half_height_m)?.entry(d)
            }
        }
    }
}

/// The part of a line `o + t d` inside a convex solid: `t0 <= t1`, outward unit normals at both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Span {
    pub(crate) t0: f64,
    pub(crate) n0: [f64; 3],
    pub(crate) t1: f64,
    pub(crate) n1: [f64; 3],
}

impl Span {
    const ALL: Span = Span { t0: f64::NEG_INFINITY, n0: [0.0; 3], t1: f64::INFINITY, n1: [0.0; 3] };

    /// Where a ray starting at `t = 0` enters: the span's start, or 0 (normal `-d`) from inside.
    pub(crate) fn entry(&self, d: [f64; 3]) -> Option<(f64, [f64; 3])> {
        if self.t1 < 0.0 {
            None
        } else if self.t0 >= 0.0 {
            Some((self.t0, self.n0))
        } else {
            Some((0.0, inside_normal(d)))
        }
    }

    /// The intersection with `other` (both convex: one interval), `None` when empty.
    pub(crate) fn intersect(self, other: Span) -> Option<Span> {
        let (t0, n0) = if other.t0 > self.t0 { (other.t0, other.n0) } else { (self.t0, self.n0) };
        let (t1, n1) = if other.t1 < self.t1 { (other.t1, other.n1) } else { (self.t1, self.n1) };
        (t0 <= t1).then_some(Span { t0, n0, t1, n1 })
    }
}

/// The normal reported for a ray starting inside a solid: against the ray.
pub(crate) fn inside_normal(d: [f64; 3]) -> [f64; 3] {
    let n = norm(d);
    [-d[0] / n, -d[1] / n, -d[2] / n]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

pub(crate) fn normalized(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    [a[0] / n, a[1] / n, a[2] / n]
}

pub(crate) fn at(o: [f64; 3], d: [f64; 3], t: f64) -> [f64; 3] {
    [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]]
}

/// The slab `|p[axis]| <= half` along a line.
fn slab_span(o: [f64; 3], d: [f64; 3], axis: usize, half: f64) -> Option<Span> {
    if d[axis] == 0.0 {
        return (o[axis].abs() <= half).then_some(Span::ALL);
    }
    let inv = 1.0 / d[axis];
    let (a, b) = ((-half - o[axis]) * inv, (half - o[axis]) * inv);
    let mut minus = [0.0; 3];
    minus[axis] = -1.0;
    let mut plus = [0.0; 3];
    plus[axis] = 1.0;
    // d > 0: in through the -half face, out through +half.
    Some(if a < b { Span { t0: a, n0: minus, t1: b, n1: plus } } else { Span { t0: b, n0: plus, t1: a, n1: minus } })
}

/// The smaller and larger roots of `a t^2 + 2 b t + c = 0` (`a != 0`), `None` when complex.
fn quadratic_roots(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    // q and c / q are the two roots times a without cancellation.
    let q = if b > 0.0 { -(b + sq) } else { -b + sq };
    let (r1, r2) = if q == 0.0 { (-b / a, -b / a) } else { (q / a, c / q) };
    Some(if r1 <= r2 { (r1, r2) } else { (r2, r1) })
}

pub(crate) fn box_span(o: [f64; 3], d: [f64; 3], half: [f64; 3]) -> Option<Span> {
    slab_span(o, d, 0, half[0])?.intersect(slab_span(o, d, 1, half[1])?)?.intersect(slab_span(o, d, 2, half[2])?)
}

pub(crate) fn sphere_span(o: [f64; 3], d: [f64; 3], radius: f64) -> Option<Span> {
    let (t0, t1) = quadratic_roots(dot(d, d), dot(o, d), dot(o, o) - radius * radius)?;
    let normal = |t: f64| {
        let p = at(o, d, t);
        normalized(p)
    };
    Some(Span { t0, n0: normal(t0), t1, n1: normal(t1) })
}

/// The infinite cylinder `x^2 + y^2 <= r^2` along a line.
fn tube_span(o: [f64; 3], d: [f64; 3], radius: f64) -> Option<Span> {
    let a = d[0] * d[0] + d[1] * d[1];
    let c = o[0] * o[0] + o[1] * o[1] - radius * radius;
    if a == 0.0 {
        return (c <= 0.0).then_some(Span::ALL);
    }
    let (t0, t1) = quadratic_roots(a, o[0] * d[0] + o[1] * d[1], c)?;
    let normal = |t: f64| {
        let p = at(o, d, t);
        normalized([p[0], p[1], 0.0])
    };
    Some(Span { t0, n0: normal(t0), t1, n1: normal(t1) })
}

pub(crate) fn cylinder_span(o: [f64; 3], d: [f64; 3], radius: f64, half_length: f64) -> Option<Span> {
    slab_span(o, d, 2, half_length)?.intersect(tube_span(o, d, radius)?)
}

/// The ellipsoid `sum (p_i / a_i)^2 <= 1`: the unit sphere in scaled coordinates (the line
/// parameter is the same in both), with the normal the gradient `p_i / a_i^2`.
pub(crate) fn ellipsoid_span(o: [f64; 3], d: [f64; 3], a: [f64; 3]) -> Option<Span> {
    let (os, ds) = ([o[0] / a[0], o[1] / a[1], o[2] / a[2]], [d[0] / a[0], d[1] / a[1], d[2] / a[2]]);
    let (t0, t1) = quadratic_roots(dot(ds, ds), dot(os, ds), dot(os, os) - 1.0)?;
    let normal = |t: f64| {
        let p = at(o, d, t);
        normalized([p[0] / (a[0] * a[0]), p[1] / (a[1] * a[1]), p[2] / (a[2] * a[2])])
    };
    Some(Span { t0, n0: normal(t0), t1, n1: normal(t1) })
}

/// The union of the capsule's pieces (its convex hull): the side cylinder and two end balls.
pub(crate) fn capsule_span(o: [f64; 3], d: [f64; 3], radius: f64, half_segment: f64) -> Option<Span> {
    let shifted = |dz: f64| [o[0], o[1], o[2] - dz];
    let pieces = [
        tube_span(o, d, radius).and_then(|s| s.intersect(slab_span(o, d, 2, half_segment)?)),
        sphere_span(shifted(half_segment), d, radius),
        sphere_span(shifted(-half_segment), d, radius),
    ];
    // The capsule is convex, so the union of its pieces along a line is one interval.
    pieces.into_iter().flatten().reduce(|a, b| Span {
        t0: a.t0.min(b.t0),
        n0: if b.t0 < a.t0 { b.n0 } else { a.n0 },
        t1: a.t1.max(b.t1),
        n1: if b.t1 > a.t1 { b.n1 } else { a.n1 },
    })
}

/// The half-space `z >= z0` along a line.
fn above_span(o: [f64; 3], d: [f64; 3], z0: f64) -> Option<Span> {
    if d[2] == 0.0 {
        return (o[2] >= z0).then_some(Span::ALL);
    }
    let t = (z0 - o[2]) / d[2];
    let down = [0.0, 0.0, -1.0];
    Some(if d[2] > 0.0 {
        Span { t0: t, n0: down, t1: f64::INFINITY, n1: [0.0; 3] }
    } else {
        Span { t0: f64::NEG_INFINITY, n0: [0.0; 3], t1: t, n1: down }
    })
}

/// A cup's cavity: radius `inner` above `floor_z`, open upwards (convex).
pub(crate) fn cavity_span(o: [f64; 3], d: [f64; 3], inner: f64, floor_z: f64) -> Option<Span> {
    tube_span(o, d, inner)?.intersect(above_span(o, d, floor_z)?)
}

/// The entry into `outer` minus `cavity` of a ray from `t = 0`: the solid along the line is up to
/// two intervals, before the cavity and after it; the surface met leaving the cavity is the
/// cup's inner wall or floor, whose outward normal is the cavity's reversed.
pub(crate) fn hollow_entry(outer: Span, cavity: Option<Span>, d: [f64; 3]) -> Option<(f64, [f64; 3])> {
    let neg = |n: [f64; 3]| [-n[0], -n[1], -n[2]];
    let mut pieces = [None, None];
    match cavity {
        Some(c) if c.t1 > outer.t0 && c.t0 < outer.t1 => {
            if outer.t0 < c.t0 {
                pieces[0] = Some(Span { t0: outer.t0, n0: outer.n0, t1: c.t0, n1: neg(c.n0) });
            }
            if c.t1 < outer.t1 {
                pieces[1] = Some(Span { t0: c.t1, n0: neg(c.n1), t1: outer.t1, n1: outer.n1 });
            }
        }
        _ => pieces[0] = Some(outer),
    }
    pieces.into_iter().flatten().find_map(|s| s.entry(d))
}

/// The frustum: the slab `|z| <= h` and the cone nappe `rho <= r(z)`, `r(z) = r_mid + k z`.
/// Inside the slab `r(z) >= 0`, so there the nappe is the quadric `rho^2 <= r(z)^2`; the other
/// nappe lies beyond the apex, outside the slab, so at most one piece of the quadric's solution
/// set meets the slab.
pub(crate) fn frustum_span(o: [f64; 3], d: [f64; 3], bottom: f64, top: f64, half_height: f64) -> Option<Span> {
    let slab = slab_span(o, d, 2, half_height)?;
    let k = (top - bottom) / (2.0 * half_height);
    let r_mid = 0.5 * (top + bottom);
    let (w, wd) = (r_mid + k * o[2], k * d[2]);
    // f(t) = (w + t wd)^2 - |o_xy + t d_xy|^2 = a t^2 + 2 b t + c >= 0 inside.
    let a = wd * wd - (d[0] * d[0] + d[1] * d[1]);
    let b = w * wd - (o[0] * d[0] + o[1] * d[1]);
    let c = w * w - (o[0] * o[0] + o[1] * o[1]);
    let normal = |t: f64| {
        let p = at(o, d, t);
        normalized([p[0], p[1], -k * (r_mid + k * p[2])])
    };
    let zero = [0.0; 3];
    let pieces: [Option<Span>; 2] = if a == 0.0 {
        if b == 0.0 {
            [(c >= 0.0).then_some(Span::ALL), None]
        } else {
            let t = -c / (2.0 * b);
            // b > 0: f grows with t, inside after the root.
            let s = if b > 0.0 {
                Span { t0: t, n0: normal(t), t1: f64::INFINITY, n1: zero }
            } else {
                Span { t0: f64::NEG_INFINITY, n0: zero, t1: t, n1: normal(t) }
            };
            [Some(s), None]
        }
    } else {
        match quadratic_roots(a, b, c) {
            None => [(a > 0.0).then_some(Span::ALL), None],
            Some((r1, r2)) if a < 0.0 => [Some(Span { t0: r1, n0: normal(r1), t1: r2, n1: normal(r2) }), None],
            Some((r1, r2)) => [
                Some(Span { t0: f64::NEG_INFINITY, n0: zero, t1: r1, n1: normal(r1) }),
                Some(Span { t0: r2, n0: normal(r2), t1: f64::INFINITY, n1: zero }),
            ],
        }
    };
    // Of two pieces meeting the slab (only at the apex, a single point), keep the longer.
    pieces
        .into_iter()
        .flatten()
        .filter_map(|p| p.intersect(slab))
        .max_by(|x, y| (x.t1 - x.t0).total_cmp(&(y.t1 - y.t0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spans_of_the_convex_primitives() {
        let s = box_span([-3.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 2.0, 3.0]).expect("hit");
        assert_eq!((s.t0, s.n0, s.t1, s.n1), (2.0, [-1.0, 0.0, 0.0], 4.0, [1.0, 0.0, 0.0]));
        let (t, n) = Primitive::Sphere { radius_m: 0.5 }.cast_local([0.0, 0.0, 2.0], [0.0, 0.0, -1.0]).expect("hit");
        assert!((t - 1.5).abs() < 1e-15 && n == [0.0, 0.0, 1.0]);
        let cyl = Primitive::Cylinder { radius_m: 0.5, half_length_m: 1.0 };
        let (t, n) = cyl.cast_local([0.0, -2.0, 0.3], [0.0, 1.0, 0.0]).expect("side");
        assert!((t - 1.5).abs() < 1e-15 && n == [0.0, -1.0, 0.0]);
        let (t, n) = cyl.cast_local([0.1, 0.0, 3.0], [0.0, 0.0, -1.0]).expect("cap");
        assert!((t - 2.0).abs() < 1e-15 && n == [0.0, 0.0, 1.0]);
        assert!(cyl.cast_local([0.0, 0.6, 3.0], [0.0, 0.0, -1.0]).is_none());
        assert!(cyl.cast_local([0.0, -2.0, 0.0], [0.0, -1.0, 0.0]).is_none(), "behind the ray");
        assert_eq!(cyl.cast_local([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]), Some((0.0, [-1.0, 0.0, 0.0])));
    }
}
