//! The height-field ray caster: a two-level 2-D DDA (tiles of `TILE` x `TILE` cells with their
//! maximum height, then cells) and, in each cell, the exact intersection of the ray with the
//! cell's two triangles (parry's `HeightField` triangulation, see
//! [`Terrain::surface_height_at`]) and with its vegetation volume.
//!
//! # Vegetation
//!
//! Grass is a participating volume from the ground up to
//! [`SurfaceClass::vegetation_height_m`]. It is made of world-fixed **blade columns**: the plane
//! is cut into `BLADE_CELL_M` squares, and a square of a grass cell holds a blade with
//! probability `1 - exp(-rate BLADE_CELL_M)` (so a ray crossing the grass horizontally meets
//! blades at about `rate` per metre), up to a height of 75-100 % of the vegetation height, all
//! drawn from a hash of `(texture_seed, square)`. A ray is stopped by the first blade column it
//! is inside of below the blade's top: the hit is exact for the column model, deterministic and
//! stable across frames and viewpoints (it depends on world position only). Tall grass
//! ([`TALL_GRASS_RATE_PER_M`]) is sparser than dense grass ([`DENSE_GRASS_RATE_PER_M`]); both
//! return ranges up to the vegetation top, i.e. they look like tall structure to range sensing.
//!
//! Rays are cast only over the terrain's extent: beyond its edge nothing is seen.

use crate::terrain::{SurfaceClass, Terrain};

use super::texture::{floor_i64, hash2, unit};

/// Cells per tile side of the coarse maximum-height grid.
const TILE: usize = 8;
/// Side of a blade column (m).
pub const BLADE_CELL_M: f64 = 0.03;
/// Blades met per metre by a ray crossing tall grass horizontally (1/m): a mean free path of
/// 0.25 m.
pub const TALL_GRASS_RATE_PER_M: f64 = 4.0;
/// Blades met per metre in dense grass (1/m): a mean free path of 0.08 m.
pub const DENSE_GRASS_RATE_PER_M: f64 = 12.0;
/// Shortest blade as a fraction of the vegetation height (heights are uniform up to 1).
const BLADE_MIN_HEIGHT: f64 = 0.75;
/// Rounding tolerance of the ground crossing test (m).
const GROUND_EPS_M: f64 = 1e-9;
/// Salt of the blade hash, so blades are independent of the grey-level patterns.
const BLADE_SALT: u64 = 0x6a09_e667_f3bc_c909;

/// What a height-field ray hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum FieldHit {
    /// The ground, with the triangle's upward unit normal.
    Ground { t: f64, normal: [f64; 3] },
    /// A grass blade: `blade_u` is the blade's brightness hash in `[0, 1)`, `height_fraction`
    /// the hit's height above the ground over the vegetation height.
    Grass { t: f64, class: SurfaceClass, blade_u: f64, height_fraction: f64 },
}

impl FieldHit {
    /// Ray parameter (m along a unit direction).
    pub(crate) fn t(&self) -> f64 {
        match *self {
            FieldHit::Ground { t, .. } | FieldHit::Grass { t, .. } => t,
        }
    }
}

/// A terrain prepared for ray casting.
pub(crate) struct FieldTracer<'a> {
    terrain: &'a Terrain,
    /// Cells along x and y.
    ncx: usize,
    ncy: usize,
    inv_cell: f64,
    /// Tiles along x and y.
    ntx: usize,
    nty: usize,
    /// Highest ground-or-vegetation top of each tile (m), `ty * ntx + tx`.
    tile_top: Vec<f64>,
    /// Highest ground-or-vegetation top of each cell (m), `iy * ncx + ix`.
    cell_top: Vec<f64>,
    /// Highest top overall (m).
    top: f64,
    /// Blade probability per surface class (code order), as a threshold on a 64-bit hash.
    blade_p: [u64; 3],
    seed: u64,
}

#[inline(always)]
fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

