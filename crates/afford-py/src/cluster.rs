//! `afford._core.OnlineClusterer` (seed 003, Algorithm 1 and equations 1-2) and the patch
//! features of seed 003; see `afford.learn.OnlineTraversability` and `afford.features.patches`.

use afford_core::cluster::{Cluster, ClusterConfig, OnlineClusterer, N_DIMS};
use afford_core::features::patches::{
    laws_masks, laws_responses, patch_features, PatchConfig, PatchImage, LAWS_MASK_NAMES,
};
use afford_core::CoreError;
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::BindResult;
use crate::threads::detached;

fn shape_error(name: &str, got: &[usize], expected: &str) -> CoreError {
    CoreError::Shape { name: name.into(), got: format!("{got:?}"), expected: expected.into() }
}

/// A C-contiguous `(n, 13)` float32 array as a flat slice.
fn rows13<'a>(name: &str, x: &'a PyReadonlyArray2<'_, f32>) -> BindResult<&'a [f32]> {
    if x.shape()[1] != N_DIMS {
        return Err(shape_error(name, x.shape(), "(n, 13)").into());
    }
    Ok(x.as_slice().map_err(|_| shape_error(name, x.shape(), "a C-contiguous (n, 13) array"))?)
}

fn slice1<'a, T: numpy::Element>(name: &str, a: &'a PyReadonlyArray1<'_, T>) -> BindResult<&'a [T]> {
    Ok(a.as_slice().map_err(|_| shape_error(name, a.shape(), "a contiguous 1-D array"))?)
}

fn image<'a, T: numpy::Element>(name: &str, a: &'a PyReadonlyArray2<'_, T>, h: usize, w: usize) -> BindResult<&'a [T]> {
    if a.shape() != [h, w] {
        return Err(shape_error(name, a.shape(), &format!("({h}, {w})")).into());
    }
    Ok(a.as_slice().map_err(|_| shape_error(name, a.shape(), "a C-contiguous array"))?)
}

/// The clusterer of Algorithm 1 with its classifier; see `afford.learn.OnlineTraversability`.
#[pyclass(module = "afford._core", name = "OnlineClusterer")]
pub struct PyOnlineClusterer {
    pub(crate) inner: OnlineClusterer,
}

#[allow(clippy::too_many_arguments)] // the documented keywords
fn config(
    radius: f32,
    max_clusters: usize,
    weight: f32,
    ratio_threshold: f32,
    vote_threshold: f32,
    unknown_radius: Option<f32>,
) -> ClusterConfig {
    ClusterConfig { radius, max_clusters, weight, ratio_threshold, vote_threshold, unknown_radius }
}

#[pymethods]
impl PyOnlineClusterer {
    /// An empty clusterer.
    #[new]
    // Every keyword is required: the defaults live in `ClusterConfig::default()`, exposed as
    // `CLUSTER_DEFAULTS`, which `afford.learn.OnlineTraversability` reads.
    #[pyo3(signature = (*, radius, max_clusters, weight, ratio_threshold, vote_threshold, unknown_radius))]
    fn new(
        radius: f32,
        max_clusters: usize,
        weight: f32,
        ratio_threshold: f32,
        vote_threshold: f32,
        unknown_radius: Option<f32>,
    ) -> BindResult<Self> {
        Ok(PyOnlineClusterer {
            inner: OnlineClusterer::new(config(
                radius,
                max_clusters,
                weight,
                ratio_threshold,
                vote_threshold,
                unknown_radius,
            ))?,
        })
    }

