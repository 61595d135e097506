//! The one mapping from Rust errors to the Python exception tree of `afford.exceptions`.
//!
//! The exception classes are defined in Python (`python/afford/exceptions.py`) so that users
//! can read and subclass them; this module imports them when an error is raised.
//!
//! | Rust                              | Python                                         |
//! |-----------------------------------|------------------------------------------------|
//! | `CoreError::InvalidParameter`     | `afford.InvalidParameterError` (ValueError)    |
//! | `CoreError::Overlap`              | `afford.SceneError` (ValueError)               |
//! | `CoreError::Shape`                | `afford.ShapeError` (ValueError)               |
//! | `CoreError::Parse`                | `afford.ParseError` (ValueError)               |
//! | `CoreError::Cancelled`            | `afford.AffordError` (Ctrl-C raises KeyboardInterrupt first) |
//! | `SimError::Core(e)`               | as `e` above                                   |
//! | `SimError::UnknownAction`         | `afford.InvalidParameterError` (ValueError)    |
//! | `SimError::OverlapsRobot`         | `afford.SceneError` (ValueError)               |
//! | `SimError::Cancelled`             | `afford.AffordError` (Ctrl-C raises KeyboardInterrupt first) |
//! | a thread pool that cannot start   | `afford.AffordError`                           |

use afford_core::CoreError;
use afford_sim::SimError;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyType;

/// An error on its way to Python: an afford error or an already-built Python exception.
#[derive(Debug)]
pub enum BindError {
    /// An error of afford-core.
    Core(CoreError),
    /// A rayon pool of the requested size could not be built.
    ThreadPool(String),
    /// An error of afford-sim other than a wrapped core error.
    Sim(SimError),
    /// A Python exception raised while converting arguments or results.
    Py(PyErr),
}

impl From<CoreError> for BindError {
    fn from(e: CoreError) -> Self {
        BindError::Core(e)
    }
}

impl From<SimError> for BindError {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Core(core) => BindError::Core(core),
            other => BindError::Sim(other),
        }
    }
}

impl From<PyErr> for BindError {
    fn from(e: PyErr) -> Self {
        BindError::Py(e)
    }
}

/// Result of a binding function.
pub type BindResult<T> = Result<T, BindError>;

fn afford_exception(py: Python<'_>, name: &str, message: String) -> PyErr {
    let class = py
        .import("afford.exceptions")
        .and_then(|module| module.getattr(name))
        .and_then(|class| class.cast_into::<PyType>().map_err(PyErr::from));
    match class {
        Ok(class) => PyErr::from_type(class, message),
        // The package is broken (exceptions.py missing): say so rather than hide the error.
        Err(import_error) => {
            let err =
                PyRuntimeError::new_err(format!("{message} (and afford.exceptions.{name} could not be imported)"));
            err.set_cause(py, Some(import_error));
            err
        }
    }
}

impl From<BindError> for PyErr {
    fn from(e: BindError) -> Self {
        Python::attach(|py| match e {
            BindError::Core(core) => {
                let class = match &core {
                    CoreError::InvalidParameter { .. } => "InvalidParameterError",
                    CoreError::Overlap { .. } => "SceneError",
                    CoreError::Shape { .. } => "ShapeError",
                    CoreError::Parse { .. } => "ParseError",
                    CoreError::Cancelled => "AffordError",
                };
                afford_exception(py, class, core.to_string())
            }
            BindError::Sim(sim) => {
                let class = match &sim {
                    SimError::OverlapsRobot { .. } => "SceneError",
                    SimError::UnknownAction { .. } | SimError::Core(_) => "InvalidParameterError",
                    SimError::Cancelled => "AffordError",
                };
                afford_exception(py, class, sim.to_string())
            }
            BindError::ThreadPool(message) => afford_exception(py, "AffordError", message),
            BindError::Py(err) => err,
        })
    }
}
