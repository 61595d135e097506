//! `afford._core.SceneObject` and `afford._core.Scene`: handles on validated core objects.

use afford_core::scene::{scene_from_json, scene_to_json, Scene, SceneDocument, SceneObject, Shape};
use pyo3::prelude::*;

use crate::errors::BindResult;

/// One validated primitive resting on the ground (see `afford.Box`, `afford.Sphere`,
/// `afford.Cylinder`, which wrap it).
#[pyclass(frozen, module = "afford._core", name = "SceneObject")]
#[derive(Clone)]
pub struct PySceneObject {
    pub(crate) inner: SceneObject,
}

impl PySceneObject {
    fn validated(inner: SceneObject) -> BindResult<Self> {
        inner.validate("")?;
        Ok(PySceneObject { inner })
    }
}

#[pymethods]
impl PySceneObject {
    /// A box of full extents `size = (lx, ly, lz)` (m) centred at `(x, y, lz / 2)`, turned by `yaw` (rad).
    #[staticmethod]
    #[pyo3(name = "box", signature = (*, size, x, y, yaw = 0.0))]
    fn new_box(size: [f64; 3], x: f64, y: f64, yaw: f64) -> BindResult<Self> {
        Self::validated(SceneObject::new(Shape::Box { size }, x, y, yaw))
    }

    /// A sphere of `radius` (m) centred at `(x, y, radius)`.
    #[staticmethod]
    #[pyo3(signature = (*, radius, x, y))]
    fn sphere(radius: f64, x: f64, y: f64) -> BindResult<Self> {
        Self::validated(SceneObject::new(Shape::Sphere { radius }, x, y, 0.0))
    }

    /// A cylinder, upright or lying with its axis along `yaw` (rad).
    #[staticmethod]
    #[pyo3(signature = (*, radius, length, x, y, yaw = 0.0, lying = false))]
    fn cylinder(radius: f64, length: f64, x: f64, y: f64, yaw: f64, lying: bool) -> BindResult<Self> {
        Self::validated(SceneObject::new(Shape::Cylinder { radius, length, lying }, x, y, yaw))
    }

    /// `"box"`, `"sphere"`, `"upright_cylinder"` or `"lying_cylinder"` (the names of `afford.sim.OBJECT_KINDS`).
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.shape.kind()
    }

    /// Centre x (m).
    #[getter]
    fn x(&self) -> f64 {
        self.inner.x
    }

    /// Centre y (m).
    #[getter]
    fn y(&self) -> f64 {
        self.inner.y
    }

    /// Heading (rad).
    #[getter]
    fn yaw(&self) -> f64 {
        self.inner.yaw
    }

    /// Full extents of a box (m), else None.
    #[getter]
    fn size(&self) -> Option<(f64, f64, f64)> {
        match self.inner.shape {
            Shape::Box { size: [lx, ly, lz] } => Some((lx, ly, lz)),
            _ => None,
        }
    }

    /// Radius of a sphere or cylinder (m), else None.
    #[getter]
    fn radius(&self) -> Option<f64> {
        match self.inner.shape {
            Shape::Sphere { radius } | Shape::Cylinder { radius, .. } | Shape::Capsule { radius, .. } => Some(radius),
            _ => None,
        }
    }

    /// Length of a cylinder (m), else None.
    #[getter]
    fn length(&self) -> Option<f64> {
        match self.inner.shape {
            Shape::Cylinder { length, .. } | Shape::Capsule { length, .. } => Some(length),
            _ => None,
        }
    }

    /// Whether a cylinder lies on its side (False for other shapes).
    #[getter]
    fn lying(&self) -> bool {
        matches!(self.inner.shape, Shape::Cylinder { lying: true, .. })
    }

    /// World position of the centre (m).
    #[getter]
    fn center(&self) -> (f64, f64, f64) {
        let [x, y, z] = self.inner.center_m();
        (x, y, z)
    }

    /// Radius of the smallest sphere about the centre that holds the shape (m).
    #[getter]
    fn bounding_radius(&self) -> f64 {
        self.inner.shape.bounding_radius_m()
    }

    fn __repr__(&self) -> String {
        format!("SceneObject({:?})", self.inner)
    }
}

/// A validated scene: objects on flat ground (z = 0), no two interpenetrating.
#[pyclass(frozen, module = "afford._core", name = "Scene")]
pub struct PyScene {
    pub(crate) inner: Scene,
}

#[pymethods]
impl PyScene {
    /// Validates the objects and rejects overlapping pairs (`afford.SceneError`).
    #[new]
    #[pyo3(signature = (objects))]
    fn new(objects: Vec<PySceneObject>) -> BindResult<Self> {
        Ok(PyScene { inner: Scene::new(objects.into_iter().map(|o| o.inner).collect())? })
    }

    /// Parses and validates a scene from JSON text in the format of `standard_scene.json`.
    #[staticmethod]
    fn from_json(text: &str) -> BindResult<Self> {
        Ok(PyScene { inner: scene_from_json(text)? })
    }

    /// The objects as pretty JSON (`{"objects": [...]}`, no schema field: the datasets' column form).
    fn to_json(&self) -> String {
        scene_to_json(&self.inner)
    }

    /// Parses a scene file (schema 1 or 2, or none): the validated scene and its description.
    #[staticmethod]
    fn read_document(text: &str) -> BindResult<(Self, String)> {
        let doc = SceneDocument::from_json(text)?;
        Ok((PyScene { inner: doc.scene }, doc.description))
    }

    /// The scene file's text (`"schema": 2`, the description when not empty, the objects).
    #[pyo3(signature = (description = ""))]
    fn to_document(&self, description: &str) -> String {
        SceneDocument { scene: self.inner.clone(), description: description.to_owned() }.to_json()
    }

    /// The objects, in order.
    #[getter]
    fn objects(&self) -> Vec<PySceneObject> {
        self.inner.objects().iter().map(|&inner| PySceneObject { inner }).collect()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!("Scene(<{} objects>)", self.inner.len())
    }
}
