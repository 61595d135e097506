//! `afford._core` 2D image descriptors; see `afford.image`.

use pyo3::prelude::*;

/// Adds this area's classes and functions to `afford._core`.
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
