//! `afford._core.Terrain` and `afford._core.StereoCamera` (seed 003); see `afford.camera`.

use afford_core::camera::{Camera, CameraConfig, PixelClass};
use afford_core::terrain::{Obstacle, ObstacleKind, SurfaceClass, Terrain};
use afford_core::CoreError;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::BindResult;
use crate::scanner::image_array;
use crate::threads::detached;

fn shape_error(name: &str, got: &[usize], expected: String) -> CoreError {
    CoreError::Shape { name: name.into(), got: format!("{got:?}"), expected }
}

const OBSTACLE_KEYS: [&str; 6] = ["kind", "x_m", "y_m", "yaw_rad", "radius_m", "length_m"];

fn obstacle(i: usize, d: &Bound<'_, PyDict>) -> BindResult<Obstacle> {
    for key in d.keys() {
        let key: String = key.extract()?;
        if !OBSTACLE_KEYS.contains(&key.as_str()) {
            return Err(CoreError::invalid(
                format!("obstacles[{i}]"),
                format!("{key:?}"),
                format!("unknown key; expected {OBSTACLE_KEYS:?}"),
            )
            .into());
        }
    }
    let number = |key: &str, default: Option<f64>| -> BindResult<f64> {
        match d.get_item(key)? {
            Some(v) => Ok(v.extract::<f64>()?),
            None => default
                .ok_or_else(|| CoreError::invalid(format!("obstacles[{i}].{key}"), "missing", "is required").into()),
        }
    };
    let kind: String = match d.get_item("kind")? {
        Some(v) => v.extract()?,
        None => return Err(CoreError::invalid(format!("obstacles[{i}].kind"), "missing", "is required").into()),
    };
    let Some(kind) = ObstacleKind::ALL.into_iter().find(|k| k.name() == kind) else {
        return Err(CoreError::invalid(
            format!("obstacles[{i}].kind"),
            format!("{kind:?}"),
            "must be \"log\" or \"tree\"",
        )
        .into());
    };
    Ok(Obstacle {
        kind,
        x_m: number("x_m", None)?,
        y_m: number("y_m", None)?,
        yaw_rad: number("yaw_rad", Some(0.0))?,
        radius_m: number("radius_m", None)?,
        length_m: number("length_m", None)?,
    })
}

/// The outdoor terrain of seed 003; see `afford.camera.Terrain` for the documented wrapper.
#[pyclass(frozen, module = "afford._core", name = "Terrain")]
pub struct PyTerrain {
    pub(crate) inner: Terrain,
}

#[pymethods]
impl PyTerrain {
    /// Validates and copies the arrays: heights (ny, nx) float32, surface codes (ny-1, nx-1) uint8.
    #[new]
    #[pyo3(signature = (origin_m, cell_m, heights_m, surface, obstacles, texture_seed = 0))]
    fn new(
        origin_m: (f64, f64),
        cell_m: f64,
        heights_m: PyReadonlyArray2<'_, f32>,
        surface: PyReadonlyArray2<'_, u8>,
        obstacles: Vec<Bound<'_, PyDict>>,
        texture_seed: u64,
    ) -> BindResult<Self> {
        let (ny, nx) = (heights_m.shape()[0], heights_m.shape()[1]);
        if nx < 2 || ny < 2 {
            return Err(shape_error("heights_m", heights_m.shape(), "(ny, nx) with nx, ny >= 2".into()).into());
        }
        if surface.shape() != [ny - 1, nx - 1] {
            return Err(shape_error("surface", surface.shape(), format!("({}, {})", ny - 1, nx - 1)).into());
        }
        let heights = heights_m.as_array().iter().copied().collect();
        let mut classes = Vec::with_capacity((nx - 1) * (ny - 1));
        for (k, &code) in surface.as_array().iter().enumerate() {
            let class = SurfaceClass::ALL.get(usize::from(code)).copied().ok_or_else(|| {
                CoreError::invalid(
                    format!("surface[{}, {}]", k / (nx - 1), k % (nx - 1)),
                    code,
                    "must be 0 (ground), 1 (tall_grass) or 2 (dense_grass)",
                )
            })?;
            classes.push(class);
        }
        let obstacles = obstacles.iter().enumerate().map(|(i, d)| obstacle(i, d)).collect::<BindResult<Vec<_>>>()?;
        let inner = Terrain {
            origin_m: [origin_m.0, origin_m.1],
            cell_m,
            nx,
            ny,
            heights_m: heights,
            surface: classes,
            obstacles,
            texture_seed,
        };
        inner.validate()?;
        Ok(PyTerrain { inner })
    }

