//! ReliefF feature weights (afford-core's `relief` kernel): numpy in, numpy out.

use afford_core::relief::{relieff_cancellable, ReliefFConfig};
use afford_core::CoreError;
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::BindResult;
use crate::threads::detached_interruptible;

/// ReliefF weights (float64, one per column) of the `(n_samples, n_features)` float32 array `x`
/// with int64 class labels `y`; the GIL is released meanwhile and Ctrl-C stops the fit with
/// `KeyboardInterrupt` (checked before each distance tile, neighbour search and score chunk).
#[pyfunction]
#[pyo3(signature = (x, y, *, n_neighbors = 10, discrete_threshold = 10, threads = None))]
pub fn relieff<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f32>,
    y: PyReadonlyArray1<'py, i64>,
    n_neighbors: usize,
    discrete_threshold: usize,
    threads: Option<usize>,
) -> BindResult<Bound<'py, PyArray1<f64>>> {
    let (n_samples, n_features) = (x.shape()[0], x.shape()[1]);
    let x = x.as_array();
    // Copied once, row-major, so that the GIL can be released while the kernel runs.
    let x: Vec<f32> = match x.as_slice() {
        Some(slice) => slice.to_vec(),
        None => x.iter().copied().collect(),
    };
    let y: Vec<i64> = y.as_array().iter().copied().collect();
    let config = ReliefFConfig { n_neighbors, discrete_threshold };
    let weights = detached_interruptible(py, threads, |cancel| -> Result<Vec<f64>, CoreError> {
        relieff_cancellable(&x, n_samples, n_features, &y, &config, cancel)
    })?;
    Ok(PyArray1::from_vec(py, weights))
}

/// Registers the functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(relieff, m)?)?;
    Ok(())
}