    /// A clusterer in a saved state (the getters of another one).
    #[staticmethod]
    #[pyo3(signature = (centers, traversable, counts, *, current_radius, n_seen, radius, max_clusters, weight,
        ratio_threshold, vote_threshold, unknown_radius))]
    #[allow(clippy::too_many_arguments)] // the documented keywords
    fn from_state(
        centers: PyReadonlyArray2<'_, f32>,
        traversable: PyReadonlyArray1<'_, bool>,
        counts: PyReadonlyArray1<'_, u32>,
        current_radius: f32,
        n_seen: u64,
        radius: f32,
        max_clusters: usize,
        weight: f32,
        ratio_threshold: f32,
        vote_threshold: f32,
        unknown_radius: Option<f32>,
    ) -> BindResult<Self> {
        let c = rows13("centers", &centers)?;
        let (t, n) = (slice1("traversable", &traversable)?, slice1("counts", &counts)?);
        let k = c.len() / N_DIMS;
        if t.len() != k || n.len() != k {
            return Err(shape_error(
                "traversable / counts",
                &[t.len(), n.len()],
                &format!("({k},) each, to match centers"),
            )
            .into());
        }
        let clusters: Vec<Cluster> = (0..k)
            .map(|i| {
                let mut center = [0.0; N_DIMS];
                center.copy_from_slice(&c[i * N_DIMS..(i + 1) * N_DIMS]);
                Cluster { center, traversable: t[i], count: n[i] }
            })
            .collect();
        let cfg = config(radius, max_clusters, weight, ratio_threshold, vote_threshold, unknown_radius);
        Ok(PyOnlineClusterer { inner: OnlineClusterer::from_state(cfg, current_radius, &clusters, n_seen)? })
    }

    /// Algorithm 1 over the rows of `x` ((n, 13) float32) with labels `traversable` ((n,) bool),
    /// in order, GIL released. Returns n.
    fn partial_fit(
        &mut self,
        py: Python<'_>,
        x: PyReadonlyArray2<'_, f32>,
        traversable: PyReadonlyArray1<'_, bool>,
    ) -> BindResult<usize> {
        let (x, y) = (rows13("X", &x)?, slice1("y", &traversable)?);
        let inner = &mut self.inner;
        detached(py, None, || inner.partial_fit(x, y))
    }

    /// `(labels int8, scores float32, d_traversable float32, d_non_traversable float32)` per row.
    #[pyo3(signature = (x, *, threads = None))]
    #[allow(clippy::type_complexity)] // four parallel arrays, documented above
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'_, f32>,
        threads: Option<usize>,
    ) -> BindResult<(
        Bound<'py, PyArray1<i8>>,
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<f32>>,
    )> {
        let x = rows13("X", &x)?;
        let inner = &self.inner;
        let p = detached(py, threads, || inner.predict(x))?;
        Ok((
            PyArray1::from_iter(py, p.iter().map(|q| q.label.code())),
            PyArray1::from_iter(py, p.iter().map(|q| q.score)),
            PyArray1::from_iter(py, p.iter().map(|q| q.d_traversable)),
            PyArray1::from_iter(py, p.iter().map(|q| q.d_non_traversable)),
        ))
    }

    /// Equation 1 for cells `0..n_cells`: `(labels int8, n_traversable, n_known, n_features)`.
    #[pyo3(signature = (x, cells, n_cells, *, threads = None))]
    #[allow(clippy::type_complexity)] // four parallel arrays, documented above
    fn classify_cells<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'_, f32>,
        cells: PyReadonlyArray1<'_, i64>,
        n_cells: usize,
        threads: Option<usize>,
    ) -> BindResult<(
        Bound<'py, PyArray1<i8>>,
        Bound<'py, PyArray1<u32>>,
        Bound<'py, PyArray1<u32>>,
        Bound<'py, PyArray1<u32>>,
    )> {
        let (x, cells) = (rows13("X", &x)?, slice1("cells", &cells)?);
        let inner = &self.inner;
        let v = detached(py, threads, || inner.classify_cells(x, cells, n_cells))?;
        Ok((
            PyArray1::from_iter(py, v.iter().map(|c| c.label.code())),
            PyArray1::from_iter(py, v.iter().map(|c| c.n_traversable)),
            PyArray1::from_iter(py, v.iter().map(|c| c.n_known)),
            PyArray1::from_iter(py, v.iter().map(|c| c.n_features)),
        ))
    }

    /// The current radius of Algorithm 1 (the initial one, doubled at the cap).
    #[getter]
    fn current_radius(&self) -> f32 {
        self.inner.radius()
    }

    /// Number of clusters.
    #[getter]
    fn n_clusters(&self) -> usize {
        self.inner.n_clusters()
    }

    /// Features seen by `partial_fit`.
    #[getter]
    fn n_seen(&self) -> u64 {
        self.inner.n_seen()
    }

    /// Cluster centres, (K, 13) float32, oldest first.
    #[getter]
    fn centers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let c = self.inner.clusters();
        let k = c.len();
        PyArray1::from_iter(py, c.iter().flat_map(|c| c.center)).reshape([k, N_DIMS])
    }

    /// Cluster labels, (K,) bool (True: traversable).
    #[getter]
    fn traversable<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_iter(py, self.inner.clusters().iter().map(|c| c.traversable))
    }

    /// Examples per cluster, (K,) uint32.
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_iter(py, self.inner.clusters().iter().map(|c| c.count))
    }
}

/// Patch features of one image: a dict of `features` (K, 13) float32, `centers_xy` (K, 2)
/// float32, `rows`, `cols` (K,) int32, `valid_fraction` (K,) float32 and `grid`
/// `(rows, cols, row_offset, col_offset)`.
#[pyfunction]
// The configuration keywords are required: their defaults live in `PatchConfig::default()`,
// exposed as `PATCH_DEFAULTS`, which `afford.features.patches` reads.
#[pyo3(name = "patch_features", signature = (points, valid, grey, heights = None, *, patch_size, min_valid_fraction,
    height_edges_m, threads = None))]
