//! The ray-cast laser scanner (seed 000, section 3.1).
//!
//! A [`Scanner`] sweeps `height` rows of pitch and `width` columns of yaw over a
//! [`crate::scene::Scene`] seen from a robot pose and returns a [`RangeImage`]. Two paths give
//! the same image: [`ScanPath::Fast`] intersects each primitive analytically with only the
//! pixels inside its angular footprint, z-buffered over the ground plane; [`ScanPath::Reference`]
//! casts one parry ray per pixel through a BVH of the scene.

mod cells;
mod config;
mod directions;
mod fast;
pub(crate) mod geometry;
pub(crate) mod noise;
mod pose;
mod range_image;
mod reference;
#[allow(clippy::module_inception)] // one file per type, named after it (rapier style)
mod scanner;

pub use self::cells::{CellSelection, PixelRect};
pub use self::config::{ScannerConfig, MAX_IMAGE_SIDE};
pub use self::directions::{
    compose, pinhole_directions, pinhole_focal_px, rotate, rotate_inverse, rotation_zyx, Rotation3,
};
pub use self::pose::RobotPose;
pub use self::range_image::{RangeImage, OBJECT_INDEX_GROUND, OBJECT_INDEX_NOTHING, OBJECT_INDEX_UNSCANNED};
pub use self::scanner::{ImagePool, ScanOptions, ScanPath, Scanner, MAX_SPARE_IMAGES};
