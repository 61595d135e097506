//! [`Camera`] renders a [`Terrain`] into a [`CameraFrame`].

use rand::Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;

use super::config::CameraConfig;
use super::heightfield::{FieldHit, FieldTracer};
use super::obstacles::{pixel_boxes, PixelBox, PreparedObstacle};
use super::texture::{self, mix64};
use crate::error::{finite, CoreError};
use crate::scanner::noise::row_rng;
use crate::scanner::{compose, pinhole_directions, rotate, rotation_zyx, Rotation3};
use crate::terrain::{ObstacleKind, SurfaceClass, Terrain};

/// What a pixel's ray really hit. **For evaluation and figures only**: it is the simulator's
/// ground truth, never a sensor reading, and must not be fed to a learner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum PixelClass {
    /// Bare ground (also the ground seen between grass blades).
    Ground = 0,
    /// A tall-grass blade.
    TallGrass = 1,
    /// A dense-grass blade.
    DenseGrass = 2,
    /// A log.
    Log = 3,
    /// A tree trunk.
    Tree = 4,
    /// Nothing within `render_range_m` (or beyond the terrain's edge).
    Sky = 5,
}

impl PixelClass {
    /// All classes in code order.
    pub const ALL: [PixelClass; 6] = [
        PixelClass::Ground,
        PixelClass::TallGrass,
        PixelClass::DenseGrass,
        PixelClass::Log,
        PixelClass::Tree,
        PixelClass::Sky,
    ];

    /// The name used in Python and reports.
    pub fn name(self) -> &'static str {
        match self {
            PixelClass::Ground => "ground",
            PixelClass::TallGrass => "tall_grass",
            PixelClass::DenseGrass => "dense_grass",
            PixelClass::Log => "log",
            PixelClass::Tree => "tree",
            PixelClass::Sky => "sky",
        }
    }

    /// The `u8` code stored in [`CameraFrame::truth_class`].
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// One rendered frame: `height x width` pixels, row-major, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraFrame {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Optical centre in the world frame (m).
    pub origin_m: [f64; 3],
    /// Camera-to-world rotation (columns: optical axis, image left, image up).
    pub rotation: Rotation3,
    /// Measured (noisy) world-frame point per pixel (m); NaN where invalid.
    pub points_m: Vec<[f32; 3]>,
    /// `true` where the stereo-like sensor returned a point.
    pub valid: Vec<bool>,
    /// Measured range along the pixel's ray (m); NaN where invalid.
    pub range_m: Vec<f32>,
    /// Grey level in `[0, 1]` of every pixel, invalid ones included (no noise, no dropouts).
    pub grey: Vec<f32>,
    /// Measured point's `z` minus the terrain's (triangulated) ground height at its `(x, y)`
    /// (m); NaN where invalid. This combines the sensor reading with the simulator's exact
    /// ground model, standing in for the ground estimate a real robot would have; it is the
    /// height the patch features' height histogram is meant to use.
    pub height_above_ground_m: Vec<f32>,
    /// [`PixelClass`] code of what each ray really hit. **Ground truth, for evaluation and
    /// figures only; never an input to a learner.**
    pub truth_class: Vec<u8>,
}

/// The stereo-like range + grey camera of seed 003 (see [`CameraConfig`] for the model).
#[derive(Debug, Clone)]
pub struct Camera {
    config: CameraConfig,
    /// Unit ray directions in the camera frame, row-major.
    directions: Vec<[f64; 3]>,
}

/// A pixel before noise and dropouts.
#[derive(Debug, Clone, Copy)]
struct Pixel {
    /// True range (m), infinite for sky.
    range: f64,
    class: PixelClass,
    grey: f32,
}

impl Camera {
    /// A camera with a validated `config`.
    pub fn new(config: CameraConfig) -> Result<Self, CoreError> {
        config.validate()?;
        let directions = pinhole_directions(config.width, config.height, config.h_fov_rad);
        Ok(Camera { config, directions })
    }

    /// The configuration.
    pub fn config(&self) -> &CameraConfig {
        &self.config
    }

    /// Unit ray directions of every pixel in the camera frame (x optical axis, y left, z up).
    pub fn directions(&self) -> &[[f64; 3]] {
        &self.directions
    }