#[inline(always)]
fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Walks the cells of a grid (`origin`, `spacing`, cell indices in `lo..hi` per axis, or
/// unbounded when `bounds` is `None`) crossed by the ray `o + t d` for `t` in `[ta, tb]`, calling
/// `visit(ix, iy, t_enter, t_exit)` until it returns `Some`. The boundary crossings are
/// accumulated (Amanatides & Woo); their rounding only moves where one cell hands over to the
/// next, and the surface is continuous there.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn dda<R>(
    o: [f64; 3],
    d: [f64; 3],
    inv_d: [f64; 2],
    ta: f64,
    tb: f64,
    origin: [f64; 2],
    spacing: f64,
    inv_spacing: f64,
    bounds: Option<([i64; 2], [i64; 2])>,
    mut visit: impl FnMut(i64, i64, f64, f64) -> Option<R>,
) -> Option<R> {
    let (px, py) = (o[0] + d[0] * ta, o[1] + d[1] * ta);
    let mut ix = floor_i64((px - origin[0]) * inv_spacing);
    let mut iy = floor_i64((py - origin[1]) * inv_spacing);
    if let Some((lo, hi)) = bounds {
        ix = ix.clamp(lo[0], hi[0] - 1);
        iy = iy.clamp(lo[1], hi[1] - 1);
    }
    let axis = |o: f64, d: f64, inv: f64, origin: f64, i: i64| -> (i64, f64, f64) {
        if d > 0.0 {
            (1, (origin + (i + 1) as f64 * spacing - o) * inv, spacing * inv)
        } else if d < 0.0 {
            (-1, (origin + i as f64 * spacing - o) * inv, -spacing * inv)
        } else {
            (0, f64::INFINITY, f64::INFINITY)
        }
    };
    let (sx, mut nx, dtx) = axis(o[0], d[0], inv_d[0], origin[0], ix);
    let (sy, mut ny, dty) = axis(o[1], d[1], inv_d[1], origin[1], iy);
    let mut t = ta;
    loop {
        let t_exit = fmax(fmin(fmin(nx, ny), tb), t);
        if let Some(r) = visit(ix, iy, t, t_exit) {
            return Some(r);
        }
        if t_exit >= tb {
            return None;
        }
        if nx < ny {
            ix += sx;
            nx += dtx;
        } else {
            iy += sy;
            ny += dty;
        }
        t = t_exit;
        if let Some((lo, hi)) = bounds {
            if ix < lo[0] || ix >= hi[0] || iy < lo[1] || iy >= hi[1] {
                return None;
            }
        }
    }
}

/// A 2-D DDA over the blade squares that persists along one ray, so that consecutive
/// vegetation intervals (one per terrain cell) continue the walk instead of restarting it.
struct BladeWalker {
    active: bool,
    ix: i64,
    iy: i64,
    /// Ray parameters of the next x and y square boundaries.
    nx: f64,
    ny: f64,
    sx: i64,
    sy: i64,
    dtx: f64,
    dty: f64,
}

impl BladeWalker {
    fn idle() -> Self {
        BladeWalker { active: false, ix: 0, iy: 0, nx: 0.0, ny: 0.0, sx: 0, sy: 0, dtx: 0.0, dty: 0.0 }
    }

    /// Starts the walk at the square holding the ray's point at `t`.
    #[inline]
    fn start(&mut self, o: [f64; 3], d: [f64; 3], inv_d: [f64; 2], t: f64) {
        let s = BLADE_CELL_M;
        let inv_s = 1.0 / BLADE_CELL_M;
        self.ix = floor_i64((o[0] + d[0] * t) * inv_s);
        self.iy = floor_i64((o[1] + d[1] * t) * inv_s);
        let axis = |o: f64, d: f64, inv: f64, i: i64| -> (i64, f64, f64) {
            if d > 0.0 {
                (1, ((i + 1) as f64 * s - o) * inv, s * inv)
            } else if d < 0.0 {
                (-1, (i as f64 * s - o) * inv, -s * inv)
            } else {
                (0, f64::INFINITY, f64::INFINITY)
            }
        };
        (self.sx, self.nx, self.dtx) = axis(o[0], d[0], inv_d[0], self.ix);
        (self.sy, self.ny, self.dty) = axis(o[1], d[1], inv_d[1], self.iy);
        self.active = true;
    }

