//! The renderer shared by both cameras: ray casting (a fast analytic path over per-part screen
//! rectangles, or the parry reference), shading, and the Kinect's depth effects.

use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;

use super::cast::{cast_reference, parts, Part};
use super::effects::{round_byte, KinectEffects};
use super::frame::RgbdFrame;
use super::intrinsics::Intrinsics;
use super::light::{checked_albedo, luminance, Light, FLOOR_ALBEDO};
use super::pose::CameraPose;
use crate::error::CoreError;
use crate::geometry::CastScene;
use crate::scanner::noise::row_rng;
use crate::scene::{Appearance, NoiseCell, Scene, Texture};

/// `object_index` of a pixel that sees the floor (the ground plane z = 0, part of every render).
pub const HIT_FLOOR: i32 = -1;
/// `object_index` of a pixel whose ray hits nothing (it looks above the horizon).
pub const HIT_NOTHING: i32 = -2;

/// Rows per parallel work item (as the scanner's bands).
const ROWS_PER_BAND: usize = 16;

/// Which ray caster renders a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RenderPath {
    /// Analytic intersections, each part only over the pixel rectangle its bounding sphere and
    /// its local bounding box project to.
    #[default]
    Fast,
    /// One parry ray per pixel against every object and the ground half-space: slow and
    /// obviously right; the fast path is tested against it.
    Reference,
}

/// What a render sees besides the scene and the pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// The light (default: uniform illumination).
    pub light: Light,
    /// Albedo of the floor, the plane z = 0 (linear RGB in [0, 1]).
    pub floor_albedo: [f64; 3],
    /// Root seed of the Kinect's noise and dropouts (row `v` draws from ChaCha8 stream `v`).
    pub seed: u64,
    /// The ray caster.
    pub path: RenderPath,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions { light: Light::default(), floor_albedo: FLOOR_ALBEDO, seed: 0, path: RenderPath::Fast }
    }
}

/// The exact image: what each pixel's ray hits, before any sensor effect.
pub(crate) struct ExactImage {
    /// Depth along the optical axis (m); infinite where nothing is hit.
    pub(crate) depth_m: Vec<f32>,
    pub(crate) code: Vec<i32>,
    pub(crate) rgb: Vec<[u8; 3]>,
    /// Albedo luminance of the surface hit (black-surface dropouts); empty when not asked for.
    pub(crate) albedo_luminance: Vec<f32>,
    /// Angle between the surface normal and the ray (rad), where the noise model needs it;
    /// empty when not asked for.
    pub(crate) incidence_rad: Vec<f32>,
}

/// The half-open pixel rectangle `(col0, col1, row0, row1)` that contains every pixel whose
/// ray can meet a sphere of radius `r` about camera-frame centre `c`, or `None` when the sphere
/// is behind the camera. The sphere's silhouette spans the slopes `x / z` of the planes through
/// the camera's y axis tangent to it: `s = (c_x c_z +- r sqrt(c_x^2 + c_z^2 - r^2)) / (c_z^2 - r^2)`
/// (and likewise in y), widened by a pixel against rounding.
fn screen_rect(intr: &Intrinsics, c: [f64; 3], r: f64) -> Option<(usize, usize, usize, usize)> {
    let (w, h) = (intr.width, intr.height);
    let r = r * (1.0 + 1e-9) + 1e-9;
    if c[2] + r <= 0.0 {
        return None;
    }
    if c[2] - r <= 1e-9 {
        return Some((0, w, 0, h));
    }
    let span = |x: f64, f: f64, centre: f64, n: usize| -> Option<(usize, usize)> {
        let den = c[2] * c[2] - r * r;
        let root = r * (x * x + c[2] * c[2] - r * r).sqrt();
        let lo = centre + f * (x * c[2] - root) / den;
        let hi = centre + f * (x * c[2] + root) / den;
        let first = (lo.floor() - 1.0).max(0.0);
        let last = (hi.ceil() + 1.0).min(n as f64 - 1.0);
        (first <= last).then_some((first as usize, last as usize + 1))
    };
    let (c0, c1) = span(c[0], intr.fx, intr.cx, w)?;
    let (r0, r1) = span(c[1], intr.fy, intr.cy, h)?;
    Some((c0, c1, r0, r1))
}

