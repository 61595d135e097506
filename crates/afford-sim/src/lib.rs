//! Rapier worlds of afford (robots, objects, actions, episodes).
//!
//! The traversability world arrives with its own issue; this crate already exists so the
//! workspace layout is final and `cargo test` covers it.

pub use afford_core;
