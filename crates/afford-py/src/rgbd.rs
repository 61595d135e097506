//! `afford._core` RGB-D camera rig (seed 002): `KinectCamera`, `ColorCamera`, `CameraRig`,
//! `RgbdFrame`, `look_at` and `RGBD_DEFAULTS`; see `afford.rgbd` for the documented wrappers.

use afford_core::rgbd::{
    look_at, CameraPose, CameraRig, ColorCamera, DepthNoise, Intrinsics, KinectCamera, KinectEffects, Light,
    RenderOptions, RenderPath, RgbdFrame, FLOOR_ALBEDO, HIT_FLOOR, HIT_NOTHING, RIG_ROTATION, RIG_TRANSLATION_M,
};
use afford_core::scanner::Rotation3;
use afford_core::CoreError;
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::BindResult;
use crate::scanner::image_array;
use crate::scene::PyScene;
use crate::threads::detached;

type Matrix = [[f64; 3]; 3];
type IntrinsicsTuple = (usize, usize, f64, f64, f64, f64);

fn intrinsics(t: IntrinsicsTuple) -> Intrinsics {
    let (width, height, fx, fy, cx, cy) = t;
    Intrinsics { width, height, fx, fy, cx, cy }
}

fn intrinsics_tuple(i: &Intrinsics) -> IntrinsicsTuple {
    (i.width, i.height, i.fx, i.fy, i.cx, i.cy)
}

fn depth_noise(name: &str, coefficient_per_m: f64) -> BindResult<DepthNoise> {
    match name {
        "off" => Ok(DepthNoise::Off),
        "khoshelham" => Ok(DepthNoise::Khoshelham { coefficient_per_m }),
        "nguyen" => Ok(DepthNoise::Nguyen),
        other => Err(CoreError::invalid(
            "depth_noise",
            format!("{other:?}"),
            "must be \"off\", \"khoshelham\" or \"nguyen\"",
        )
        .into()),
    }
}

fn depth_noise_name(d: &DepthNoise) -> &'static str {
    match d {
        DepthNoise::Off => "off",
        DepthNoise::Khoshelham { .. } => "khoshelham",
        DepthNoise::Nguyen => "nguyen",
    }
}

/// The Khoshelham coefficient of `d` (the default's when another model is chosen).
fn depth_noise_per_m(d: &DepthNoise) -> f64 {
    match d {
        DepthNoise::Khoshelham { coefficient_per_m } => *coefficient_per_m,
        _ => match KinectEffects::default().depth_noise {
            DepthNoise::Khoshelham { coefficient_per_m } => coefficient_per_m,
            _ => f64::NAN,
        },
    }
}

fn effects_dict<'py>(py: Python<'py>, e: &KinectEffects) -> BindResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("min_depth_m", e.min_depth_m)?;
    d.set_item("max_depth_m", e.max_depth_m)?;
    d.set_item("depth_noise", depth_noise_name(&e.depth_noise))?;
    d.set_item("depth_noise_per_m", depth_noise_per_m(&e.depth_noise))?;
    d.set_item("disparity_step_px", e.disparity_step_px)?;
    d.set_item("baseline_m", e.baseline_m)?;
    d.set_item("edge_jump_fraction", e.edge_jump_fraction)?;
    d.set_item("edge_dropout", e.edge_dropout)?;
    d.set_item("black_albedo", e.black_albedo)?;
    d.set_item("black_dropout", e.black_dropout)?;
    Ok(d)
}

fn pose(position: [f64; 3], rotation: Matrix) -> BindResult<CameraPose> {
    Ok(CameraPose::new(position, rotation)?)
}

fn options(seed: u64, light: ([f64; 3], f64, f64), floor_albedo: [f64; 3], reference: bool) -> RenderOptions {
    RenderOptions {
        light: Light { direction: light.0, diffuse: light.1, ambient: light.2 },
        floor_albedo,
        seed,
        path: if reference { RenderPath::Reference } else { RenderPath::Fast },
    }
}

