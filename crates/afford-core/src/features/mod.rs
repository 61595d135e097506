//! Features computed from range images.

pub mod laws;
pub mod patches;
pub mod traversability;
