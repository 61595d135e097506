//! The renderer shared by both cameras: ray casting (a fast analytic path over per-part screen
//! rectangles, or the parry reference), shading, and the Kinect's depth effects.

use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;

use super::cast::{cast_reference, parts, Part};
use super::effects::KinectEffects;
use super::frame::RgbdFrame;
use super::intrinsics::Intrinsics;
use super::light::{checked_albedo, luminance, Light, FLOOR_ALBEDO};
use super::pose::CameraPose;
use crate::error::CoreError;
use crate::geometry::CastScene;
use crate::scanner::noise::row_rng;
use crate::scene::Scene;

/// `object_index` of a pixel that sees the floor (the ground plane z = 0, part of every render).
pub const HIT_FLOOR: i32 = -1;
/// `object_index` of a pixel whose ray hits nothing (it looks above the horizon).
pub const HIT_NOTHING: i32 = -2;

/// Rows per parallel work item (as the scanner's bands).
const ROWS_PER_BAND: usize = 16;

/// Which ray caster renders a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RenderPath {
    /// Analytic intersections, each part only over the pixel rectangle its bounding sphere
    /// projects to.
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
    /// Albedo luminance of the surface hit (black-surface dropouts).
    pub(crate) albedo_luminance: Vec<f32>,
    /// Angle between the surface normal and the ray (rad), where the noise model needs it.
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
    let rgb = albedo.map(|a| ((a * shade).clamp(0.0, 1.0) * 255.0).round() as u8);
    let incidence = if want_normal {
        let n = (d_world[0] * d_world[0] + d_world[1] * d_world[1] + d_world[2] * d_world[2]).sqrt();
        let cos = (normal[0] * d_world[0] + normal[1] * d_world[1] + normal[2] * d_world[2]).abs() / n;
        cos.clamp(0.0, 1.0).acos() as f32
    } else {
        f32::NAN
    };
    (rgb, luminance(albedo) as f32, incidence)
}

