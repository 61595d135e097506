//! `afford._core` point-cloud kernels; see `afford.cloud`.

use afford_core::cloud::fpfh::{fpfh as core_fpfh, FPFH_LEN};
use afford_core::cloud::mean_shift::{mean_shift as core_mean_shift, MeanShiftParams};
use afford_core::cloud::supervoxels::{
    supervoxel_features, supervoxels as core_supervoxels, SupervoxelParams, SUPERVOXEL_FEATURE_LEN, SUPERVOXEL_IMPORTANCE_DEFAULTS,
};
use afford_core::cloud::vfh::{vfh as core_vfh, VFH_LEN};
use afford_core::CoreError;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::BindResult;
use crate::features::shape_error;
use crate::threads::detached;

fn array_n3<'py>(py: Python<'py>, rows: &[[f64; 3]]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_iter(py, rows.iter().flatten().copied()).reshape([rows.len(), 3])?.into_any())
}

/// Mean shift with a flat kernel (scikit-learn's MeanShift); see `afford.cloud.mean_shift`.
/// Returns `(labels (n,) int64, centers (k, d) float64, n_iter)`.
#[pyfunction]
#[pyo3(signature = (features, bandwidth, *, bin_seeding, min_bin_freq, cluster_all, max_iter, threads=None))]
#[allow(clippy::too_many_arguments)] // the documented keywords
fn mean_shift<'py>(
    py: Python<'py>,
    features: PyReadonlyArray2<'py, f64>,
    bandwidth: f64,
    bin_seeding: bool,
    min_bin_freq: usize,
    cluster_all: bool,
    max_iter: usize,
    threads: Option<usize>,
) -> BindResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, usize)> {
    let d = features.shape()[1];
    let flat = features.as_slice().map_err(|_| shape_error("features", features.shape(), "a C-contiguous (n, d) array"))?;
    let params = MeanShiftParams { bandwidth, bin_seeding, min_bin_freq, cluster_all, max_iter };
    let r = detached(py, threads, || core_mean_shift(flat, d, &params))?;
    let k = r.n_centers();
    let labels = PyArray1::from_vec(py, r.labels).into_any();
    let centers = PyArray1::from_vec(py, r.centers).reshape([k, d])?.into_any();
    Ok((labels, centers, r.n_iter))
}

/// VCCS supervoxels (PCL SupervoxelClustering); see `afford.cloud.supervoxels`. Returns a dict
/// of arrays (voxels, points, supervoxels), the adjacency as a list of label lists and, with
/// `fpfh_radius_m`, seed 001's `(S, 39)` features (else None).
#[pyfunction]
#[pyo3(signature = (points, colors, normals, voxel_m, seed_m, *, color_importance, spatial_importance, normal_importance, fpfh_radius_m=None, threads=None))]
#[allow(clippy::too_many_arguments)] // the documented keywords
fn supervoxels<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    colors: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    voxel_m: f64,
    seed_m: f64,
    color_importance: f64,
    spatial_importance: f64,
    normal_importance: f64,
    fpfh_radius_m: Option<f64>,
    threads: Option<usize>,
) -> BindResult<Bound<'py, PyDict>> {
    let (p, c, n) = (xyz_rows("points", &points)?, xyz_rows("colors", &colors)?, xyz_rows("normals", &normals)?);
    let params = SupervoxelParams { voxel_m, seed_m, color_importance, spatial_importance, normal_importance };
    let (s, features) = detached(py, threads, || {
        let s = core_supervoxels(p, c, n, &params)?;
        let features = fpfh_radius_m.map(|r| supervoxel_features(&s, p, n, r)).transpose()?;
        Ok::<_, CoreError>((s, features))
    })?;
    let d = PyDict::new(py);
    match features {
        Some(f) => {
            let rows = f.len();
            d.set_item("features", PyArray1::from_vec(py, f.into_flattened()).reshape([rows, SUPERVOXEL_FEATURE_LEN])?)?
        }
        None => d.set_item("features", py.None())?,
    }
    d.set_item("voxel_centroids", array_n3(py, &s.voxel_centroids)?)?;
    d.set_item("voxel_colors", array_n3(py, &s.voxel_colors)?)?;
    d.set_item("voxel_normals", array_n3(py, &s.voxel_normals)?)?;
    d.set_item("voxel_labels", PyArray1::from_vec(py, s.voxel_labels))?;
    d.set_item("point_voxels", PyArray1::from_vec(py, s.point_voxels))?;
    d.set_item("point_labels", PyArray1::from_vec(py, s.point_labels))?;
    d.set_item("labels", PyArray1::from_vec(py, s.labels))?;
    d.set_item("centroids", array_n3(py, &s.centroids)?)?;
    d.set_item("colors", array_n3(py, &s.colors)?)?;
    d.set_item("normals", array_n3(py, &s.normals)?)?;
    d.set_item("sizes", PyArray1::from_iter(py, s.sizes.iter().map(|&v| v as i64)))?;
    d.set_item("adjacency", PyList::new(py, s.adjacency.iter().map(|a| PyArray1::from_slice(py, a)))?)?;
    d.set_item("iterations", s.iterations)?;
    Ok(d)
}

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
    m.add_function(wrap_pyfunction!(mean_shift, m)?)?;
    m.add_function(wrap_pyfunction!(supervoxels, m)?)?;
    let (color, spatial, normal) = SUPERVOXEL_IMPORTANCE_DEFAULTS;
    let defaults = PyDict::new(m.py());
    defaults.set_item("color_importance", color)?;
    defaults.set_item("spatial_importance", spatial)?;
    defaults.set_item("normal_importance", normal)?;
    m.add("SUPERVOXEL_DEFAULTS", defaults)?;
    m.add_function(wrap_pyfunction!(fpfh, m)?)?;
    m.add_function(wrap_pyfunction!(vfh, m)?)?;
    m.add("FPFH_LEN", FPFH_LEN)?;
    m.add("VFH_LEN", VFH_LEN)?;
    Ok(())
}
