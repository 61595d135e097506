//! `afford._core.Scanner` and `afford._core.RangeImage`.

use afford_core::scanner::{CellSelection, RangeImage, RobotPose, ScanOptions, ScanPath, Scanner, ScannerConfig};
use afford_core::CoreError;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;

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
    inner: Scanner,
}

#[pymethods]
impl PyScanner {
    /// Validates the configuration (angles in rad, lengths in m) and precomputes ray tables.
    #[new]
    #[pyo3(signature = (*, width = 720, height = 720, h_fov = std::f64::consts::PI,
        v_fov = 82.8_f64.to_radians(), pitch_top = 10.0_f64.to_radians(), max_range_m = 10.0,
        mount_forward_m = 0.18, mount_height_m = 0.40))]
    #[allow(clippy::too_many_arguments)] // one keyword per documented scanner parameter
    fn new(
        width: usize,
        height: usize,
        h_fov: f64,
        v_fov: f64,
        pitch_top: f64,
        max_range_m: f64,
        mount_forward_m: f64,
        mount_height_m: f64,
    ) -> BindResult<Self> {
        let config = ScannerConfig {
            width,
            height,
            h_fov_rad: h_fov,
            v_fov_rad: v_fov,
            pitch_top_rad: pitch_top,
            max_range_m,
            mount_forward_m,
            mount_height_m,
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
    fn h_fov(&self) -> f64 {
        self.inner.config().h_fov_rad
    }
    /// Vertical field of view (rad).
    #[getter]
    fn v_fov(&self) -> f64 {
        self.inner.config().v_fov_rad
    }
    /// Pitch of the image's top edge (rad).
    #[getter]
    fn pitch_top(&self) -> f64 {
        self.inner.config().pitch_top_rad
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

    /// Scans `scene` from `robot_pose = (x, y, yaw)`; the GIL is released meanwhile.
    #[pyo3(signature = (scene, robot_pose, *, path = "fast", cells = None, noise_std_m = 0.0,
        noise_seed = 0, threads = None))]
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
    ) -> BindResult<PyRangeImage> {
        let options = ScanOptions { path: scan_path(path)?, cells: cell_selection(cells)?, noise_std_m, noise_seed };
        let pose = RobotPose::new(robot_pose.0, robot_pose.1, robot_pose.2);
        let (scanner, scene) = (&self.inner, &scene.inner);
        let inner = detached(py, threads, || scanner.scan(scene, pose, &options))?;
        Ok(PyRangeImage { inner })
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
        Ok(images.into_iter().map(|inner| PyRangeImage { inner }).collect())
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "Scanner(width={}, height={}, h_fov={}, v_fov={}, pitch_top={}, max_range_m={}, mount_forward_m={}, mount_height_m={})",
            c.width, c.height, c.h_fov_rad, c.v_fov_rad, c.pitch_top_rad, c.max_range_m, c.mount_forward_m, c.mount_height_m
        )
    }
}

/// One scan; see `afford.RangeImage` for the documented wrapper. Every array getter returns
/// a new copy.
#[pyclass(frozen, module = "afford._core", name = "RangeImage")]
pub struct PyRangeImage {
    pub(crate) inner: RangeImage,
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