/// A rendered frame; see `afford.rgbd.RgbdFrame`.
#[pyclass(frozen, module = "afford._core", name = "RgbdFrame")]
pub struct PyRgbdFrame {
    inner: RgbdFrame,
}

fn rows3<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    data: &[[T; 3]],
    h: usize,
    w: usize,
) -> PyResult<Bound<'py, PyArray3<T>>> {
    PyArray1::from_iter(py, data.iter().flatten().copied()).reshape([h, w, 3])
}

#[pymethods]
impl PyRgbdFrame {
    /// `(width, height, fx, fy, cx, cy)`.
    #[getter]
    fn intrinsics(&self) -> IntrinsicsTuple {
        intrinsics_tuple(&self.inner.intrinsics)
    }

    /// Optical centre (world, m).
    #[getter]
    fn position(&self) -> [f64; 3] {
        self.inner.pose.position_m()
    }

    /// World-from-camera rotation (3, 3).
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        PyArray1::from_iter(py, self.inner.pose.rotation().iter().flatten().copied()).reshape([3, 3])
    }

    /// Depth (H, W) float32 (a copy).
    #[getter]
    fn depth<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        image_array(py, self.inner.depth_m.clone(), self.inner.height(), self.inner.width())
    }

    /// Colour (H, W, 3) uint8 (a copy).
    #[getter]
    fn rgb<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        rows3(py, &self.inner.rgb, self.inner.height(), self.inner.width())
    }

    /// Object index (H, W) int32 (a copy).
    #[getter]
    fn object_index<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i32>>> {
        image_array(py, self.inner.object_index.clone(), self.inner.height(), self.inner.width())
    }

    /// Validity (H, W) bool (a copy).
    #[getter]
    fn valid<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        image_array(py, self.inner.valid.clone(), self.inner.height(), self.inner.width())
    }

    /// Camera-frame points (H * W, 3) float32, NaN rows where not valid.
    fn points_camera<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let p = self.inner.points_camera();
        PyArray1::from_vec(py, p.into_flattened()).reshape([self.inner.depth_m.len(), 3])
    }

    /// World-frame points (H * W, 3) float32, NaN rows where not valid.
    fn points_world<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let p = self.inner.points_world();
        PyArray1::from_vec(py, p.into_flattened()).reshape([self.inner.depth_m.len(), 3])
    }
}

/// The Kinect; see `afford.rgbd.KinectCamera`.
#[pyclass(frozen, module = "afford._core", name = "KinectCamera")]
#[derive(Clone)]
pub struct PyKinectCamera {
    inner: KinectCamera,
}

