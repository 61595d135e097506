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
    use crate::terrain::Terrain;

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
