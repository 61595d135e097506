//! afford-sim: Rapier worlds in which a robot learns what its surroundings afford.
//!
//! [`traversability::TraversabilityWorld`] is the world of seed 000 (Ugur & Sahin): a
//! Kurt3D-like differential-drive robot that tries seven moves among boxes, spheres and
//! cylinders and learns only from what physics does to it.

pub mod error;
pub mod traversability;

pub use error::SimError;
