//! `afford._core.Perception` and `reregister` (seed 003's per-frame perception,
//! `afford_core::perception`); see `afford.online.navigation`.

use afford_core::cluster::N_DIMS;
use afford_core::features::patches::PatchConfig;
use afford_core::perception::{reregister, FrameInput, GivenFeatures, Perception, PerceptionConfig, WorldGrid};
use afford_core::CoreError;
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::cluster::PyOnlineClusterer;
use crate::errors::BindResult;
use crate::threads::detached;

fn shape_error(name: &str, got: &[usize], expected: &str) -> CoreError {
    CoreError::Shape { name: name.into(), got: format!("{got:?}"), expected: expected.into() }
}

fn points3<'a>(name: &str, a: &'a PyReadonlyArray3<'_, f32>) -> BindResult<(usize, usize, &'a [[f32; 3]])> {
    let s = a.shape();
    if s[2] != 3 {
        return Err(shape_error(name, s, "(H, W, 3)").into());
    }
    let flat = a.as_slice().map_err(|_| shape_error(name, s, "a C-contiguous (H, W, 3) array"))?;
    Ok((s[0], s[1], flat.as_chunks::<3>().0))
}

fn image<'a, T: numpy::Element>(name: &str, a: &'a PyReadonlyArray2<'_, T>, h: usize, w: usize) -> BindResult<&'a [T]> {
    if a.shape() != [h, w] {
        return Err(shape_error(name, a.shape(), &format!("({h}, {w})")).into());
    }
    Ok(a.as_slice().map_err(|_| shape_error(name, a.shape(), "a C-contiguous array"))?)
}

fn xy_rows<'a>(name: &str, a: &'a PyReadonlyArray2<'_, f64>) -> BindResult<&'a [[f64; 2]]> {
    if a.shape()[1] != 2 {
        return Err(shape_error(name, a.shape(), "(k, 2)").into());
    }
    let flat = a.as_slice().map_err(|_| shape_error(name, a.shape(), "a C-contiguous (k, 2) array"))?;
    Ok(flat.as_chunks::<2>().0)
}

fn features_array<'py>(py: Python<'py>, rows: &[[f32; N_DIMS]]) -> BindResult<Bound<'py, PyArray2<f32>>> {
    let flat = PyArray1::from_slice(py, rows.as_flattened());
    Ok(flat.reshape([rows.len(), N_DIMS])?)
}

/// Labelled features and their truth tags.
type Labelled<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray1<i64>>);

/// The per-frame perception of one navigation run: the queue of local maps and the
/// elevation, prediction and experience grids. GIL released in every call.
#[pyclass(module = "afford._core", name = "Perception")]
pub struct PyPerception {
    inner: Perception,
}

#[pymethods]
impl PyPerception {
    #[new]
    #[pyo3(signature = (origin_m, cell_m, shape, *, queue_size, local_side_m, vote_stride, patch_size, min_valid_fraction, height_edges_m))]
    #[allow(clippy::too_many_arguments)] // the documented keywords
    fn new(
        origin_m: (f64, f64),
        cell_m: f64,
        shape: (usize, usize),
        queue_size: usize,
        local_side_m: f64,
        vote_stride: usize,
        patch_size: usize,
        min_valid_fraction: f32,
        height_edges_m: [f32; 4],
    ) -> BindResult<Self> {
        let grid = WorldGrid { origin_m: [origin_m.0, origin_m.1], cell_m, nx: shape.1, ny: shape.0 };
        let config = PerceptionConfig {
            queue_size,
            local_side_m,
            local_cell_m: cell_m,
            vote_stride,
            patch: PatchConfig { patch_size, min_valid_fraction, height_edges_m },
        };
        Ok(PyPerception { inner: Perception::new(grid, config)? })
    }

