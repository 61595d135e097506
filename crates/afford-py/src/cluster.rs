//! `afford._core.OnlineClusterer` (seed 003, Algorithm 1 and equations 1-2); see
//! `afford.learn.OnlineTraversability`. The patch features it clusters are in `features.rs`.

use afford_core::cluster::{Cluster, ClusterConfig, OnlineClusterer, N_DIMS};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::BindResult;
use crate::features::{as_written, shape_error};
use crate::threads::detached;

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

/// Registers the class, functions and constants.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyOnlineClusterer>()?;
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
    Ok(())
}