    /// Exit parameter of the current square.
    #[inline(always)]
    fn exit(&self) -> f64 {
        fmin(self.nx, self.ny)
    }

    #[inline(always)]
    fn step(&mut self) {
        if self.nx < self.ny {
            self.ix += self.sx;
            self.nx += self.dtx;
        } else {
            self.iy += self.sy;
            self.ny += self.dty;
        }
    }

    /// Visits the squares crossed for `t` in `[va, vb]` (after any earlier interval of the same
    /// ray) until `visit(ix, iy, t0, t1)` returns `Some`.
    #[inline(always)]
    fn walk<R>(
        &mut self,
        o: [f64; 3],
        d: [f64; 3],
        inv_d: [f64; 2],
        va: f64,
        vb: f64,
        mut visit: impl FnMut(i64, i64, f64, f64) -> Option<R>,
    ) -> Option<R> {
        // Continue from the last square when the gap is a few squares at most; restart otherwise.
        if !self.active || va - self.exit() > 3.0 * BLADE_CELL_M {
            self.start(o, d, inv_d, va);
        }
        while self.exit() <= va {
            self.step();
        }
        let mut t = va;
        loop {
            let t_exit = fmax(fmin(self.exit(), vb), t);
            if let Some(r) = visit(self.ix, self.iy, t, t_exit) {
                return Some(r);
            }
            if t_exit >= vb {
                return None;
            }
            self.step();
            t = t_exit;
        }
    }
}

impl<'a> FieldTracer<'a> {
    /// Prepares `terrain` (validated by the caller).
    pub(crate) fn new(terrain: &'a Terrain) -> Self {
        let (ncx, ncy) = (terrain.nx - 1, terrain.ny - 1);
        let rate = |c: SurfaceClass| match c {
            SurfaceClass::Ground => 0.0,
            SurfaceClass::TallGrass => TALL_GRASS_RATE_PER_M,
            SurfaceClass::DenseGrass => DENSE_GRASS_RATE_PER_M,
        };
        let blade_p = SurfaceClass::ALL.map(|c| ((1.0 - (-rate(c) * BLADE_CELL_M).exp()) * u64::MAX as f64) as u64);
        let (ntx, nty) = (ncx.div_ceil(TILE), ncy.div_ceil(TILE));
        let mut tile_top = vec![f64::NEG_INFINITY; ntx * nty];
        let mut cell_top = vec![f64::NEG_INFINITY; ncx * ncy];
        for iy in 0..ncy {
            for ix in 0..ncx {
                let corners = terrain.cell_corner_heights_m(ix, iy);
                let top = corners.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                    + terrain.surface[iy * ncx + ix].vegetation_height_m();
                cell_top[iy * ncx + ix] = top;
                let k = (iy / TILE) * ntx + ix / TILE;
                tile_top[k] = tile_top[k].max(top);
            }
        }
        let top = tile_top.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        FieldTracer {
            terrain,
            ncx,
            ncy,
            inv_cell: 1.0 / terrain.cell_m,
            ntx,
            nty,
            tile_top,
            cell_top,
            top,
            blade_p,
            seed: terrain.texture_seed ^ BLADE_SALT,
        }
    }

