//! `afford._core.Scanner` and `afford._core.RangeImage`.

use afford_core::scanner::{CellSelection, RangeImage, RobotPose, ScanOptions, ScanPath, Scanner, ScannerConfig};
use afford_core::CoreError;
use std::sync::Arc;

use afford_core::scanner::ImagePool;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2, PyReadwriteArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::BindResult;
use crate::scene::PyScene;
use crate::threads::detached;

/// Converts Python `(row, col)` pairs into a core [`CellSelection`].
pub(crate) fn cell_selection(cells: Option<Vec<(i64, i64)>>) -> Result<Option<CellSelection>, CoreError> {
    let Some(cells) = cells else { return Ok(None) };
    let mut pairs = Vec::with_capacity(cells.len());
    for (r, c) in cells {
        match (usize::try_from(r), usize::try_from(c)) {
            (Ok(r), Ok(c)) => pairs.push((r, c)),
            _ => return Err(CoreError::invalid("cells", format!("({r}, {c})"), "cell indices must be >= 0")),
        }
    }
    CellSelection::new(pairs).map(Some)
}

fn scan_path(path: &str) -> Result<ScanPath, CoreError> {
    match path {
        "fast" => Ok(ScanPath::Fast),
        "reference" => Ok(ScanPath::Reference),
        other => Err(CoreError::invalid("path", format!("{other:?}"), "must be \"fast\" or \"reference\"")),
    }
}

/// The ray-cast laser scanner; see `afford.Scanner` for the documented wrapper.
#[pyclass(frozen, module = "afford._core", name = "Scanner")]
pub struct PyScanner {
    pub(crate) inner: Scanner,
}