/// A part ready for one frame: its rectangle, the camera origin in its frame and its local
/// ray basis (`d_local = e0 a_u + e1 b_v + e2` for pixel `(u, v)`, `a_u = (u - cx) / fx`,
/// `b_v = (v - cy) / fy`; `t` along it is the depth along the optical axis).
struct FramePart {
    /// `None`: the part is behind the camera.
    rect: Option<(usize, usize, usize, usize)>,
    origin: [f64; 3],
    e: [[f64; 3]; 3],
    /// A box's slab numerators `(-h - o, h - o)` (per axis, local frame): its fast cast.
    slabs: Option<([f64; 3], [f64; 3])>,
    /// The part's bytes and albedo luminance when they are the same all over it (no texture,
    /// no directional light).
    flat: Option<([u8; 3], f32)>,
}

impl FramePart {
    /// The local ray of the pixel with `a_u`, `b_v`.
    #[inline]
    fn direction(&self, a_u: f64, b_v: f64) -> [f64; 3] {
        let e = &self.e;
        [
            e[0][0] * a_u + e[1][0] * b_v + e[2][0],
            e[0][1] * a_u + e[1][1] * b_v + e[2][1],
            e[0][2] * a_u + e[1][2] * b_v + e[2][2],
        ]
    }
}

#[allow(clippy::too_many_arguments)]
fn shade_pixel(
    light: &Light,
    floor_albedo: [f64; 3],
    parts: &[Part],
    frame_parts: &[FramePart],
    code: i32,
    d_world: [f64; 3],
    (a_u, b_v): (f64, f64),
    t: f64,
    want_normal: bool,
) -> ([u8; 3], f32, f32) {
    if code == HIT_NOTHING {
        return ([0, 0, 0], f32::NAN, f32::NAN);
    }
    let (albedo, normal) = if code == HIT_FLOOR {
        (floor_albedo, [0.0, 0.0, 1.0])
    } else {
        let part = &parts[code as usize];
        let fp = &frame_parts[code as usize];
        let (o, d) = (fp.origin, fp.direction(a_u, b_v));
        let p = [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
        let normal = if want_normal { part.normal_world(o, d) } else { [0.0, 0.0, 1.0] };
        (part.albedo(p), normal)
    };
    let shade = if want_normal { light.shade(normal) } else { light.ambient };
    let rgb = to_bytes(albedo, shade);
    let incidence = if want_normal {
        let n = (d_world[0] * d_world[0] + d_world[1] * d_world[1] + d_world[2] * d_world[2]).sqrt();
        let cos = (normal[0] * d_world[0] + normal[1] * d_world[1] + normal[2] * d_world[2]).abs() / n;
        cos.clamp(0.0, 1.0).acos() as f32
    } else {
        f32::NAN
    };
    (rgb, luminance(albedo) as f32, incidence)
}

/// The pixel rectangle (as [`screen_rect`]) of the part's local bounding box: the convex hull
/// of its eight projected corners bounds every pixel whose ray can meet the part, far tighter
/// than the sphere for flat or long parts (a table top, its legs). `None` when a corner is not
/// in front of the camera (the projection does not bound then; the caller keeps the sphere's).
fn box_rect(intr: &Intrinsics, pose: &CameraPose, part: &Part) -> Option<Option<(usize, usize, usize, usize)>> {
    let he = part.inner.primitive.half_extents_m();
    let (c, r) = (part.inner.center_m, &part.inner.rotation);
    let (mut u_lo, mut u_hi, mut v_lo, mut v_hi) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for corner in 0..8 {
        let s = [0, 1, 2].map(|k| if corner >> k & 1 == 1 { he[k] } else { -he[k] });
        let q = crate::scanner::rotate(r, s);
        let p = pose.to_camera([c[0] + q[0], c[1] + q[1], c[2] + q[2]]);
        if p[2].is_nan() || p[2] <= 1e-6 {
            return None;
        }
        let (u, v) = (intr.cx + intr.fx * p[0] / p[2], intr.cy + intr.fy * p[1] / p[2]);
        (u_lo, u_hi, v_lo, v_hi) = (u_lo.min(u), u_hi.max(u), v_lo.min(v), v_hi.max(v));
    }
    // Widened by a pixel against rounding, as the sphere's.
    let span = |lo: f64, hi: f64, n: usize| -> Option<(usize, usize)> {
        let first = (lo.floor() - 1.0).max(0.0);
        let last = (hi.ceil() + 1.0).min(n as f64 - 1.0);
        (first <= last).then_some((first as usize, last as usize + 1))
    };
    Some(match (span(u_lo, u_hi, intr.width), span(v_lo, v_hi, intr.height)) {
        (Some((c0, c1)), Some((r0, r1))) => Some((c0, c1, r0, r1)),
        _ => None,
    })
}

/// The smaller of two rectangles' overlap, `None` when either is empty or they do not meet.
fn overlap(
    a: Option<(usize, usize, usize, usize)>,
    b: Option<(usize, usize, usize, usize)>,
) -> Option<(usize, usize, usize, usize)> {
    let (a, b) = (a?, b?);
    let r = (a.0.max(b.0), a.1.min(b.1), a.2.max(b.2), a.3.min(b.3));
    (r.0 < r.1 && r.2 < r.3).then_some(r)
}

/// Entry `t` (in units of `d`, any length) of the ray `o + t d` into the box `|p_k| <= h_k`,
/// from the slab numerators `lo = -h - o` and `hi = h - o`: infinity on a miss, 0 from inside.
/// The slab test of the core's box span without normalising `d` first (no square root).
#[inline(always)]
fn box_entry(lo: &[f64; 3], hi: &[f64; 3], d: [f64; 3]) -> f64 {
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for ((&dk, &lo_k), &hi_k) in d.iter().zip(lo).zip(hi) {
        if dk == 0.0 {
            // Parallel to the slab: inside it or a miss.
            if lo_k > 0.0 || hi_k < 0.0 {
                return f64::INFINITY;
            }
            continue;
        }
        let inv = 1.0 / dk;
        let (a, b) = (lo_k * inv, hi_k * inv);
        let (near, far) = if a < b { (a, b) } else { (b, a) };
        if near > t0 {
            t0 = near;
        }
        if far < t1 {
            t1 = far;
        }
    }
    if t0 > t1 || t1 < 0.0 {
        f64::INFINITY
    } else if t0 >= 0.0 {
        t0
    } else {
        0.0
    }
}

/// Albedo times shade as 0-255 bytes.
#[inline(always)]
fn to_bytes(albedo: [f64; 3], shade: f64) -> [u8; 3] {
    albedo.map(|a| round_byte((a * shade).clamp(0.0, 1.0) * 255.0))
}

/// A lower bound of the albedo luminance anywhere on a surface of appearance `a` (every
/// texture mixes its colours or scales the base colour by at least `1 - amplitude`).
fn luminance_floor(a: &Appearance) -> f64 {
    match a.texture {
        Texture::Uniform => luminance(a.color),
        Texture::Stripes { color, .. } | Texture::Checker { color, .. } | Texture::LabelBand { color, .. } => {
            luminance(a.color).min(luminance(color))
        }
        Texture::Noise { amplitude, .. } => luminance(a.color.map(|c| c * (1.0 - amplitude))),
    }
}

/// True when some surface (a part or the floor) may read darker than `black_albedo`: only then
/// does the black-surface dropout need each pixel's luminance. The margin covers the f32
/// rounding of the stored luminance and the interpolation's last bits.
fn may_be_black(parts: &[Part], floor_albedo: [f64; 3], black_albedo: f64) -> bool {
    let dark = |l: f64| l * (1.0 - 1e-6) - 1e-9 < black_albedo;
    dark(luminance(floor_albedo)) || parts.iter().any(|p| dark(luminance_floor(&p.inner.appearance)))
}

/// Casts and shades every pixel. `want_incidence`: fill `incidence_rad` (else it stays empty);
/// `black_albedo`: fill `albedo_luminance` when some surface may be darker than it (else, and
/// for `None`, it stays empty: no pixel could read black).
pub(crate) fn render_exact(
    intr: &Intrinsics,
    pose: &CameraPose,
    scene: &Scene,
    options: &RenderOptions,
    want_incidence: bool,
    black_albedo: Option<f64>,
) -> Result<ExactImage, CoreError> {
    intr.validate()?;
    let light = options.light.validated()?;
    let floor_albedo = checked_albedo("floor_albedo", options.floor_albedo)?;
    let (w, h) = (intr.width, intr.height);
    let n = w * h;
    let cast_scene = CastScene::new(scene);
    let parts = parts(&cast_scene);
    let want_luminance = black_albedo.is_some_and(|b| may_be_black(&parts, floor_albedo, b));
    let r = pose.rotation();
    let origin = pose.position_m();
    let columns = [[r[0][0], r[1][0], r[2][0]], [r[0][1], r[1][1], r[2][1]], [r[0][2], r[1][2], r[2][2]]];
    let a: Vec<f64> = (0..w).map(|u| (u as f64 - intr.cx) / intr.fx).collect();
    let b: Vec<f64> = (0..h).map(|v| (v as f64 - intr.cy) / intr.fy).collect();
    let want_normal = want_incidence || light.diffuse > 0.0;
    let frame_parts: Vec<FramePart> = parts
        .iter()
        .map(|p| {
            let sphere = screen_rect(intr, pose.to_camera(p.inner.bound_center_m), p.inner.bound_radius_m);
            let rect = match box_rect(intr, pose, p) {
                Some(tight) => overlap(sphere, tight),
                None => sphere,
            };
            let origin = p.local_point(origin);
            let slabs = match p.inner.primitive {
                crate::geometry::Primitive::Box { half_m: hm } => {
                    Some(([0, 1, 2].map(|k| -hm[k] - origin[k]), [0, 1, 2].map(|k| hm[k] - origin[k])))
                }
                _ => None,
            };
            let ap = &p.inner.appearance;
            let flat = (!want_normal && ap.is_uniform())
                .then(|| (to_bytes(ap.color, light.ambient), luminance(ap.color) as f32));
            FramePart {
                rect,
                origin,
                e: [p.local_direction(columns[0]), p.local_direction(columns[1]), p.local_direction(columns[2])],
                slabs,
                flat,
            }
        })
        .collect();
    let reference = options.path == RenderPath::Reference;
    // The floor's colour is one colour: its normal is the same everywhere.
    let floor_flat = (to_bytes(floor_albedo, light.shade([0.0, 0.0, 1.0])), luminance(floor_albedo) as f32);

    // Unwanted outputs stay empty; their bands get a one-element stand-in (never read).
    let band_len = ROWS_PER_BAND * w;
    let bands = n.div_ceil(band_len);
    let sized = |wanted: bool| if wanted { vec![f32::NAN; n] } else { vec![f32::NAN; bands] };
    let chunk = |wanted: bool| if wanted { band_len } else { 1 };
    let mut out = ExactImage {
        depth_m: vec![f32::INFINITY; n],
        code: vec![HIT_NOTHING; n],
        rgb: vec![[0; 3]; n],
        albedo_luminance: sized(want_luminance),
        incidence_rad: sized(want_incidence),
    };
    out.depth_m
        .par_chunks_mut(band_len)
        .zip(out.code.par_chunks_mut(band_len))
        .zip(out.rgb.par_chunks_mut(band_len))
        .zip(out.albedo_luminance.par_chunks_mut(chunk(want_luminance)))
        .zip(out.incidence_rad.par_chunks_mut(chunk(want_incidence)))
        .enumerate()
        .for_each(|(band, ((((depth, code), rgb), lum), incidence))| {
            let row0 = band * ROWS_PER_BAND;
            let rows = depth.len() / w;
            let mut t_buf = vec![f64::INFINITY; depth.len()];
            let dir = |u: usize, v: usize| -> [f64; 3] {
                let (au, bv) = (a[u], b[v]);
                [
                    columns[0][0] * au + columns[1][0] * bv + columns[2][0],
                    columns[0][1] * au + columns[1][1] * bv + columns[2][1],
                    columns[0][2] * au + columns[1][2] * bv + columns[2][2],
                ]
            };
            if !reference {
                // The floor: solid half-space z <= 0, as parry's (0 from inside).
                for k in 0..rows {
                    let (row_t, row_code) = (&mut t_buf[k * w..(k + 1) * w], &mut code[k * w..(k + 1) * w]);
                    if origin[2] <= 0.0 {
                        row_t.fill(0.0);
                        row_code.fill(HIT_FLOOR);
                        continue;
                    }
                    let bz = columns[1][2] * b[row0 + k];
                    for ((t_out, code_out), &au) in row_t.iter_mut().zip(row_code.iter_mut()).zip(&a) {
                        let dz = columns[0][2] * au + bz + columns[2][2];
                        if dz < 0.0 {
                            let t = -origin[2] / dz;
                            if t.is_finite() {
                                *t_out = t;
                                *code_out = HIT_FLOOR;
                            }
                        }
                    }
                }
                for (i, (part, fp)) in parts.iter().zip(&frame_parts).enumerate() {
                    let Some((c0, c1, r0, r1)) = fp.rect else { continue };
                    let (r0, r1) = (r0.max(row0), r1.min(row0 + rows));
                    for (v, &bv) in b.iter().enumerate().take(r1).skip(r0) {
                        let base =
                            [fp.e[1][0] * bv + fp.e[2][0], fp.e[1][1] * bv + fp.e[2][1], fp.e[1][2] * bv + fp.e[2][2]];
                        let k = (v - row0) * w;
                        let (row_t, row_code) = (&mut t_buf[k + c0..k + c1], &mut code[k + c0..k + c1]);
                        let cols = &a[c0..c1];
                        let ray =
                            |au: f64| [fp.e[0][0] * au + base[0], fp.e[0][1] * au + base[1], fp.e[0][2] * au + base[2]];
                        match &fp.slabs {
                            Some((lo, hi)) => {
                                for ((t_out, code_out), &au) in row_t.iter_mut().zip(row_code.iter_mut()).zip(cols) {
                                    let t = box_entry(lo, hi, ray(au));
                                    if t < *t_out {
                                        *t_out = t;
                                        *code_out = i as i32;
                                    }
                                }
                            }
                            None => {
                                for ((t_out, code_out), &au) in row_t.iter_mut().zip(row_code.iter_mut()).zip(cols) {
                                    let t = part.cast_local(fp.origin, ray(au));
                                    if t < *t_out {
                                        *t_out = t;
                                        *code_out = i as i32;
                                    }
                                }
                            }
                        }
                    }
                }
            } else {
                for k in 0..rows {
                    for u in 0..w {
                        let d = dir(u, row0 + k);
                        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                        if let Some((t, c)) = cast_reference(&cast_scene, origin, d.map(|x| x / len)) {
                            // Unit-ray distance to depth: the unnormalised ray has depth 1 per unit t.
                            t_buf[k * w + u] = t / len;
                            code[k * w + u] = c;
                        }
                    }
                }
            }
            for (out, &t) in depth.iter_mut().zip(&t_buf) {
                *out = t as f32;
            }
            let (want_lum, want_inc) = (lum.len() == depth.len(), incidence.len() == depth.len());
            // One noise-lattice cell per part: consecutive pixels of a surface share it.
            let mut cells = vec![NoiseCell::default(); parts.len()];
            for k in 0..rows {
                let v = row0 + k;
                for (u, &au) in a.iter().enumerate() {
                    let i = k * w + u;
                    let c = code[i];
                    if c == HIT_NOTHING {
                        continue; // black, NaN luminance and incidence: as allocated
                    }
                    let t = t_buf[i];
                    if want_normal {
                        let (rgb_i, l, th) = shade_pixel(
                            &light,
                            floor_albedo,
                            &parts,
                            &frame_parts,
                            c,
                            dir(u, v),
                            (au, b[v]),
                            t,
                            want_normal,
                        );
                        rgb[i] = rgb_i;
                        if want_lum {
                            lum[i] = l;
                        }
                        if want_inc {
                            incidence[i] = th;
                        }
                    } else {
                        let (rgb_i, l) = if c == HIT_FLOOR {
                            floor_flat
                        } else {
                            let fp = &frame_parts[c as usize];
                            match fp.flat {
                                Some(flat) => flat,
                                None => {
                                    let (o, d) = (fp.origin, fp.direction(au, b[v]));
                                    let p = [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
                                    let albedo =
                                        parts[c as usize].inner.appearance.albedo_rgb_cached(p, &mut cells[c as usize]);
                                    (to_bytes(albedo, light.ambient), luminance(albedo) as f32)
                                }
                            }
                        };
                        rgb[i] = rgb_i;
                        if want_lum {
                            lum[i] = l;
                        }
                    }
                    // Part index to object index (a compound's parts share one).
                    if c >= 0 {
                        code[i] = parts[c as usize].object() as i32;
                    }
                }
            }
        });
    if !want_luminance {
        out.albedo_luminance = Vec::new();
    }
    if !want_incidence {
        out.incidence_rad = Vec::new();
    }
    Ok(out)
}

/// A colour camera's frame: exact depth wherever a ray hits a surface in front of it (the exact
/// image's depth buffer becomes the frame's, NaN where not valid).
pub(crate) fn exact_frame(intr: &Intrinsics, pose: &CameraPose, exact: ExactImage) -> RgbdFrame {
    let mut depth_m = exact.depth_m;
    let valid: Vec<bool> = depth_m
        .iter_mut()
        .map(|z| {
            let ok = z.is_finite() && *z > 0.0;
            if !ok {
                *z = f32::NAN;
            }
            ok
        })
        .collect();
    RgbdFrame { intrinsics: *intr, pose: *pose, depth_m, rgb: exact.rgb, object_index: exact.code, valid }
}

/// The Kinect's frame: `effects` applied to the exact image, row `v` drawing from ChaCha8
/// stream `v` of `seed` (a Gaussian for every pixel that hits a surface when depth noise is on,
/// then a uniform for each edge or black pixel), so frames are bit-identical at any thread count.
///
/// The reading overwrites the exact depth in place (no second depth image): each band keeps a
/// copy of the exact row it is on and the one above, and reads the row below its last from a
/// copy made before any band ran.
pub(crate) fn kinect_frame(
    intr: &Intrinsics,
    pose: &CameraPose,
    exact: ExactImage,
    effects: &KinectEffects,
    seed: u64,
) -> RgbdFrame {
    let (w, h) = (intr.width, intr.height);
    let noisy = !matches!(effects.depth_noise, super::effects::DepthNoise::Off);
    let fraction = effects.edge_jump_fraction;
    let quantiser = effects.quantiser(intr.fx);
    let mut depth_m = exact.depth_m;
    let mut valid = vec![false; w * h];
    let band_len = ROWS_PER_BAND * w;
    // The exact rows just outside each band (above its first, below its last), copied before
    // the bands overwrite them; the image's own border row stands in at its border (no jump).
    let halos: Vec<(Vec<f32>, Vec<f32>)> = (0..h.div_ceil(ROWS_PER_BAND))
        .map(|band| {
            let (first, last) = (band * ROWS_PER_BAND, ((band + 1) * ROWS_PER_BAND).min(h) - 1);
            let above = first.saturating_sub(1);
            let below = (last + 1).min(h - 1);
            (depth_m[above * w..(above + 1) * w].to_vec(), depth_m[below * w..(below + 1) * w].to_vec())
        })
        .collect();
    let luminance_all = &exact.albedo_luminance;
    let incidence_all = &exact.incidence_rad;
    depth_m.par_chunks_mut(band_len).zip(valid.par_chunks_mut(band_len)).enumerate().for_each(
        |(band, (depth_band, valid_band))| {
            let rows = depth_band.len() / w;
            let row0 = band * ROWS_PER_BAND;
            let (halo_above, halo_below) = &halos[band];
            let mut row = vec![0.0f32; w];
            let mut up = halo_above.clone();
            for k in 0..rows {
                let v = row0 + k;
                row.copy_from_slice(&depth_band[k * w..(k + 1) * w]);
                if v == 0 {
                    up.copy_from_slice(&row);
                }
                let mut rng = row_rng(seed, v as u64);
                let luminance = luminance_all.get(v * w..(v + 1) * w);
                let incidence = incidence_all.get(v * w..(v + 1) * w);
                let (done, rest) = depth_band.split_at_mut((k + 1) * w);
                let depth_row = &mut done[k * w..];
                let down: &[f32] = if k + 1 < rows {
                    &rest[..w]
                } else if v + 1 < h {
                    halo_below
                } else {
                    &row
                };
                let valid_row = &mut valid_band[k * w..(k + 1) * w];
                for u in 0..w {
                    depth_row[u] = f32::NAN;
                    let z = f64::from(row[u]);
                    if !(z.is_finite() && z > 0.0) {
                        continue;
                    }
                    let mut measured = z;
                    if noisy {
                        let g: f64 = rng.sample(StandardNormal);
                        let theta = incidence.map_or(f64::NAN, |r| f64::from(r[u]));
                        measured += effects.depth_sigma_m(z, theta) * g;
                    }
                    measured = quantiser.quantise_m(measured);
                    if !(measured > 0.0 && measured >= effects.min_depth_m && measured <= effects.max_depth_m) {
                        continue;
                    }
                    // A depth edge: a 4-neighbour's exact depth jumps (or it sees nothing).
                    let jumps = |zn: f32| {
                        let zn = f64::from(zn);
                        !zn.is_finite() || (z - zn).abs() > fraction * z.min(zn)
                    };
                    let p_edge = if effects.edge_dropout > 0.0
                        && ((u > 0 && jumps(row[u - 1]))
                            || (u + 1 < w && jumps(row[u + 1]))
                            || jumps(up[u])
                            || jumps(down[u]))
                    {
                        effects.edge_dropout
                    } else {
                        0.0
                    };
                    let p_black = if effects.black_dropout > 0.0
                        && luminance.is_some_and(|l| f64::from(l[u]) < effects.black_albedo)
                    {
                        effects.black_dropout
                    } else {
                        0.0
                    };
                    if p_edge > 0.0 || p_black > 0.0 {
                        let x: f64 = rng.random();
                        if x >= (1.0 - p_edge) * (1.0 - p_black) {
                            continue;
                        }
                    }
                    depth_row[u] = measured as f32;
                    valid_row[u] = true;
                }
                std::mem::swap(&mut up, &mut row);
            }
        },
    );
    RgbdFrame { intrinsics: *intr, pose: *pose, depth_m, rgb: exact.rgb, object_index: exact.code, valid }
}