    /// The first hit of the ray `o + t d` (`d` unit) with `t` in `[0, t_max]`, if any.
    pub(crate) fn cast(&self, o: [f64; 3], d: [f64; 3], t_max: f64) -> Option<FieldHit> {
        let [x0, y0, x1, y1] = self.terrain.bounds_m();
        let (mut ta, mut tb) = (0.0_f64, t_max);
        // Slabs of the terrain's footprint and of the height range below the top.
        for (o, d, lo, hi) in [(o[0], d[0], x0, x1), (o[1], d[1], y0, y1)] {
            if d == 0.0 {
                if o < lo || o > hi {
                    return None;
                }
            } else {
                let (a, b) = ((lo - o) / d, (hi - o) / d);
                ta = ta.max(a.min(b));
                tb = tb.min(a.max(b));
            }
        }
        if d[2] > 0.0 {
            tb = tb.min((self.top - o[2]) / d[2]);
        } else if d[2] < 0.0 {
            ta = ta.max((self.top - o[2]) / d[2]);
        } else if o[2] > self.top {
            return None;
        }
        if ta > tb || ta.is_nan() || tb.is_nan() {
            return None;
        }
        let inv_d = [1.0 / d[0], 1.0 / d[1]];
        let cell = self.terrain.cell_m;
        let tile_m = cell * TILE as f64;
        let origin = self.terrain.origin_m;
        let tiles = Some(([0, 0], [self.ntx as i64, self.nty as i64]));
        let mut blades = BladeWalker::idle();
        dda(o, d, inv_d, ta, tb, origin, tile_m, 1.0 / tile_m, tiles, |tx, ty, t0, t1| {
            let low = fmin(o[2] + d[2] * t0, o[2] + d[2] * t1);
            if low > self.tile_top[ty as usize * self.ntx + tx as usize] {
                return None;
            }
            let lo = [tx * TILE as i64, ty * TILE as i64];
            let hi = [((tx + 1) * TILE as i64).min(self.ncx as i64), ((ty + 1) * TILE as i64).min(self.ncy as i64)];
            dda(o, d, inv_d, t0, t1, origin, cell, self.inv_cell, Some((lo, hi)), |ix, iy, c0, c1| {
                self.cell(o, d, inv_d, &mut blades, ix as usize, iy as usize, c0, c1)
            })
        })
    }