    /// World `(x, y)` of node (0, 0) (m).
    #[getter]
    fn origin_m(&self) -> (f64, f64) {
        (self.inner.origin_m[0], self.inner.origin_m[1])
    }

    /// Node spacing (m).
    #[getter]
    fn cell_m(&self) -> f64 {
        self.inner.cell_m
    }

    /// Seed of the procedural texture.
    #[getter]
    fn texture_seed(&self) -> u64 {
        self.inner.texture_seed
    }

    /// `(x_min, y_min, x_max, y_max)` (m).
    #[getter]
    fn bounds_m(&self) -> (f64, f64, f64, f64) {
        let [a, b, c, d] = self.inner.bounds_m();
        (a, b, c, d)
    }

    /// Node heights, (ny, nx) float32 (a copy).
    #[getter]
    fn heights_m<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<f32>>> {
        let t = &self.inner;
        Ok(PyArray1::from_slice(py, &t.heights_m).reshape([t.ny, t.nx])?)
    }

    /// Surface codes, (ny - 1, nx - 1) uint8 (a copy).
    #[getter]
    fn surface<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyArray2<u8>>> {
        surface_codes(py, &self.inner)
    }

    /// The obstacles as dicts (kind, x_m, y_m, yaw_rad, radius_m, length_m).
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> BindResult<Vec<Bound<'py, PyDict>>> {
        obstacle_dicts(py, &self.inner)
    }

    /// Ground height at `(x, y)` on the triangulated surface the camera sees (m).
    fn surface_height_at(&self, x_m: f64, y_m: f64) -> f64 {
        self.inner.surface_height_at(x_m, y_m)
    }
}

/// The stereo-like camera of seed 003; see `afford.camera.StereoCamera`.
#[pyclass(frozen, module = "afford._core", name = "StereoCamera")]
pub struct PyStereoCamera {
    inner: Camera,
}

#[pymethods]
impl PyStereoCamera {
    /// Validates the configuration (angles in rad, lengths in m).
    #[new]
    // Every keyword is required: the defaults live in `CameraConfig::default()`, exposed as
    // `CAMERA_DEFAULTS`, which `afford.camera.StereoCamera` reads.
    #[pyo3(signature = (*, width, height, h_fov_rad, mount_forward_m, mount_height_m, mount_pitch_down_rad, max_range_m,
        render_range_m, baseline_m, disparity_noise_px, dropout_base, dropout_far, dropout_untextured,
        texture_contrast_ref, seed))]
    #[allow(clippy::too_many_arguments)] // one keyword per documented camera parameter
    fn new(
        width: usize,
        height: usize,
        h_fov_rad: f64,
        mount_forward_m: f64,
        mount_height_m: f64,
        mount_pitch_down_rad: f64,
        max_range_m: f64,
        render_range_m: f64,
        baseline_m: f64,
        disparity_noise_px: f64,
        dropout_base: f64,
        dropout_far: f64,
        dropout_untextured: f64,
        texture_contrast_ref: f64,
        seed: u64,
    ) -> BindResult<Self> {
        let config = CameraConfig {
            width,
            height,
            h_fov_rad,
            mount_forward_m,
            mount_height_m,
            mount_pitch_down_rad,
            max_range_m,
            render_range_m,
            baseline_m,
            disparity_noise_px,
            dropout_base,
            dropout_far,
            dropout_untextured,
            texture_contrast_ref,
            seed,
        };
        Ok(PyStereoCamera { inner: Camera::new(config)? })
    }

    /// The configuration as a dict.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyDict>> {
        config_dict(py, self.inner.config())
    }

    /// Focal length (pixels).
    #[getter]
    fn focal_px(&self) -> f64 {
        self.inner.config().focal_px()
    }

    /// Renders one frame with the GIL released: a dict of `points_m` (H, W, 3) float32,
    /// `valid` (H, W) bool, `range_m`, `grey`, `height_above_ground_m` (H, W) float32,
    /// `truth_class` (H, W) uint8, `origin_m` (3,) and `rotation` (3, 3) float64.
    #[pyo3(signature = (terrain, robot_pose, frame_index = 0, *, threads = None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        terrain: &PyTerrain,
        robot_pose: (f64, f64, f64, f64, f64, f64),
        frame_index: u64,
        threads: Option<usize>,
    ) -> BindResult<Bound<'py, PyDict>> {
        let (x, y, z, yaw, pitch, roll) = robot_pose;
        let (camera, terrain) = (&self.inner, &terrain.inner);
        let f = detached(py, threads, || camera.render(terrain, [x, y, z, yaw, pitch, roll], frame_index))?;
        let (h, w) = (f.height, f.width);
        let d = PyDict::new(py);
        // The frame is ours: its buffers become the arrays without a copy.
        d.set_item("points_m", PyArray1::from_vec(py, f.points_m.into_flattened()).reshape([h, w, 3])?)?;
        d.set_item("valid", image_array(py, f.valid, h, w)?)?;
        d.set_item("range_m", image_array(py, f.range_m, h, w)?)?;
        d.set_item("grey", image_array(py, f.grey, h, w)?)?;
        d.set_item("height_above_ground_m", image_array(py, f.height_above_ground_m, h, w)?)?;
        d.set_item("truth_class", image_array(py, f.truth_class, h, w)?)?;
        d.set_item("origin_m", PyArray1::from_slice(py, &f.origin_m))?;
        d.set_item("rotation", PyArray1::from_iter(py, f.rotation.iter().flatten().copied()).reshape([3, 3])?)?;
        Ok(d)
    }
}