    /// Optical centre (world, m) and camera-to-world rotation for a robot base pose
    /// `(x, y, z, yaw, pitch, roll)` (m, rad; rotation `Rz(yaw) Ry(pitch) Rx(roll)`, positive
    /// pitch nose down), validated.
    pub fn camera_pose(&self, robot_pose: [f64; 6]) -> Result<([f64; 3], Rotation3), CoreError> {
        const NAMES: [&str; 6] = [
            "robot_pose[0] (x)",
            "robot_pose[1] (y)",
            "robot_pose[2] (z)",
            "robot_pose[3] (yaw)",
            "robot_pose[4] (pitch)",
            "robot_pose[5] (roll)",
        ];
        for (name, v) in NAMES.iter().zip(robot_pose) {
            finite(name, v)?;
        }
        for (k, name) in [(4, NAMES[4]), (5, NAMES[5])] {
            if robot_pose[k].abs() >= std::f64::consts::FRAC_PI_2 {
                return Err(CoreError::invalid(name, robot_pose[k], "must be in (-pi/2, pi/2)"));
            }
        }
        let [x, y, z, yaw, pitch, roll] = robot_pose;
        let base = rotation_zyx(yaw, pitch, roll);
        let c = &self.config;
        let mount = rotate(&base, [c.mount_forward_m, 0.0, c.mount_height_m]);
        let rotation = compose(&base, &rotation_zyx(0.0, c.mount_pitch_down_rad, 0.0));
        Ok(([x + mount[0], y + mount[1], z + mount[2]], rotation))
    }

    /// Renders `terrain` from `robot_pose` (see [`Camera::camera_pose`]). The noise and dropouts
    /// depend on `(config.seed, frame_index)` only: the same inputs give a bit-identical frame
    /// at any thread count; texture and grass depend on the world only.
    pub fn render(&self, terrain: &Terrain, robot_pose: [f64; 6], frame_index: u64) -> Result<CameraFrame, CoreError> {
        terrain.validate()?;
        let (origin, rotation) = self.camera_pose(robot_pose)?;
        let c = &self.config;
        let (w, h) = (c.width, c.height);
        let tracer = FieldTracer::new(terrain);
        let obstacles = PreparedObstacle::all(terrain);
        let boxes = pixel_boxes(&obstacles, origin, &rotation, c.focal_px(), w, h, c.render_range_m);

        // Pass 1: geometry and grey.
        let mut pixels = vec![Pixel { range: f64::INFINITY, class: PixelClass::Sky, grey: texture::SKY_GREY }; w * h];
        pixels.par_chunks_mut(w).enumerate().for_each(|(row, out)| {
            let in_row: Vec<&PixelBox> = boxes.iter().filter(|b| b.row0 <= row && row < b.row1).collect();
            for (col, px) in out.iter_mut().enumerate() {
                let d = rotate(&rotation, self.directions[row * w + col]);
                *px = self.trace(terrain, &tracer, &obstacles, &in_row, col, origin, d);
            }
        });

        // Pass 2: stereo noise and dropouts, one ChaCha8 stream per row.
        let frame_seed = mix64(c.seed ^ mix64(frame_index ^ 0xa076_1d64_78bd_642f));
        let k = c.depth_noise_per_m();
        let n = w * h;
        let mut points_m = vec![[f32::NAN; 3]; n];
        let mut valid = vec![false; n];
        let mut range_m = vec![f32::NAN; n];
        let mut hag = vec![f32::NAN; n];
        let grey: Vec<f32> = pixels.iter().map(|p| p.grey).collect();
        let truth_class: Vec<u8> = pixels.iter().map(|p| p.class.code()).collect();
        points_m
            .par_chunks_mut(w)
            .zip(valid.par_chunks_mut(w))
            .zip(range_m.par_chunks_mut(w))
            .zip(hag.par_chunks_mut(w))
            .enumerate()
            .for_each(|(row, (((pts, ok), rng_out), hag_out))| {
                let mut rng = row_rng(frame_seed, row as u64);
                for col in 0..w {
                    let z: f64 = rng.sample(StandardNormal);
                    let u: f64 = rng.random();
                    let i = row * w + col;
                    let p = pixels[i];
                    if p.range > c.max_range_m {
                        continue;
                    }
                    let g = grey[i];
                    let nb = |r: usize, cc: usize| (g - grey[r * w + cc]).abs();
                    let contrast = 0.25
                        * (nb(row, col.saturating_sub(1))
                            + nb(row, (col + 1).min(w - 1))
                            + nb(row.saturating_sub(1), col)
                            + nb((row + 1).min(h - 1), col));
                    let p_range = c.dropout_far * (p.range / c.max_range_m).powi(2);
                    let p_tex = c.dropout_untextured * (-f64::from(contrast) / c.texture_contrast_ref).exp();
                    let keep = (1.0 - c.dropout_base) * (1.0 - p_range) * (1.0 - p_tex);
                    if u >= keep {
                        continue;
                    }
                    let dir_cam = self.directions[i];
                    // Depth z = range cos(angle to the axis); sigma_z = k z^2 moves the point
                    // along its ray by sigma_z / cos.
                    let depth = p.range * dir_cam[0];
                    let range = (p.range + k * depth * depth / dir_cam[0] * z).max(1e-3);
                    let d = rotate(&rotation, dir_cam);
                    let pt = [origin[0] + d[0] * range, origin[1] + d[1] * range, origin[2] + d[2] * range];
                    pts[col] = [pt[0] as f32, pt[1] as f32, pt[2] as f32];
                    ok[col] = true;
                    rng_out[col] = range as f32;
                    hag_out[col] = (pt[2] - terrain.surface_height_at(pt[0], pt[1])) as f32;
                }
            });
        Ok(CameraFrame {
            width: w,
            height: h,
            origin_m: origin,
            rotation,
            points_m,
            valid,
            range_m,
            grey,
            height_above_ground_m: hag,
            truth_class,
        })
    }