    /// One frame; returns `features`, `patch_index`, `tags`, `predictions` (or None), `grid`
    /// `(rows, cols, row_offset, col_offset)`, `n_local`, `n_voted`.
    #[pyo3(signature = (points_m, valid, grey, height_above_ground_m, truth_class, true_pose, localized_pose, classifier=None, given=None, threads=None))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)] // the documented arguments
    fn frame<'py>(
        &mut self,
        py: Python<'py>,
        points_m: PyReadonlyArray3<'_, f32>,
        valid: PyReadonlyArray2<'_, bool>,
        grey: PyReadonlyArray2<'_, f32>,
        height_above_ground_m: PyReadonlyArray2<'_, f32>,
        truth_class: Option<PyReadonlyArray2<'_, u8>>,
        true_pose: [f64; 6],
        localized_pose: [f64; 3],
        classifier: Option<PyRef<'_, PyOnlineClusterer>>,
        given: Option<(PyReadonlyArray2<'_, f32>, PyReadonlyArray2<'_, f64>, PyReadonlyArray1<'_, i64>)>,
        threads: Option<usize>,
    ) -> BindResult<Bound<'py, PyDict>> {
        let (h, w, points) = points3("points_m", &points_m)?;
        let input = FrameInput {
            height: h,
            width: w,
            points_m: points,
            valid: image("valid", &valid, h, w)?,
            grey: image("grey", &grey, h, w)?,
            height_above_ground_m: image("height_above_ground_m", &height_above_ground_m, h, w)?,
            truth_class: truth_class.as_ref().map(|t| image("truth_class", t, h, w)).transpose()?,
        };
        let given_features = match &given {
            None => None,
            Some((x, centres, index)) => {
                if x.shape()[1] != N_DIMS {
                    return Err(shape_error("features", x.shape(), "(n, 13)").into());
                }
                let flat =
                    x.as_slice().map_err(|_| shape_error("features", x.shape(), "a C-contiguous (n, 13) array"))?;
                Some(GivenFeatures {
                    features: flat.as_chunks::<N_DIMS>().0,
                    centres_xy_m: xy_rows("centres_xy_m", centres)?,
                    patch_index: index
                        .as_slice()
                        .map_err(|_| shape_error("patch_index", index.shape(), "a contiguous 1-D array"))?,
                })
            }
        };
        let model = classifier.as_ref().map(|c| &c.inner);
        let inner = &mut self.inner;
        let out =
            detached(py, threads, || inner.frame(&input, &true_pose, &localized_pose, model, given_features.as_ref()))?;
        let d = PyDict::new(py);
        d.set_item("features", features_array(py, &out.features)?)?;
        d.set_item("patch_index", PyArray1::from_vec(py, out.patch_index))?;
        d.set_item("tags", PyArray1::from_vec(py, out.tags))?;
        d.set_item("predictions", out.predictions.map(|p| PyArray1::from_vec(py, p)))?;
        d.set_item("grid", (out.grid.rows, out.grid.cols, out.grid.row_offset, out.grid.col_offset))?;
        d.set_item("n_local", out.n_local)?;
        d.set_item("n_voted", out.n_voted)?;
        Ok(d)
    }

    /// `(features (m, 13), tags (m,))` of the unused queued features in the local-map cells of
    /// the world points `(k, 2)`; marks them used.
    fn label<'py>(&mut self, py: Python<'py>, points_xy_m: PyReadonlyArray2<'_, f64>) -> BindResult<Labelled<'py>> {
        let points = xy_rows("points_xy_m", &points_xy_m)?;
        let inner = &mut self.inner;
        let (x, tags) = detached(py, None, || inner.label(points))?;
        Ok((features_array(py, &x)?, PyArray1::from_vec(py, tags)))
    }

    /// Blocks the world cells of the points `(k, 2)`; returns how many were new.
    fn mark_blocked(&mut self, points_xy_m: PyReadonlyArray2<'_, f64>) -> BindResult<usize> {
        Ok(self.inner.mark_blocked(xy_rows("points_xy_m", &points_xy_m)?))
    }

    /// A copy of the elevation grid `(ny, nx)` float32 (NaN: never observed).
    #[getter]
    fn elevation_m<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f32>>> {
        let g = self.inner.grid();
        Ok(PyArray1::from_slice(py, self.inner.elevation_m()).reshape([g.ny, g.nx])?)
    }

    /// A copy of the prediction grid `(ny, nx)` int8.
    #[getter]
    fn prediction<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<i8>>> {
        let g = self.inner.grid();
        Ok(PyArray1::from_slice(py, self.inner.prediction()).reshape([g.ny, g.nx])?)
    }

    /// A copy of the experience grid `(ny, nx)` bool.
    #[getter]
    fn blocked<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<bool>>> {
        let g = self.inner.grid();
        Ok(PyArray1::from_slice(py, self.inner.blocked()).reshape([g.ny, g.nx])?)
    }

    #[getter]
    fn frames_pushed(&self) -> u64 {
        self.inner.frames_pushed()
    }

    #[getter]
    fn queue_len(&self) -> usize {
        self.inner.queue_len()
    }

    #[getter]
    fn n_unlabelled(&self) -> usize {
        self.inner.n_unlabelled()
    }
}

/// The frame's points `(H, W, 3)` re-expressed through the localized pose (float32).
#[pyfunction]
#[pyo3(name = "reregister")]
pub fn reregister_py<'py>(
    py: Python<'py>,
    points_m: PyReadonlyArray3<'_, f32>,
    true_pose: [f64; 6],
    localized_pose: [f64; 3],
) -> BindResult<Bound<'py, PyArray3<f32>>> {
    let (h, w, points) = points3("points_m", &points_m)?;
    let out = reregister(points, &true_pose, &localized_pose);
    Ok(PyArray1::from_slice(py, out.as_flattened()).reshape([h, w, 3])?)
}

/// Registers the class and the function.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPerception>()?;
    m.add_function(wrap_pyfunction!(reregister_py, m)?)?;
    // The one home of the local map's side, the queue length and the vote stride.
    let defaults = PerceptionConfig::default();
    let d = PyDict::new(m.py());
    d.set_item("queue_size", defaults.queue_size)?;
    d.set_item("local_side_m", defaults.local_side_m)?;
    d.set_item("vote_stride", defaults.vote_stride)?;
    m.add("PERCEPTION_DEFAULTS", d)?;
    Ok(())
}
