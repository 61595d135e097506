//! `afford._core` point-cloud kernels; see `afford.cloud`.

use pyo3::prelude::*;

/// Adds this area's classes and functions to `afford._core`.
pub fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