#[pymethods]
impl PyScanner {
    /// Validates the configuration (angles in rad, lengths in m) and precomputes ray tables.
    /// Every keyword defaults to `ScannerConfig::default()` (exposed as `SCANNER_DEFAULTS`).
    #[new]
    #[pyo3(signature = (*, width = None, height = None, h_fov_rad = None, v_fov_rad = None,
        pitch_top_rad = None, max_range_m = None, mount_forward_m = None, mount_height_m = None))]
    #[allow(clippy::too_many_arguments)] // one keyword per documented scanner parameter
    fn new(
        width: Option<usize>,
        height: Option<usize>,
        h_fov_rad: Option<f64>,
        v_fov_rad: Option<f64>,
        pitch_top_rad: Option<f64>,
        max_range_m: Option<f64>,
        mount_forward_m: Option<f64>,
        mount_height_m: Option<f64>,
    ) -> BindResult<Self> {
        let d = ScannerConfig::default();
        let config = ScannerConfig {
            width: width.unwrap_or(d.width),
            height: height.unwrap_or(d.height),
            h_fov_rad: h_fov_rad.unwrap_or(d.h_fov_rad),
            v_fov_rad: v_fov_rad.unwrap_or(d.v_fov_rad),
            pitch_top_rad: pitch_top_rad.unwrap_or(d.pitch_top_rad),
            max_range_m: max_range_m.unwrap_or(d.max_range_m),
            mount_forward_m: mount_forward_m.unwrap_or(d.mount_forward_m),
            mount_height_m: mount_height_m.unwrap_or(d.mount_height_m),
        };
        Ok(PyScanner { inner: Scanner::new(config)? })
    }

    /// Columns (pixels).
    #[getter]
    fn width(&self) -> usize {
        self.inner.config().width
    }
    /// Rows (pixels).
    #[getter]
    fn height(&self) -> usize {
        self.inner.config().height
    }
    /// Horizontal field of view (rad).
    #[getter]
    fn h_fov_rad(&self) -> f64 {
        self.inner.config().h_fov_rad
    }
    /// Vertical field of view (rad).
    #[getter]
    fn v_fov_rad(&self) -> f64 {
        self.inner.config().v_fov_rad
    }
    /// Pitch of the image's top edge (rad).
    #[getter]
    fn pitch_top_rad(&self) -> f64 {
        self.inner.config().pitch_top_rad
    }
    /// Spare images held for the next scans (at most `MAX_SPARE_IMAGES`).
    #[getter]
    fn spare_images(&self) -> usize {
        self.inner.pool().len()
    }
    /// Range read by rays that hit nothing (m).
    #[getter]
    fn max_range_m(&self) -> f64 {
        self.inner.config().max_range_m
    }
    /// Scanner origin ahead of the robot centre (m).
    #[getter]
    fn mount_forward_m(&self) -> f64 {
        self.inner.config().mount_forward_m
    }
    /// Scanner origin above the ground (m).
    #[getter]
    fn mount_height_m(&self) -> f64 {
        self.inner.config().mount_height_m
    }

    /// Scans `scene` from `robot_pose = (x, y, yaw)`; the GIL is released meanwhile. The image
    /// comes from the scanner's pool of spare images and goes back to it when dropped. With
    /// `out` (a writeable C-contiguous `(height, width)` float32 array) the ranges are also
    /// copied into it.
    #[pyo3(signature = (scene, robot_pose, *, path = "fast", cells = None, noise_std_m = 0.0,
        noise_seed = 0, threads = None, out = None))]
    #[allow(clippy::too_many_arguments)] // the documented keywords of Scanner.scan
    fn scan(
        &self,
        py: Python<'_>,
        scene: &PyScene,
        robot_pose: (f64, f64, f64),
        path: &str,
        cells: Option<Vec<(i64, i64)>>,
        noise_std_m: f64,
        noise_seed: u64,
        threads: Option<usize>,
        out: Option<PyReadwriteArray2<'_, f32>>,
    ) -> BindResult<PyRangeImage> {
        let options = ScanOptions { path: scan_path(path)?, cells: cell_selection(cells)?, noise_std_m, noise_seed };
        let pose = RobotPose::new(robot_pose.0, robot_pose.1, robot_pose.2);
        let (h, w) = (self.inner.config().height, self.inner.config().width);
        let mut out = out;
        if let Some(array) = &out {
            if array.shape() != [h, w] || !array.is_c_contiguous() {
                return Err(CoreError::Shape {
                    name: "out".into(),
                    got: format!(
                        "{:?}{}",
                        array.shape(),
                        if array.is_c_contiguous() { "" } else { " (not C-contiguous)" }
                    ),
                    expected: format!("({h}, {w}) C-contiguous"),
                }
                .into());
            }
        }
        let (scanner, scene) = (&self.inner, &scene.inner);
        let inner = detached(py, threads, || scanner.scan(scene, pose, &options))?;
        if let Some(array) = out.as_mut() {
            if let Ok(dst) = array.as_slice_mut() {
                dst.copy_from_slice(&inner.ranges);
            }
        }
        Ok(PyRangeImage { inner, pool: Some(Arc::clone(self.inner.pool())) })
    }

    /// Scans `scene` from each row `(x, y, yaw)` of the `(N, 3)` float64 array `robot_poses`,
    /// in parallel over poses with the GIL released; returns N images in order.
    #[pyo3(signature = (scene, robot_poses, *, path = "fast", cells = None, noise_std_m = 0.0,
        noise_seed = 0, threads = None))]
    #[allow(clippy::too_many_arguments)] // the documented keywords of Scanner.scan_batch
    fn scan_batch(
        &self,
        py: Python<'_>,
        scene: &PyScene,
        robot_poses: PyReadonlyArray2<'_, f64>,
        path: &str,
        cells: Option<Vec<(i64, i64)>>,
        noise_std_m: f64,
        noise_seed: u64,
        threads: Option<usize>,
    ) -> BindResult<Vec<PyRangeImage>> {
        let options = ScanOptions { path: scan_path(path)?, cells: cell_selection(cells)?, noise_std_m, noise_seed };
        let array = robot_poses.as_array();
        if array.ncols() != 3 {
            return Err(CoreError::Shape {
                name: "robot_poses".into(),
                got: format!("{:?}", array.shape()),
                expected: "(N, 3)".into(),
            }
            .into());
        }
        let mut poses = Vec::with_capacity(array.nrows());
        for (i, row) in array.rows().into_iter().enumerate() {
            let pose = RobotPose::new(row[0], row[1], row[2]);
            // Name the offending row: "robot_poses[i].x" rather than "robot_pose.x".
            pose.validate().map_err(|e| match e {
                CoreError::InvalidParameter { name, value, reason } => CoreError::InvalidParameter {
                    name: name.replacen("robot_pose", &format!("robot_poses[{i}]"), 1),
                    value,
                    reason,
                },
                other => other,
            })?;
            poses.push(pose);
        }
        let (scanner, scene) = (&self.inner, &scene.inner);
        let images = detached(py, threads, || scanner.scan_batch(scene, &poses, &options))?;
        Ok(images.into_iter().map(|inner| PyRangeImage { inner, pool: Some(Arc::clone(scanner.pool())) }).collect())
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "Scanner(width={}, height={}, h_fov_rad={}, v_fov_rad={}, pitch_top_rad={}, max_range_m={}, mount_forward_m={}, mount_height_m={})",
            c.width, c.height, c.h_fov_rad, c.v_fov_rad, c.pitch_top_rad, c.max_range_m, c.mount_forward_m, c.mount_height_m
        )
    }
}

