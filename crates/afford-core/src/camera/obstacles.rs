//! Logs and trees as solid cylinders in their own frames, with a per-row pixel pre-filter: the
//! image rectangle of each obstacle's bounding box (exact for a box entirely in front of the
//! camera, the whole image otherwise), so a pixel tests only the few obstacles that can cover it.

use crate::scanner::geometry::ray_cylinder_z;
use crate::scanner::{rotate, rotate_inverse, Rotation3};
use crate::terrain::{ObstacleKind, Terrain};

/// One obstacle ready for ray casts.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PreparedObstacle {
    pub(crate) index: usize,
    pub(crate) kind: ObstacleKind,
    pub(crate) center: [f64; 3],
    /// Local frame (rows, so `local = rotate(axes, world)`): `axes[2]` is the cylinder axis; log: `axes[0]` horizontal across, `axes[1]` up.
    pub(crate) axes: Rotation3,
    pub(crate) radius: f64,
    pub(crate) half_length: f64,
}

#[inline]
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

impl PreparedObstacle {
    /// Every obstacle of `terrain` (validated by the caller).
    pub(crate) fn all(terrain: &Terrain) -> Vec<PreparedObstacle> {
        terrain
            .obstacles
            .iter()
            .enumerate()
            .map(|(index, o)| {
                let center = terrain.obstacle_center_m(o);
                let axes = match o.kind {
                    ObstacleKind::Log => {
                        let (s, c) = o.yaw_rad.sin_cos();
                        [[-s, c, 0.0], [0.0, 0.0, 1.0], [c, s, 0.0]]
                    }
                    ObstacleKind::Tree => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                };
                PreparedObstacle {
                    index,
                    kind: o.kind,
                    center,
                    axes,
                    radius: o.radius_m,
                    half_length: 0.5 * o.length_m,
                }
            })
            .collect()
    }

    /// `v` (world) in the local frame.
    #[inline]
    pub(crate) fn local_of(&self, v: [f64; 3]) -> [f64; 3] {
        rotate(&self.axes, v)
    }

    /// `v` (local) in the world frame.
    #[inline]
    pub(crate) fn world_of(&self, v: [f64; 3]) -> [f64; 3] {
        rotate_inverse(&self.axes, v)
    }

    /// Smallest `t >= 0` where the ray `o + t d` (world) enters the solid, or infinity.
    #[inline]
    pub(crate) fn cast(&self, o: [f64; 3], d: [f64; 3]) -> f64 {
        let rel = [o[0] - self.center[0], o[1] - self.center[1], o[2] - self.center[2]];
        ray_cylinder_z(self.local_of(rel), self.local_of(d), self.radius, self.half_length)
    }

    /// Unit outward normal (local frame) at local point `p` on the surface, and whether `p` is
    /// on an end cap.
    pub(crate) fn local_normal(&self, p: [f64; 3]) -> ([f64; 3], bool) {
        let radial = (p[0] * p[0] + p[1] * p[1]).sqrt();
        let cap_gap = self.half_length - p[2].abs();
        let side_gap = (self.radius - radial).abs();
        if cap_gap < side_gap {
            ([0.0, 0.0, p[2].signum()], true)
        } else if radial > 0.0 {
            ([p[0] / radial, p[1] / radial, 0.0], false)
        } else {
            ([1.0, 0.0, 0.0], false)
        }
    }

    /// Corners of the local bounding box, in the world frame.
    fn corners(&self) -> [[f64; 3]; 8] {
        let mut out = [[0.0; 3]; 8];
        for (k, corner) in out.iter_mut().enumerate() {
            let l = [
                if k & 1 == 0 { -self.radius } else { self.radius },
                if k & 2 == 0 { -self.radius } else { self.radius },
                if k & 4 == 0 { -self.half_length } else { self.half_length },
            ];
            let w = self.world_of(l);
            *corner = [w[0] + self.center[0], w[1] + self.center[1], w[2] + self.center[2]];
        }
        out
    }
}

/// Pixel rectangle `[row0, row1) x [col0, col1)` of an obstacle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PixelBox {
    pub(crate) obstacle: usize,
    pub(crate) row0: usize,
    pub(crate) row1: usize,
    pub(crate) col0: usize,
    pub(crate) col1: usize,
}

/// The pixel rectangles of the obstacles that can be seen from a camera at `origin` with
/// rotation `rot` (camera to world), focal length `focal_px`, within `range_m`.
pub(crate) fn pixel_boxes(
    obstacles: &[PreparedObstacle],
    origin: [f64; 3],
    rot: &Rotation3,
    focal_px: f64,
    width: usize,
    height: usize,
    range_m: f64,
) -> Vec<PixelBox> {
    let mut out = Vec::new();
    for (k, ob) in obstacles.iter().enumerate() {
        let rel = [ob.center[0] - origin[0], ob.center[1] - origin[1], ob.center[2] - origin[2]];
        let bound = (ob.radius * ob.radius * 2.0 + ob.half_length * ob.half_length).sqrt();
        if dot(rel, rel).sqrt() - bound > range_m {
            continue;
        }
        let corners = ob.corners().map(|c| rotate_inverse(rot, [c[0] - origin[0], c[1] - origin[1], c[2] - origin[2]]));
        if corners.iter().all(|c| c[0] <= 0.0) {
            continue;
        }
        let full = PixelBox { obstacle: k, row0: 0, row1: height, col0: 0, col1: width };
        if corners.iter().any(|c| c[0] <= 1e-6) {
            out.push(full);
            continue;
        }
        let (mut c_lo, mut c_hi, mut r_lo, mut r_hi) =
            (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for c in corners {
            let col = 0.5 * width as f64 - focal_px * c[1] / c[0];
            let row = 0.5 * height as f64 - focal_px * c[2] / c[0];
            c_lo = c_lo.min(col);
            c_hi = c_hi.max(col);
            r_lo = r_lo.min(row);
            r_hi = r_hi.max(row);
        }
        // One pixel of margin against rounding.
        let clamp = |v: f64, n: usize| v.clamp(0.0, n as f64) as usize;
        let b = PixelBox {
            obstacle: k,
            row0: clamp(r_lo.floor() - 1.0, height),
            row1: clamp(r_hi.ceil() + 1.0, height),
            col0: clamp(c_lo.floor() - 1.0, width),
            col1: clamp(c_hi.ceil() + 1.0, width),
        };
        if b.row0 < b.row1 && b.col0 < b.col1 {
            out.push(b);
        }
    }
    out
}