    /// The first hit inside cell `(ix, iy)` for `t` in `[c0, c1]`.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn cell(
        &self,
        o: [f64; 3],
        d: [f64; 3],
        inv_d: [f64; 2],
        blades: &mut BladeWalker,
        ix: usize,
        iy: usize,
        c0: f64,
        c1: f64,
    ) -> Option<FieldHit> {
        let low = fmin(o[2] + d[2] * c0, o[2] + d[2] * c1);
        if low > self.cell_top[iy * self.ncx + ix] {
            return None;
        }
        let [h00, h10, h01, h11] = self.terrain.cell_corner_heights_m(ix, iy);
        let class = self.terrain.surface[iy * self.ncx + ix];
        let veg = class.vegetation_height_m();
        let cell = self.terrain.cell_m;
        let xc = self.terrain.origin_m[0] + ix as f64 * cell;
        let yc = self.terrain.origin_m[1] + iy as f64 * cell;
        // Local cell coordinates u, v in [0, 1] are affine in t; so is s = u + v - 1, whose sign
        // picks the triangle, and so is the height of either triangle's plane.
        let u0 = (o[0] - xc) * self.inv_cell;
        let v0 = (o[1] - yc) * self.inv_cell;
        let (du, dv) = (d[0] * self.inv_cell, d[1] * self.inv_cell);
        let s_at = |t: f64| (u0 + v0 - 1.0) + (du + dv) * t;
        let (s0, s1) = (s_at(c0), s_at(c1));
        let mut cuts = [c0, c1, c1];
        let mut pieces = 1;
        if (s0 < 0.0 && s1 > 0.0) || (s0 > 0.0 && s1 < 0.0) {
            cuts[1] = (c0 + (c1 - c0) * s0 / (s0 - s1)).clamp(c0, c1);
            pieces = 2;
        }
        // The exact ground crossing, and the height above the ground at the entry and at the
        // crossing (or the exit).
        let mut g_entry = f64::NAN;
        let mut g_end = f64::NAN;
        let mut ground = None;
        for k in 0..pieces {
            let (sa, sb) = (cuts[k], cuts[k + 1]);
            let first = s_at(0.5 * (sa + sb)) <= 0.0;
            // Plane height h = a + b t along the ray and its gradient (per cell).
            let (a, b, gx, gy) = if first {
                let (ex, ey) = (h10 - h00, h01 - h00);
                (h00 + ex * u0 + ey * v0, ex * du + ey * dv, ex, ey)
            } else {
                let (ex, ey) = (h11 - h01, h11 - h10);
                (h11 + ex * (u0 - 1.0) + ey * (v0 - 1.0), ex * du + ey * dv, ex, ey)
            };
            let ga = (o[2] - a) + (d[2] - b) * sa;
            let gb = (o[2] - a) + (d[2] - b) * sb;
            if k == 0 {
                g_entry = ga;
            }
            g_end = gb;
            // A crossing of the surface either way (parry's triangles are two-sided); a ray
            // that enters the footprint under the ground and stays there sees nothing. The
            // tolerance catches a crossing that rounding moved onto a cell boundary.
            let t = if (-GROUND_EPS_M..=0.0).contains(&ga) {
                sa
            } else if (ga > 0.0 && gb <= 0.0) || (ga < 0.0 && gb >= 0.0) {
                sa + (sb - sa) * ga / (ga - gb)
            } else {
                continue;
            };
            g_end = 0.0;
            let (gx, gy) = (gx * self.inv_cell, gy * self.inv_cell);
            let n = (gx * gx + gy * gy + 1.0).sqrt();
            ground = Some((t, [-gx / n, -gy / n, 1.0 / n]));
            break;
        }
        let end = ground.map_or(c1, |(t, _)| t);
        if veg > 0.0 && end > c0 {
            // Blades stand on the straight line between the ground under the entry and under the
            // end (the surface's kink at the diagonal is ignored for blade heights only).
            if let Some(hit) = self.grass(o, d, inv_d, blades, class, veg, [c0, end], g_entry, g_end) {
                return Some(hit);
            }
        }
        ground.map(|(t, normal)| FieldHit::Ground { t, normal })
    }

    /// The first blade hit for `t` in `[sa, sb]`, a sub-segment on which the height above the
    /// ground is affine, `ga` at `sa` and `gb` at `sb`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn grass(
        &self,
        o: [f64; 3],
        d: [f64; 3],
        inv_d: [f64; 2],
        blades: &mut BladeWalker,
        class: SurfaceClass,
        veg: f64,
        [sa, sb]: [f64; 2],
        ga: f64,
        gb: f64,
    ) -> Option<FieldHit> {
        let slope = (gb - ga) / (sb - sa);
        let g_at = |t: f64| ga + slope * (t - sa);
        // The part of [sa, sb] inside the vegetation: 0 <= g < veg.
        let (mut va, mut vb) = (sa, sb);
        if slope == 0.0 {
            if !(0.0..veg).contains(&ga) {
                return None;
            }
        } else {
            let (t_top, t_ground) = (sa + (veg - ga) / slope, sa - ga / slope);
            if slope > 0.0 {
                va = fmax(va, t_ground);
                vb = fmin(vb, t_top);
            } else {
                va = fmax(va, t_top);
                vb = fmin(vb, t_ground);
            }
        }
        if va >= vb || va.is_nan() || vb.is_nan() {
            return None;
        }
        let p = self.blade_p[usize::from(class.code())];
        let salt = self.seed ^ u64::from(class.code());
        blades.walk(o, d, inv_d, va, vb, |bx, by, b0, b1| {
            let h = hash2(salt, bx, by);
            if h >= p {
                return None;
            }
            let blade_top = veg * (BLADE_MIN_HEIGHT + (1.0 - BLADE_MIN_HEIGHT) * unit(h.rotate_left(21)));
            let t = if g_at(b0) < blade_top {
                b0
            } else if g_at(b1) < blade_top {
                b0 + (blade_top - g_at(b0)) / slope
            } else {
                return None;
            };
            let t = t.clamp(b0, b1);
            Some(FieldHit::Grass {
                t,
                class,
                blade_u: unit(h.rotate_left(42)),
                height_fraction: (g_at(t) / veg).clamp(0.0, 1.0),
            })
        })
    }
}
