//! afford-core: the pure kernels of afford.
//!
//! No physics and no Python live here: a [`scene::Scene`] of primitives resting on flat
//! ground, the [`scanner::Scanner`] that ray-casts it into a [`scanner::RangeImage`] (a fast
//! analytic path and a parry reference path that agree on every pixel), and the range-image
//! [`features`] of Ugur & Sahin (seed 000, section 4.1).
//!
//! Frames are right-handed with z up; the robot frame has x forward and y left. Units are SI
//! and radians throughout.
//!
//! # Example
//! ```
//! use afford_core::prelude::*;
//! let scene = Scene::new(vec![SceneObject::new(Shape::Sphere { radius: 0.2 }, 1.0, 0.0, 0.0)])?;
//! let scanner = Scanner::new(ScannerConfig { width: 72, height: 72, ..ScannerConfig::default() })?;
//! let image = scanner.scan(&scene, RobotPose::default(), &ScanOptions::default())?;
//! assert_eq!(image.ranges.len(), 72 * 72);
//! # Ok::<(), afford_core::CoreError>(())
//! ```

pub mod camera;
pub mod cluster;
pub mod error;
pub mod features;
pub mod perception;
pub mod planning;
pub mod relief;
pub mod scanner;
pub mod scene;
pub mod terrain;

pub use error::CoreError;

/// The names most users need, in one import.
pub mod prelude {
    pub use crate::camera::{Camera, CameraConfig, CameraFrame, PixelClass};
    pub use crate::error::CoreError;
    pub use crate::scanner::{CellSelection, RangeImage, RobotPose, ScanOptions, ScanPath, Scanner, ScannerConfig};
    pub use crate::scene::{Scene, SceneObject, Shape};
    pub use crate::terrain::{Obstacle, ObstacleKind, SurfaceClass, Terrain};
}
