//! Features computed from range images.

pub mod traversability;
