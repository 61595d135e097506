//! `afford._core` point-cloud kernels; see `afford.cloud`.

use afford_core::cloud::fpfh::{fpfh as core_fpfh, FPFH_LEN};
use afford_core::cloud::vfh::{vfh as core_vfh, VFH_LEN};
use afford_core::cloud::euclidean::{
    euclidean_clusters as core_euclidean_clusters, SEED_002_MAX_SIZE, SEED_002_MIN_SIZE, SEED_002_TOLERANCE_M,
    SEED_002_VOXEL_M,
};
use afford_core::cloud::neighbors::Search;
use afford_core::cloud::normals::normals as core_normals;
use afford_core::cloud::ransac::{segment_planes as core_segment_planes, PlaneConfig};
use afford_core::cloud::voxel::voxel_downsample as core_voxel_downsample;
use afford_core::CoreError;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::BindResult;
use crate::threads::detached;

/// A C-contiguous `(N, 3)` float64 array as rows, without copying.
pub(crate) fn points_rows<'a>(name: &str, array: &'a PyReadonlyArray2<'_, f64>) -> BindResult<&'a [[f64; 3]]> {
    let shape = array.shape();
    let flat = array.as_slice().ok().filter(|_| shape[1] == 3).ok_or_else(|| CoreError::Shape {
        name: name.into(),
        got: format!("{shape:?}"),
        expected: "a C-contiguous (N, 3) float64 array".into(),
    })?;
    let (rows, rest) = flat.as_chunks::<3>();
    debug_assert!(rest.is_empty());
    Ok(rows)
}

fn rows_to_array<'py>(py: Python<'py>, rows: &[[f64; 3]]) -> BindResult<Bound<'py, PyArray2<f64>>> {
    let flat = PyArray1::from_iter(py, rows.iter().flatten().copied());
    Ok(flat.reshape([rows.len(), 3])?)
}

fn indices_array<'py>(py: Python<'py>, rows: &[usize]) -> Bound<'py, PyArray1<i64>> {
    // Rows index a numpy array, so they fit in i64.
    PyArray1::from_iter(py, rows.iter().map(|&r| r as i64))
}

/// The centroids of the occupied voxels of side `voxel_m` (PCL VoxelGrid), `(M, 3)` in PCL's
/// order. GIL released.
#[pyfunction]
pub fn voxel_downsample<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'_, f64>,
    voxel_m: f64,
) -> BindResult<Bound<'py, PyArray2<f64>>> {
    let rows = points_rows("points", &points)?;
    let grid = detached(py, None, || core_voxel_downsample(rows, voxel_m))?;
    rows_to_array(py, &grid.centroids)
}

/// `(normals (N, 3), curvature (N,))` (PCL NormalEstimation) with exactly one of `k` and
/// `radius_m`. GIL released.
#[pyfunction]
#[pyo3(signature = (points, k, radius_m, viewpoint, *, threads = None))]
#[allow(clippy::type_complexity)] // a pair of arrays, documented above
pub fn normals<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'_, f64>,
    k: Option<usize>,
    radius_m: Option<f64>,
    viewpoint: (f64, f64, f64),
    threads: Option<usize>,
) -> BindResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>)> {
    let rows = points_rows("points", &points)?;
    let search = match (k, radius_m) {
        (Some(k), None) => Search::Knn(k),
        (None, Some(r)) => Search::RadiusM(r),
        (k, r) => {
            let given = format!("k = {k:?}, radius_m = {r:?}");
            return Err(CoreError::invalid("k / radius_m", given, "exactly one of them must be given").into());
        }
    };
    let vp = [viewpoint.0, viewpoint.1, viewpoint.2];
    let out = detached(py, threads, || core_normals(rows, search, vp))?;
    Ok((rows_to_array(py, &out.normals)?, PyArray1::from_vec(py, out.curvature)))
}

