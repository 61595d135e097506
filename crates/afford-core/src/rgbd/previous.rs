//! The renderer as it was before the per-row kernels of [`super::render`] (issue 11's frame
//! time), kept verbatim as their twin: `tests/rgbd.rs` checks that the two give the same bits
//! on every pixel and channel of random scenes, and the `rgbd` bench times both in one run.
//! Not used by any render.

use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;

use super::cast::{cast_reference, parts};
use super::effects::KinectEffects;
use super::frame::RgbdFrame;
use super::intrinsics::Intrinsics;
use super::light::{checked_albedo, luminance};
use super::pose::CameraPose;
use super::render::{
    box_rect, overlap, screen_rect, shade_pixel, to_bytes, ExactImage, FramePart, RenderOptions, RenderPath, HIT_FLOOR,
    HIT_NOTHING, ROWS_PER_BAND,
};
use crate::error::CoreError;
use crate::geometry::CastScene;
use crate::scanner::noise::row_rng;
use crate::scene::NoiseCell;
use crate::scene::Scene;

/// Casts and shades every pixel (the twin of [`super::render::render_exact`]). `want_incidence`: fill `incidence_rad` (else it stays empty);
/// `want_luminance`: fill `albedo_luminance` (else empty).
pub(crate) fn render_exact_previous(
    intr: &Intrinsics,
    pose: &CameraPose,
    scene: &Scene,
    options: &RenderOptions,
    want_incidence: bool,
    want_luminance: bool,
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

/// The twin of [`super::render::kinect_frame`]: `effects` applied to the exact image, row `v` drawing from ChaCha8
/// stream `v` of `seed` (a Gaussian for every pixel that hits a surface when depth noise is on,
/// then a uniform for each edge or black pixel), so frames are bit-identical at any thread count.
pub(crate) fn kinect_frame_previous(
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
    let fraction = effects.edge_jump_fraction;
    let quantiser = effects.quantiser(intr.fx);
    let exact_depth = &exact.depth_m;
    depth_m.par_chunks_mut(w).zip(valid.par_chunks_mut(w)).enumerate().for_each(|(v, (depth_row, valid_row))| {
        let mut rng = row_rng(seed, v as u64);
        let row = &exact_depth[v * w..(v + 1) * w];
        // The rows above and below (the image's own row stands in at its border: no jump).
        let up = if v > 0 { &exact_depth[(v - 1) * w..v * w] } else { row };
        let down = if v + 1 < h { &exact_depth[(v + 1) * w..(v + 2) * w] } else { row };
        let luminance = exact.albedo_luminance.get(v * w..(v + 1) * w);
        let incidence = exact.incidence_rad.get(v * w..(v + 1) * w);
        for u in 0..w {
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
                && ((u > 0 && jumps(row[u - 1])) || (u + 1 < w && jumps(row[u + 1])) || jumps(up[u]) || jumps(down[u]))
            {
                effects.edge_dropout
            } else {
                0.0
            };
            let p_black =
                if effects.black_dropout > 0.0 && luminance.is_some_and(|l| f64::from(l[u]) < effects.black_albedo) {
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