/// Casts and shades every pixel.
pub(crate) fn render_exact(
    intr: &Intrinsics,
    pose: &CameraPose,
    scene: &Scene,
    options: &RenderOptions,
    want_incidence: bool,
) -> Result<ExactImage, CoreError> {
    intr.validate()?;
    let light = options.light.validated()?;
    let floor_albedo = checked_albedo("floor_albedo", options.floor_albedo)?;
    let (w, h) = (intr.width, intr.height);
    let n = w * h;
    let cast_scene = CastScene::new(scene);
    let parts = parts(&cast_scene);
    let r = pose.rotation();
    let origin = pose.position_m();
    let columns = [[r[0][0], r[1][0], r[2][0]], [r[0][1], r[1][1], r[2][1]], [r[0][2], r[1][2], r[2][2]]];
    let a: Vec<f64> = (0..w).map(|u| (u as f64 - intr.cx) / intr.fx).collect();
    let b: Vec<f64> = (0..h).map(|v| (v as f64 - intr.cy) / intr.fy).collect();
    let frame_parts: Vec<FramePart> = parts
        .iter()
        .map(|p| FramePart {
            rect: screen_rect(intr, pose.to_camera(p.inner.bound_center_m), p.inner.bound_radius_m),
            origin: p.local_point(origin),
            e: [p.local_direction(columns[0]), p.local_direction(columns[1]), p.local_direction(columns[2])],
        })
        .collect();
    let reference = options.path == RenderPath::Reference;
    let want_normal = want_incidence || light.diffuse > 0.0;

    let mut out = ExactImage {
        depth_m: vec![f32::INFINITY; n],
        code: vec![HIT_NOTHING; n],
        rgb: vec![[0; 3]; n],
        albedo_luminance: vec![f32::NAN; n],
        incidence_rad: vec![f32::NAN; n],
    };
    let band_len = ROWS_PER_BAND * w;
    out.depth_m
        .par_chunks_mut(band_len)
        .zip(out.code.par_chunks_mut(band_len))
        .zip(out.rgb.par_chunks_mut(band_len))
        .zip(out.albedo_luminance.par_chunks_mut(band_len))
        .zip(out.incidence_rad.par_chunks_mut(band_len))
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
                    let v = row0 + k;
                    for u in 0..w {
                        let dz = dir(u, v)[2];
                        let t = if origin[2] <= 0.0 {
                            0.0
                        } else if dz < 0.0 {
                            -origin[2] / dz
                        } else {
                            f64::INFINITY
                        };
                        if t.is_finite() {
                            t_buf[k * w + u] = t;
                            code[k * w + u] = HIT_FLOOR;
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
                        for u in c0..c1 {
                            let au = a[u];
                            let d = [fp.e[0][0] * au + base[0], fp.e[0][1] * au + base[1], fp.e[0][2] * au + base[2]];
                            let t = part.cast_local(fp.origin, d);
                            if t < t_buf[k + u] {
                                t_buf[k + u] = t;
                                code[k + u] = i as i32;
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
            for k in 0..rows {
                for (u, &au) in a.iter().enumerate() {
                    let i = k * w + u;
                    let t = t_buf[i];
                    depth[i] = t as f32;
                    let v = row0 + k;
                    let (c, l, th) = shade_pixel(
                        &light,
                        floor_albedo,
                        &parts,
                        &frame_parts,
                        code[i],
                        dir(u, v),
                        (au, b[v]),
                        t,
                        want_normal,
                    );
                    rgb[i] = c;
                    lum[i] = l;
                    incidence[i] = th;
                    // Part index to object index (a compound's parts share one).
                    if code[i] >= 0 {
                        code[i] = parts[code[i] as usize].object() as i32;
                    }
                }
            }
        });
    Ok(out)
}

/// True when pixel `i`'s exact depth jumps against a 4-neighbour (or a neighbour sees nothing).
fn is_depth_edge(depth: &[f32], w: usize, h: usize, u: usize, v: usize, fraction: f64) -> bool {
    let z = f64::from(depth[v * w + u]);
    let jumps = |uu: usize, vv: usize| {
        let zn = f64::from(depth[vv * w + uu]);
        !zn.is_finite() || (z - zn).abs() > fraction * z.min(zn)
    };
    (u > 0 && jumps(u - 1, v))
        || (u + 1 < w && jumps(u + 1, v))
        || (v > 0 && jumps(u, v - 1))
        || (v + 1 < h && jumps(u, v + 1))
}

/// A colour camera's frame: exact depth wherever a ray hits a surface in front of it.
pub(crate) fn exact_frame(intr: &Intrinsics, pose: &CameraPose, exact: ExactImage) -> RgbdFrame {
    let valid: Vec<bool> = exact.depth_m.iter().map(|&z| z.is_finite() && z > 0.0).collect();
    let depth_m = exact.depth_m.iter().zip(&valid).map(|(&z, &ok)| if ok { z } else { f32::NAN }).collect();
    RgbdFrame { intrinsics: *intr, pose: *pose, depth_m, rgb: exact.rgb, object_index: exact.code, valid }
}

/// The Kinect's frame: `effects` applied to the exact image, row `v` drawing from ChaCha8
/// stream `v` of `seed` (a Gaussian for every pixel that hits a surface when depth noise is on,
/// then a uniform for each edge or black pixel), so frames are bit-identical at any thread count.
pub(crate) fn kinect_frame(
    intr: &Intrinsics,
    pose: &CameraPose,
    exact: ExactImage,
    effects: &KinectEffects,
    seed: u64,
) -> RgbdFrame {
    let (w, h) = (intr.width, intr.height);
    let mut depth_m = vec![f32::NAN; w * h];
    let mut valid = vec![false; w * h];
    let noisy = !matches!(effects.depth_noise, super::effects::DepthNoise::Off);
    depth_m.par_chunks_mut(w).zip(valid.par_chunks_mut(w)).enumerate().for_each(|(v, (depth_row, valid_row))| {
        let mut rng = row_rng(seed, v as u64);
        for u in 0..w {
            let i = v * w + u;
            let z = f64::from(exact.depth_m[i]);
            if !(z.is_finite() && z > 0.0) {
                continue;
            }
            let mut measured = z;
            if noisy {
                let g: f64 = rng.sample(StandardNormal);
                measured += effects.depth_sigma_m(z, f64::from(exact.incidence_rad[i])) * g;
            }
            measured = effects.quantise_m(measured, intr.fx);
            if !(measured > 0.0 && measured >= effects.min_depth_m && measured <= effects.max_depth_m) {
                continue;
            }
            let p_edge = if effects.edge_dropout > 0.0
                && is_depth_edge(&exact.depth_m, w, h, u, v, effects.edge_jump_fraction)
            {
                effects.edge_dropout
            } else {
                0.0
            };
            let p_black = if effects.black_dropout > 0.0 && f64::from(exact.albedo_luminance[i]) < effects.black_albedo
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
    });
    RgbdFrame { intrinsics: *intr, pose: *pose, depth_m, rgb: exact.rgb, object_index: exact.code, valid }
}