/// A camera configuration as the dict `StereoCamera(**config)` takes.
fn config_dict<'py>(py: Python<'py>, c: &CameraConfig) -> BindResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("width", c.width)?;
    d.set_item("height", c.height)?;
    d.set_item("h_fov_rad", c.h_fov_rad)?;
    d.set_item("mount_forward_m", c.mount_forward_m)?;
    d.set_item("mount_height_m", c.mount_height_m)?;
    d.set_item("mount_pitch_down_rad", c.mount_pitch_down_rad)?;
    d.set_item("max_range_m", c.max_range_m)?;
    d.set_item("render_range_m", c.render_range_m)?;
    d.set_item("baseline_m", c.baseline_m)?;
    d.set_item("disparity_noise_px", c.disparity_noise_px)?;
    d.set_item("dropout_base", c.dropout_base)?;
    d.set_item("dropout_far", c.dropout_far)?;
    d.set_item("dropout_untextured", c.dropout_untextured)?;
    d.set_item("texture_contrast_ref", c.texture_contrast_ref)?;
    d.set_item("seed", c.seed)?;
    Ok(d)
}

/// A terrain's surface classes as a `(ny - 1, nx - 1)` array of codes in `SurfaceClass::ALL`
/// order (the Python side's `SURFACE_CLASSES`).
pub(crate) fn surface_codes<'py>(py: Python<'py>, t: &Terrain) -> BindResult<Bound<'py, PyArray2<u8>>> {
    let codes = t.surface.iter().map(|c| c.code());
    Ok(PyArray1::from_iter(py, codes).reshape([t.ny - 1, t.nx - 1])?)
}

/// A terrain's obstacles as dicts with `kind`, `x_m`, `y_m`, `yaw_rad`, `radius_m`, `length_m`:
/// the form `Terrain(obstacles=...)` takes back.
pub(crate) fn obstacle_dicts<'py>(py: Python<'py>, t: &Terrain) -> BindResult<Vec<Bound<'py, PyDict>>> {
    t.obstacles
        .iter()
        .map(|o| {
            let d = PyDict::new(py);
            d.set_item("kind", o.kind.name())?;
            d.set_item("x_m", o.x_m)?;
            d.set_item("y_m", o.y_m)?;
            d.set_item("yaw_rad", o.yaw_rad)?;
            d.set_item("radius_m", o.radius_m)?;
            d.set_item("length_m", o.length_m)?;
            Ok(d)
        })
        .collect()
}

/// Registers the classes and the class-name tables.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTerrain>()?;
    m.add_class::<PyStereoCamera>()?;
    m.add("SURFACE_CLASSES", SurfaceClass::ALL.map(SurfaceClass::name).to_vec())?;
    m.add("PIXEL_CLASSES", PixelClass::ALL.map(PixelClass::name).to_vec())?;
    m.add("CAMERA_DEFAULTS", config_dict(m.py(), &CameraConfig::default())?)?;
    Ok(())
}