#[pymethods]
impl PyKinectCamera {
    /// Validates the intrinsics `(width, height, fx, fy, cx, cy)` and every effect (all
    /// keywords required: the defaults are `RGBD_DEFAULTS`, read by `afford.rgbd`).
    #[new]
    #[pyo3(signature = (intrinsics, *, min_depth_m, max_depth_m, depth_noise, depth_noise_per_m, disparity_step_px,
        baseline_m, edge_jump_fraction, edge_dropout, black_albedo, black_dropout))]
    #[allow(clippy::too_many_arguments)] // one keyword per documented effect
    fn new(
        intrinsics: IntrinsicsTuple,
        min_depth_m: f64,
        max_depth_m: f64,
        depth_noise: &str,
        depth_noise_per_m: f64,
        disparity_step_px: f64,
        baseline_m: f64,
        edge_jump_fraction: f64,
        edge_dropout: f64,
        black_albedo: f64,
        black_dropout: f64,
    ) -> BindResult<Self> {
        let effects = KinectEffects {
            min_depth_m,
            max_depth_m,
            depth_noise: self::depth_noise(depth_noise, depth_noise_per_m)?,
            disparity_step_px,
            baseline_m,
            edge_jump_fraction,
            edge_dropout,
            black_albedo,
            black_dropout,
        };
        Ok(PyKinectCamera { inner: KinectCamera::new(self::intrinsics(intrinsics), effects)? })
    }

    /// `(width, height, fx, fy, cx, cy)`.
    #[getter]
    fn intrinsics(&self) -> IntrinsicsTuple {
        intrinsics_tuple(self.inner.intrinsics())
    }

    /// The effects as a dict.
    #[getter]
    fn effects<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyDict>> {
        effects_dict(py, self.inner.effects())
    }

    /// Renders with the GIL released.
    #[pyo3(signature = (scene, position, rotation, *, seed, light, floor_albedo, reference = false, threads = None))]
    #[allow(clippy::too_many_arguments)]
    fn render(
        &self,
        py: Python<'_>,
        scene: &PyScene,
        position: [f64; 3],
        rotation: Matrix,
        seed: u64,
        light: ([f64; 3], f64, f64),
        floor_albedo: [f64; 3],
        reference: bool,
        threads: Option<usize>,
    ) -> BindResult<PyRgbdFrame> {
        let pose = pose(position, rotation)?;
        let options = options(seed, light, floor_albedo, reference);
        let (camera, scene) = (&self.inner, &scene.inner);
        let inner = detached(py, threads, || camera.render(scene, &pose, &options))?;
        Ok(PyRgbdFrame { inner })
    }
}

/// The HD camera; see `afford.rgbd.ColorCamera`.
#[pyclass(frozen, module = "afford._core", name = "ColorCamera")]
#[derive(Clone)]
pub struct PyColorCamera {
    inner: ColorCamera,
}

#[pymethods]
impl PyColorCamera {
    /// Validates the intrinsics `(width, height, fx, fy, cx, cy)`.
    #[new]
    fn new(intrinsics: IntrinsicsTuple) -> BindResult<Self> {
        Ok(PyColorCamera { inner: ColorCamera::new(self::intrinsics(intrinsics))? })
    }

    /// `(width, height, fx, fy, cx, cy)`.
    #[getter]
    fn intrinsics(&self) -> IntrinsicsTuple {
        intrinsics_tuple(self.inner.intrinsics())
    }

    /// Renders with the GIL released.
    #[pyo3(signature = (scene, position, rotation, *, light, floor_albedo, reference = false, threads = None))]
    #[allow(clippy::too_many_arguments)]
    fn render(
        &self,
        py: Python<'_>,
        scene: &PyScene,
        position: [f64; 3],
        rotation: Matrix,
        light: ([f64; 3], f64, f64),
        floor_albedo: [f64; 3],
        reference: bool,
        threads: Option<usize>,
    ) -> BindResult<PyRgbdFrame> {
        let pose = pose(position, rotation)?;
        let options = options(0, light, floor_albedo, reference);
        let (camera, scene) = (&self.inner, &scene.inner);
        let inner = detached(py, threads, || camera.render(scene, &pose, &options))?;
        Ok(PyRgbdFrame { inner })
    }
}

/// The rig; see `afford.rgbd.CameraRig`.
#[pyclass(frozen, module = "afford._core", name = "CameraRig")]
pub struct PyCameraRig {
    inner: CameraRig,
}

#[pymethods]
impl PyCameraRig {
    /// Validates `rotation` (a rotation to 1e-3) and `translation_m` (m).
    #[new]
    fn new(
        kinect: &PyKinectCamera,
        color: &PyColorCamera,
        rotation: Matrix,
        translation_m: [f64; 3],
    ) -> BindResult<Self> {
        Ok(PyCameraRig { inner: CameraRig::new(kinect.inner, color.inner, rotation, translation_m)? })
    }

    /// R as given (3, 3).
    #[getter]
    fn rotation(&self) -> Matrix {
        *self.inner.rotation()
    }

