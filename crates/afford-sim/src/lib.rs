//! afford-sim: Rapier worlds in which a robot learns what its surroundings afford.
//!
//! [`traversability::TraversabilityWorld`] is the world of seed 000 (Ugur & Sahin): a
//! Kurt3D-like differential-drive robot that tries seven moves among boxes, spheres and
//! cylinders and learns only from what physics does to it.
//!
//! [`outdoor::OutdoorWorld`] is the world of seed 003 (Kim et al.): a height-field terrain with
//! tall and dense grass, logs and trees, and a robot that senses its own progress, bumper and
//! drive saturation.

pub mod error;
pub mod outdoor;
mod rapier;
pub mod traversability;

pub use error::SimError;
