//! The Kinect's effects pass and the colour camera's frame as they were before the effects
//! pass worked in place and quantised by look-up (`render.rs`): kept verbatim as the twin that
//! `tests/rgbd.rs` compares the renderer with bit for bit, and that the `rgbd` bench times
//! beside it. Not for use: [`super::KinectCamera::render_previous`] is doc-hidden.

use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;

use super::effects::KinectEffects;
use super::frame::RgbdFrame;
use super::intrinsics::Intrinsics;
use super::pose::CameraPose;
use super::render::ExactImage;
use crate::scanner::noise::row_rng;

/// A colour camera's frame: exact depth wherever a ray hits a surface in front of it.
pub(crate) fn exact_frame_previous(intr: &Intrinsics, pose: &CameraPose, exact: ExactImage) -> RgbdFrame {
    let valid: Vec<bool> = exact.depth_m.iter().map(|&z| z.is_finite() && z > 0.0).collect();
    let depth_m = exact.depth_m.iter().zip(&valid).map(|(&z, &ok)| if ok { z } else { f32::NAN }).collect();
    RgbdFrame { intrinsics: *intr, pose: *pose, depth_m, rgb: exact.rgb, object_index: exact.code, valid }
}

/// The Kinect's frame: `effects` applied to the exact image, row `v` drawing from ChaCha8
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
            measured = quantiser.quantise_m_previous(measured);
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
