//! The stereo-like range + grey-level camera of seed 003 (Kim et al., sections III-F and IV-A):
//! a pinhole camera on the robot that ray-casts a [`crate::terrain::Terrain`] (height field,
//! grass volumes, logs and trees) into a 192 x 256 [`CameraFrame`] of world-frame points with
//! stereo-like depth noise and dropouts, a procedural grey image, heights above the ground and
//! the per-pixel truth class (for evaluation only).
//!
//! It is built from the scanner core: pinhole directions and sensor rotations in
//! [`crate::scanner`] (next to the laser scanner's spherical ones), the scanner's per-row
//! ChaCha8 noise streams, and its analytic cylinder intersection. The height-field caster is a
//! custom two-level DDA tested against parry's `HeightField`, the cylinders against parry's
//! `Cylinder` (see `tests/camera.rs`).
//!
//!
//! # What it renders, and how
//!
//! `Camera::render(&Terrain, robot_pose [x, y, z, yaw, pitch, roll], frame_index) -> CameraFrame`:
//! a 256 x 192 pinhole (70 deg across, 0.3 m ahead of and 1.0 m above the base, pitched 20 deg
//! down) over the shared `Terrain`. It is built from the scanner core: `scanner::pinhole_directions`
//! and `scanner::rotation_zyx` sit next to the laser scanner's spherical directions, noise uses the
//! scanner's per-row ChaCha8 streams (`scanner::noise::row_rng`, keyed by `(seed, frame_index)`),
//! and cylinders use the scanner's analytic `ray_cylinder_z`. Per pixel (rayon over rows; nothing
//! depends on the thread count):
//!
//! * **Height field**: a two-level 2-D DDA (8 x 8-cell tiles with their highest
//!   ground-or-vegetation top, then cells with their own top), then the exact intersection with the
//!   cell's two triangles, split along the diagonal from node `(ix, iy+1)` to `(ix+1, iy)` as parry's
//!   (and Rapier's) `HeightField` splits it (`Terrain::surface_height_at`). Tested against parry's
//!   `HeightField` ray casts on 12,000 random rays over random relief: worst difference 1e-14 m.
//! * **Obstacles**: logs and trees are solid cylinders (tested against parry's `Cylinder`); a
//!   per-frame pre-filter projects each one's bounding box into a pixel rectangle.
//! * **Grass**: world-fixed blade columns (3 cm squares; a square holds a blade with probability
//!   `1 - exp(-rate 3 cm)`, rate 4 /m tall grass, 12 /m dense grass, blade tops 75-100 % of the
//!   vegetation height, all from a hash of `(texture_seed, square)`). A ray stops at the first blade
//!   it enters, so grass returns ranges up to 0.8 m above the ground (tall structure to range
//!   sensing), stable across frames and viewpoints.
//! * **Grey**: procedural, a function of `texture_seed`, the class and the world hit point only;
//!   per-class structure in the Laws sense (ground: fine isotropic noise; grass: per-blade
//!   brightness, vertical blades; dense grass: darker, slightly less contrast, more blades; logs:
//!   stripes along the axis; trees: vertical bark at a 10 cm period; sky uniform), Lambert-shaded.
//!   The patch-feature test finds per-class mean texture histograms 10x further apart (chi-square)
//!   than two views of one class, and tall vs dense grass close (0.008 against >= 0.16 between
//!   other pairs): the paper's hard case.
//! * **Stereo errors**: depth noise `sigma_z = k z^2`, `k = sigma_d / (f b)` = 0.0046 / m
//!   (0.1 px disparity noise, 0.12 m baseline: 5 mm at 1 m, 11 cm at 5 m); dropouts: 2 % base,
//!   plus 30 % x (range / 12 m)^2, plus 50 % x exp(-contrast / 0.01) on untextured pixels; returns beyond
//!   12 m are invalid. The grey image has no noise or dropouts.
//!
//! `CameraFrame` (row-major, row 0 at the top): `points_m` (world, NaN where invalid), `valid`,
//! `range_m`, `grey`, `height_above_ground_m` (the measured point's z minus the exact terrain
//! height at its xy: sensing plus the simulator's ground model, standing in for a robot's ground
//! estimate; the height input of the patch features) and `truth_class` (ground / tall_grass /
//! dense_grass / log / tree / sky). **`truth_class` is ground truth for evaluation and figures only;
//! it must never reach a learner.** `afford.camera.patch_features_of(frame)` gives the 13-D patch
//! features from points, validity, grey and height above ground.
//!
//! Limits: nothing is seen beyond the terrain's edge; the camera does not see the robot; blade
//! heights are measured from a straight line across each cell (the surface's diagonal kink is
//! ignored for blades only); grey has no sensor noise, blur or exposure model.
//!
//! # Example
//! ```
//! use afford_core::camera::{Camera, CameraConfig};
//! use afford_core::terrain::{SurfaceClass, Terrain};
//! let terrain = Terrain {
//!     origin_m: [-5.0, -5.0], cell_m: 0.5, nx: 41, ny: 21, heights_m: vec![0.0; 41 * 21],
//!     surface: vec![SurfaceClass::Ground; 40 * 20], obstacles: vec![], texture_seed: 1,
//! };
//! let camera = Camera::new(CameraConfig::default())?;
//! let frame = camera.render(&terrain, [0.0, 0.0, 0.2, 0.0, 0.0, 0.0], 0)?;
//! assert_eq!(frame.grey.len(), 192 * 256);
//! # Ok::<(), afford_core::CoreError>(())
//! ```