    /// One ray: the nearest obstacle or height-field hit and its grey level.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn trace(
        &self,
        terrain: &Terrain,
        tracer: &FieldTracer<'_>,
        obstacles: &[PreparedObstacle],
        in_row: &[&PixelBox],
        col: usize,
        o: [f64; 3],
        d: [f64; 3],
    ) -> Pixel {
        let range_cap = self.config.render_range_m;
        let mut best = (range_cap, usize::MAX);
        for b in in_row.iter().filter(|b| b.col0 <= col && col < b.col1) {
            let t = obstacles[b.obstacle].cast(o, d);
            if t < best.0 {
                best = (t, b.obstacle);
            }
        }
        let seed = terrain.texture_seed;
        let at = |t: f64| [o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t];
        match tracer.cast(o, d, best.0) {
            Some(FieldHit::Ground { t, normal }) => {
                Pixel { range: t, class: PixelClass::Ground, grey: texture::ground_grey(seed, at(t), normal) }
            }
            Some(FieldHit::Grass { t, class, blade_u, height_fraction }) => {
                let dense = class == SurfaceClass::DenseGrass;
                let class = if dense { PixelClass::DenseGrass } else { PixelClass::TallGrass };
                Pixel { range: t, class, grey: texture::grass_grey(blade_u, height_fraction, dense) }
            }
            None if best.1 != usize::MAX => {
                let (t, ob) = (best.0, &obstacles[best.1]);
                let p = at(t);
                let local = ob.local_of([p[0] - ob.center[0], p[1] - ob.center[1], p[2] - ob.center[2]]);
                let (n_local, on_cap) = ob.local_normal(local);
                let normal = ob.world_of(n_local);
                let theta = local[1].atan2(local[0]);
                let radial = (local[0] * local[0] + local[1] * local[1]).sqrt();
                match ob.kind {
                    ObstacleKind::Log => Pixel {
                        range: t,
                        class: PixelClass::Log,
                        grey: texture::log_grey(seed, ob.index, ob.radius, theta, local[2], radial, on_cap, normal),
                    },
                    ObstacleKind::Tree => Pixel {
                        range: t,
                        class: PixelClass::Tree,
                        grey: texture::tree_grey(seed, ob.index, ob.radius, theta, p[2], normal),
                    },
                }
            }
            None => Pixel { range: f64::INFINITY, class: PixelClass::Sky, grey: texture::SKY_GREY },
        }
    }
}
