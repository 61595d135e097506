//! Features computed from range images.

pub mod patches;
pub mod traversability;
