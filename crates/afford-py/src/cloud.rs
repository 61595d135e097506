//! `afford._core` point-cloud kernels; see `afford.cloud`.

use afford_core::cloud::fpfh::{fpfh as core_fpfh, FPFH_LEN};
use afford_core::cloud::vfh::{vfh as core_vfh, VFH_LEN};
use afford_core::CoreError;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors::BindResult;
use crate::threads::detached;

/// The rows of a C-contiguous `(N, 3)` float64 array.
fn xyz_rows<'a>(name: &str, a: &'a PyReadonlyArray2<'_, f64>) -> BindResult<&'a [[f64; 3]]> {
    let shape = a.shape();
    let error = |expected: &str| CoreError::Shape { name: name.into(), got: format!("{shape:?}"), expected: expected.into() };
    if shape[1] != 3 {
        return Err(error("(N, 3)").into());
    }
    let flat = a.as_slice().map_err(|_| error("a C-contiguous (N, 3) array"))?;
    Ok(flat.as_chunks::<3>().0)
}

/// FPFH-33 of every row: `(N, 33)` float32, NaN rows where the point or normal is not
/// finite; the GIL is released meanwhile.
#[pyfunction]
#[pyo3(signature = (points, normals, radius_m, *, threads = None))]
pub fn fpfh<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'_, f64>,
    normals: PyReadonlyArray2<'_, f64>,
    radius_m: f64,
    threads: Option<usize>,
) -> BindResult<Bound<'py, PyArray2<f32>>> {
    let (points, normals) = (xyz_rows("points", &points)?, xyz_rows("normals", &normals)?);
    let rows = detached(py, threads, || core_fpfh(points, normals, radius_m))?;
    Ok(PyArray1::from_slice(py, rows.as_flattened()).reshape([rows.len(), FPFH_LEN])?)
}

/// VFH-308 of one object: `(308,)` float32.
#[pyfunction]
#[pyo3(signature = (points, normals, viewpoint))]
pub fn vfh<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'_, f64>,
    normals: PyReadonlyArray2<'_, f64>,
    viewpoint: [f64; 3],
) -> BindResult<Bound<'py, PyArray1<f32>>> {
    let (points, normals) = (xyz_rows("points", &points)?, xyz_rows("normals", &normals)?);
    let histogram = detached(py, None, || core_vfh(points, normals, viewpoint))?;
    Ok(PyArray1::from_slice(py, &histogram))
}

/// Adds this area's classes and functions to `afford._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(fpfh, m)?)?;
    m.add_function(wrap_pyfunction!(vfh, m)?)?;
    m.add("FPFH_LEN", FPFH_LEN)?;
    m.add("VFH_LEN", VFH_LEN)?;
    Ok(())
}