/// One scan; see `afford.RangeImage` for the documented wrapper. Every array getter returns
/// a new copy, so the buffers can go back to the scanner's pool when the image is dropped.
#[pyclass(frozen, module = "afford._core", name = "RangeImage")]
pub struct PyRangeImage {
    pub(crate) inner: RangeImage,
    /// Where the buffers go when the image is dropped (`None`: freed).
    pub(crate) pool: Option<Arc<ImagePool>>,
}

impl Drop for PyRangeImage {
    fn drop(&mut self) {
        if let Some(pool) = self.pool.take() {
            let empty = RangeImage {
                config: self.inner.config,
                robot_pose: self.inner.robot_pose,
                ranges: Vec::new(),
                hit: Vec::new(),
                object_index: Vec::new(),
                scanned: Vec::new(),
            };
            pool.recycle(std::mem::replace(&mut self.inner, empty));
        }
    }
}

/// `ScannerConfig::default()` as a dict of the constructor's keywords (`SCANNER_DEFAULTS`).
pub(crate) fn scanner_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let c = ScannerConfig::default();
    let d = PyDict::new(py);
    d.set_item("width", c.width)?;
    d.set_item("height", c.height)?;
    d.set_item("h_fov_rad", c.h_fov_rad)?;
    d.set_item("v_fov_rad", c.v_fov_rad)?;
    d.set_item("pitch_top_rad", c.pitch_top_rad)?;
    d.set_item("max_range_m", c.max_range_m)?;
    d.set_item("mount_forward_m", c.mount_forward_m)?;
    d.set_item("mount_height_m", c.mount_height_m)?;
    Ok(d)
}

/// An `(h, w)` array that takes over `data` (row-major) without copying it.
pub(crate) fn image_array<'py, T: numpy::Element>(
    py: Python<'py>,
    data: Vec<T>,
    h: usize,
    w: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    PyArray1::from_vec(py, data).reshape([h, w])
}

#[pymethods]
impl PyRangeImage {
    /// Columns (pixels).
    #[getter]
    fn width(&self) -> usize {
        self.inner.width()
    }
    /// Rows (pixels).
    #[getter]
    fn height(&self) -> usize {
        self.inner.height()
    }
    /// `(x, y, yaw)` of the robot (m, m, rad).
    #[getter]
    fn robot_pose(&self) -> (f64, f64, f64) {
        let p = self.inner.robot_pose;
        (p.x, p.y, p.yaw)
    }
    /// Range read by rays that hit nothing (m).
    #[getter]
    fn max_range_m(&self) -> f64 {
        self.inner.config.max_range_m
    }
    /// `(H, W)` float32 ranges (m).
    #[getter]
    fn ranges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        image_array(py, self.inner.ranges.clone(), self.inner.height(), self.inner.width())
    }
    /// `(H, W)` bool hit mask.
    #[getter]
    fn hit<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        image_array(py, self.inner.hit.clone(), self.inner.height(), self.inner.width())
    }
    /// `(H, W)` int32 object index (-1 ground, -2 nothing, -3 unscanned).
    #[getter]
    fn object_index<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i32>>> {
        image_array(py, self.inner.object_index.clone(), self.inner.height(), self.inner.width())
    }
    /// `(H, W)` bool: whether each pixel was cast.
    #[getter]
    fn scanned<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        image_array(py, self.inner.scanned.clone(), self.inner.height(), self.inner.width())
    }
    /// `(3,)` float64 scanner origin in the world frame (m).
    #[getter]
    fn origin<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.origin_m().to_vec())
    }
    /// `(H, W, 3)` float64 unit ray directions in the world frame.
    fn directions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let flat = self.inner.directions_world().into_flattened();
        PyArray1::from_vec(py, flat).reshape([self.inner.height(), self.inner.width(), 3])
    }

    fn __repr__(&self) -> String {
        let p = self.inner.robot_pose;
        format!("RangeImage({}x{}, robot_pose=({}, {}, {}))", self.inner.height(), self.inner.width(), p.x, p.y, p.yaw)
    }
}
