//! The PyO3 module `afford._core`: conversion between Python and afford-core types, delegation,
//! and the one mapping of Rust errors to `afford.AffordError` and its subclasses
//! ([`errors`]). No algorithm lives here; the documented public API is the `afford` package,
//! which wraps these classes.

mod camera;
mod cloud;
mod cluster;
mod errors;
mod features;
mod household;
mod image;
mod learn;
mod outdoor;
mod perception;
mod planning;
mod rgbd;
mod scanner;
mod scene;
mod sim;
mod tabletop;
mod threads;
mod tracking;

use pyo3::prelude::*;

/// The native core of afford. Use the `afford` package rather than this module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scene::PySceneObject>()?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<scanner::PyScanner>()?;
    m.add_class::<scanner::PyRangeImage>()?;
    m.add("SCANNER_DEFAULTS", scanner::scanner_defaults(m.py())?)?;
    m.add("MAX_SPARE_IMAGES", afford_core::scanner::MAX_SPARE_IMAGES)?;
    camera::register(m)?;
    features::register(m)?;
    cluster::register(m)?;
    sim::register(m)?;
    outdoor::register(m)?;
    tabletop::register(m)?;
    household::register(m)?;
    learn::register(m)?;
    perception::register(m)?;
    planning::register(m)?;
    cloud::register(m)?;
    image::register(m)?;
    rgbd::register(m)?;
    tracking::register(m)?;
    Ok(())
}