mod config;
mod heightfield;
mod obstacles;
mod render;
mod texture;

pub use self::config::CameraConfig;
pub use self::heightfield::{BLADE_CELL_M, DENSE_GRASS_RATE_PER_M, TALL_GRASS_RATE_PER_M};
pub use self::render::{Camera, CameraFrame, PixelClass};

/// Hooks for the integration tests and benches (not a stable API).
#[doc(hidden)]
pub mod testing {
    use super::heightfield::{FieldHit, FieldTracer};
    use super::obstacles::PreparedObstacle;
    use crate::terrain::{Obstacle, ObstacleKind, SurfaceClass, Terrain};

    /// The `camera` bench's terrain (also its equality test's and `examples/camera_rate.rs`'s):
    /// 240 x 160 cells of 0.1 m with sinusoidal relief (+-0.3 m), a checkerboard of bare
    /// ground, tall and dense grass patches, and 30 logs and trees (none when `!obstacles`).
    pub fn bench_terrain(obstacles: bool) -> Terrain {
        let (nx, ny, cell) = (241, 161, 0.1);
        let heights_m = (0..nx * ny)
            .map(|k| {
                let (x, y) = ((k % nx) as f64 * cell, (k / nx) as f64 * cell);
                (0.25 * (0.7 * x).sin() * (0.9 * y + 1.0).cos() + 0.05 * (3.1 * x + 2.3 * y).sin()) as f32
            })
            .collect();
        let surface = (0..(nx - 1) * (ny - 1))
            .map(|k| {
                let (ix, iy) = (k % (nx - 1), k / (nx - 1));
                match ((ix / 30) + 2 * (iy / 40)) % 4 {
                    1 => SurfaceClass::TallGrass,
                    3 => SurfaceClass::DenseGrass,
                    _ => SurfaceClass::Ground,
                }
            })
            .collect();
        let obstacles = (0..if obstacles { 30 } else { 0 })
            .map(|k| {
                let f = k as f64;
                Obstacle {
                    kind: if k % 3 == 0 { ObstacleKind::Log } else { ObstacleKind::Tree },
                    x_m: 3.0 + (f * 7.3) % 18.0,
                    y_m: 1.0 + (f * 5.1) % 14.0,
                    yaw_rad: f * 0.7,
                    radius_m: 0.1 + 0.02 * (k % 5) as f64,
                    length_m: if k % 3 == 0 { 2.0 } else { 3.0 },
                }
            })
            .collect();
        Terrain { origin_m: [0.0, 0.0], cell_m: cell, nx, ny, heights_m, surface, obstacles, texture_seed: 7 }
    }

    /// The custom height-field caster's first ground-or-grass hit `t` of `o + t d`
    /// (`d` unit) within `t_max`, and whether it is a ground hit.
    pub fn cast_height_field(terrain: &Terrain, o: [f64; 3], d: [f64; 3], t_max: f64) -> Option<(f64, bool)> {
        FieldTracer::new(terrain).cast(o, d, t_max).map(|h| (h.t(), matches!(h, FieldHit::Ground { .. })))
    }

    /// `t` of the first hit of `o + t d` with obstacle `index` of `terrain` (infinite: miss).
    pub fn cast_obstacle(terrain: &Terrain, index: usize, o: [f64; 3], d: [f64; 3]) -> f64 {
        PreparedObstacle::all(terrain)[index].cast(o, d)
    }
}