#[allow(clippy::too_many_arguments)] // the documented keywords
pub fn patch_features_py<'py>(
    py: Python<'py>,
    points: PyReadonlyArray3<'_, f32>,
    valid: PyReadonlyArray2<'_, bool>,
    grey: PyReadonlyArray2<'_, f32>,
    heights: Option<PyReadonlyArray2<'_, f32>>,
    patch_size: usize,
    min_valid_fraction: f32,
    height_edges_m: (f32, f32, f32, f32),
    threads: Option<usize>,
) -> BindResult<Bound<'py, PyDict>> {
    let shape = points.shape();
    if shape[2] != 3 {
        return Err(shape_error("points", shape, "(H, W, 3)").into());
    }
    let (h, w) = (shape[0], shape[1]);
    let flat = points.as_slice().map_err(|_| shape_error("points", shape, "a C-contiguous (H, W, 3) array"))?;
    let xyz: Vec<[f32; 3]> = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let valid = image("valid", &valid, h, w)?;
    let grey = image("grey", &grey, h, w)?;
    let heights = heights.as_ref().map(|a| image("heights", a, h, w)).transpose()?;
    let (e0, e1, e2, e3) = height_edges_m;
    let config = PatchConfig { patch_size, min_valid_fraction, height_edges_m: [e0, e1, e2, e3] };
    let input = PatchImage { height: h, width: w, points: &xyz, valid, grey, heights };
    let out = detached(py, threads, || patch_features(&input, &config))?;
    let k = out.features.len();
    let d = PyDict::new(py);
    d.set_item("features", PyArray1::from_iter(py, out.features.iter().flatten().copied()).reshape([k, N_DIMS])?)?;
    d.set_item("centers_xy", PyArray1::from_iter(py, out.centers_xy.iter().flatten().copied()).reshape([k, 2])?)?;
    d.set_item("rows", PyArray1::from_iter(py, out.patch_rows.iter().map(|&r| r as i32)))?;
    d.set_item("cols", PyArray1::from_iter(py, out.patch_cols.iter().map(|&c| c as i32)))?;
    d.set_item("valid_fraction", PyArray1::from_vec(py, out.valid_fraction))?;
    let g = out.grid;
    d.set_item("grid", (g.rows, g.cols, g.row_offset, g.col_offset))?;
    Ok(d)
}

/// The signed responses of the eight Laws masks over a grey image: (8, H, W) float32.
#[pyfunction]
#[pyo3(name = "laws_responses")]
pub fn laws_responses_py<'py>(
    py: Python<'py>,
    grey: PyReadonlyArray2<'_, f32>,
) -> BindResult<Bound<'py, PyArray3<f32>>> {
    let (h, w) = (grey.shape()[0], grey.shape()[1]);
    let g = image("grey", &grey, h, w)?;
    let planes = detached(py, None, || laws_responses(g, h, w))?;
    Ok(PyArray1::from_iter(py, planes.into_iter().flatten()).reshape([8, h, w])?)
}

/// The eight unit-norm 5 x 5 Laws masks in bin order: (8, 5, 5) float32.
#[pyfunction]
#[pyo3(name = "laws_masks")]
pub fn laws_masks_py(py: Python<'_>) -> BindResult<Bound<'_, PyArray3<f32>>> {
    Ok(PyArray1::from_iter(py, laws_masks().into_iter().flatten().flatten()).reshape([8, 5, 5])?)
}

/// Registers the class, functions and constants.
/// An `f32` default as the `f64` a user writes for it (`0.05_f32` -> `0.05`, not
/// `0.05000000074505806`): its shortest decimal form, which converts back to the same `f32`.
fn as_written(v: f32) -> f64 {
    v.to_string().parse().unwrap_or(f64::from(v))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyOnlineClusterer>()?;
    m.add_function(wrap_pyfunction!(patch_features_py, m)?)?;
    m.add_function(wrap_pyfunction!(laws_responses_py, m)?)?;
    m.add_function(wrap_pyfunction!(laws_masks_py, m)?)?;
    m.add("LAWS_MASK_NAMES", LAWS_MASK_NAMES.to_vec())?;
    let py = m.py();
    let c = ClusterConfig::default();
    let cluster = PyDict::new(py);
    cluster.set_item("radius", as_written(c.radius))?;
    cluster.set_item("max_clusters", c.max_clusters)?;
    cluster.set_item("weight", as_written(c.weight))?;
    cluster.set_item("ratio_threshold", as_written(c.ratio_threshold))?;
    cluster.set_item("vote_threshold", as_written(c.vote_threshold))?;
    cluster.set_item("unknown_radius", c.unknown_radius.map(as_written))?;
    m.add("CLUSTER_DEFAULTS", cluster)?;
    let p = PatchConfig::default();
    let patch = PyDict::new(py);
    patch.set_item("patch_size", p.patch_size)?;
    patch.set_item("min_valid_fraction", as_written(p.min_valid_fraction))?;
    patch.set_item("height_edges_m", p.height_edges_m.map(as_written).to_vec())?;
    m.add("PATCH_DEFAULTS", patch)?;
    Ok(())
}