/// Seed 002's planes, largest first: a list of `(coefficients (4,), inliers (K,) int64)`.
/// GIL released.
#[pyfunction]
#[pyo3(signature = (points, distance_m, max_iterations, min_inliers, remaining_fraction, seed, *, threads = None))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)] // the Python keywords, one to one
pub fn segment_planes<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'_, f64>,
    distance_m: f64,
    max_iterations: usize,
    min_inliers: usize,
    remaining_fraction: f64,
    seed: u64,
    threads: Option<usize>,
) -> BindResult<Vec<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i64>>)>> {
    let rows = points_rows("points", &points)?;
    let config = PlaneConfig { distance_m, max_iterations, min_inliers, remaining_fraction, seed, ..PlaneConfig::default() };
    let planes = detached(py, threads, || core_segment_planes(rows, &config))?;
    Ok(planes
        .iter()
        .map(|p| (PyArray1::from_slice(py, &p.coefficients), indices_array(py, &p.inliers)))
        .collect())
}

/// PCL EuclideanClusterExtraction: a list of sorted int64 row arrays, largest first. GIL
/// released.
#[pyfunction]
pub fn euclidean_clusters<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'_, f64>,
    tolerance_m: f64,
    min_size: usize,
    max_size: usize,
) -> BindResult<Vec<Bound<'py, PyArray1<i64>>>> {
    let rows = points_rows("points", &points)?;
    let clusters = detached(py, None, || core_euclidean_clusters(rows, tolerance_m, min_size, max_size))?;
    Ok(clusters.iter().map(|c| indices_array(py, c)).collect())
}

/// The defaults of `afford.cloud` (`CLOUD_DEFAULTS`), defined once in afford-core.
fn cloud_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let planes = PlaneConfig::default();
    d.set_item("distance_m", planes.distance_m)?;
    d.set_item("max_iterations", planes.max_iterations)?;
    d.set_item("min_inliers", planes.min_inliers)?;
    d.set_item("remaining_fraction", planes.remaining_fraction)?;
    d.set_item("seed", planes.seed)?;
    d.set_item("tolerance_m", SEED_002_TOLERANCE_M)?;
    d.set_item("min_size", SEED_002_MIN_SIZE)?;
    d.set_item("max_size", SEED_002_MAX_SIZE)?;
    d.set_item("cluster_voxel_m", SEED_002_VOXEL_M)?;
    Ok(d)
}

/// FPFH-33 of every row: `(N, 33)` float32, NaN rows where the point or normal is not
/// finite. GIL released.
#[pyfunction]
#[pyo3(signature = (points, normals, radius_m, *, threads = None))]
pub fn fpfh<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'_, f64>,
    normals: PyReadonlyArray2<'_, f64>,
    radius_m: f64,
    threads: Option<usize>,
) -> BindResult<Bound<'py, PyArray2<f32>>> {
    let (points, normals) = (points_rows("points", &points)?, points_rows("normals", &normals)?);
    let rows = detached(py, threads, || core_fpfh(points, normals, radius_m))?;
    Ok(PyArray1::from_slice(py, rows.as_flattened()).reshape([rows.len(), FPFH_LEN])?)
}

/// VFH-308 of one object: `(308,)` float32. GIL released.
#[pyfunction]
pub fn vfh<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'_, f64>,
    normals: PyReadonlyArray2<'_, f64>,
    viewpoint: [f64; 3],
) -> BindResult<Bound<'py, PyArray1<f32>>> {
    let (points, normals) = (points_rows("points", &points)?, points_rows("normals", &normals)?);
    let histogram = detached(py, None, || core_vfh(points, normals, viewpoint))?;
    Ok(PyArray1::from_slice(py, &histogram))
}

/// Adds this area's classes and functions to `afford._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(voxel_downsample, m)?)?;
    m.add_function(wrap_pyfunction!(normals, m)?)?;
    m.add_function(wrap_pyfunction!(segment_planes, m)?)?;
    m.add_function(wrap_pyfunction!(euclidean_clusters, m)?)?;
    m.add("CLOUD_DEFAULTS", cloud_defaults(m.py())?)?;
    m.add_function(wrap_pyfunction!(fpfh, m)?)?;
    m.add_function(wrap_pyfunction!(vfh, m)?)?;
    m.add("FPFH_LEN", FPFH_LEN)?;
    m.add("VFH_LEN", VFH_LEN)?;
    Ok(())
}
