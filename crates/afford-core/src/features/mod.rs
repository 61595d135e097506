//! Features computed from range images.

pub mod traversability;
pub mod patches;