    /// T (m).
    #[getter]
    fn translation_m(&self) -> [f64; 3] {
        self.inner.translation_m()
    }

    /// The HD camera's `(position, rotation)` for a Kinect pose.
    fn color_pose(&self, position: [f64; 3], rotation: Matrix) -> BindResult<([f64; 3], Rotation3)> {
        let p = self.inner.color_pose(&pose(position, rotation)?)?;
        Ok((p.position_m(), *p.rotation()))
    }

    /// Both frames, `(kinect, color)`, with the GIL released.
    #[pyo3(signature = (scene, position, rotation, *, seed, light, floor_albedo, reference = false, threads = None))]
    #[allow(clippy::too_many_arguments)]
    fn render(
        &self,
        py: Python<'_>,
        scene: &PyScene,
        position: [f64; 3],
        rotation: Matrix,
        seed: u64,
        light: ([f64; 3], f64, f64),
        floor_albedo: [f64; 3],
        reference: bool,
        threads: Option<usize>,
    ) -> BindResult<(PyRgbdFrame, PyRgbdFrame)> {
        let pose = pose(position, rotation)?;
        let options = options(seed, light, floor_albedo, reference);
        let (rig, scene) = (&self.inner, &scene.inner);
        let (k, c) = detached(py, threads, || rig.render(scene, &pose, &options))?;
        Ok((PyRgbdFrame { inner: k }, PyRgbdFrame { inner: c }))
    }

    /// Kinect pixel `(u, v)` at `depth_m` in the HD image (eqs. 3.8-3.12).
    fn project_pixel(&self, u: f64, v: f64, depth_m: f64) -> BindResult<(f64, f64)> {
        Ok(self.inner.project_pixel(u, v, depth_m)?)
    }

    /// The HD box `(x0, y0, x1, y1)` of a Kinect pixel box at `depth_m`.
    fn project_box(&self, u0: f64, v0: f64, u1: f64, v1: f64, depth_m: f64) -> BindResult<(f64, f64, f64, f64)> {
        let [a, b, c, d] = self.inner.project_box(u0, v0, u1, v1, depth_m)?;
        Ok((a, b, c, d))
    }
}

/// `(position, rotation)` of a camera at `eye` looking at `target`, image up towards `up`.
#[pyfunction(name = "look_at")]
fn py_look_at(eye: [f64; 3], target: [f64; 3], up: [f64; 3]) -> BindResult<([f64; 3], Rotation3)> {
    let p = look_at(eye, target, up)?;
    Ok((p.position_m(), *p.rotation()))
}

fn defaults(py: Python<'_>) -> BindResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("kinect_intrinsics", intrinsics_tuple(&Intrinsics::KINECT))?;
    d.set_item("color_intrinsics", intrinsics_tuple(&Intrinsics::COLOR))?;
    d.set_item("rig_rotation", RIG_ROTATION)?;
    d.set_item("rig_translation_m", RIG_TRANSLATION_M)?;
    d.set_item("kinect_effects", effects_dict(py, &KinectEffects::default())?)?;
    d.set_item("kinect_effects_off", effects_dict(py, &KinectEffects::off())?)?;
    let light = Light::default();
    d.set_item("light", (light.direction, light.diffuse, light.ambient))?;
    d.set_item("floor_albedo", FLOOR_ALBEDO)?;
    d.set_item("hit_floor", HIT_FLOOR)?;
    d.set_item("hit_nothing", HIT_NOTHING)?;
    Ok(d)
}

/// Adds this area's classes and functions to `afford._core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRgbdFrame>()?;
    m.add_class::<PyKinectCamera>()?;
    m.add_class::<PyColorCamera>()?;
    m.add_class::<PyCameraRig>()?;
    m.add_function(wrap_pyfunction!(py_look_at, m)?)?;
    m.add("RGBD_DEFAULTS", defaults(m.py()).map_err(PyErr::from)?)?;
    Ok(())
}
