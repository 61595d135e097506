//! `afford._core.SceneObject` and `afford._core.Scene`: handles on validated core objects.

use afford_core::scene::{
    scene_from_json, scene_to_json, Appearance, Scene, SceneDocument, SceneObject, Shape, Texture,
};
use afford_core::CoreError;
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

    /// An ellipsoid of `semi_axes = (a, b, c)` (m) resting on its c pole.
    #[staticmethod]
    #[pyo3(signature = (*, semi_axes, x, y, yaw = 0.0))]
    fn ellipsoid(semi_axes: [f64; 3], x: f64, y: f64, yaw: f64) -> BindResult<Self> {
        Self::validated(SceneObject::new(Shape::Ellipsoid { semi_axes }, x, y, yaw))
    }

    /// A capsule of `radius` and tip-to-tip `length` (m), upright or lying along `yaw`.
    #[staticmethod]
    #[pyo3(signature = (*, radius, length, x, y, yaw = 0.0, lying = false))]
    fn capsule(radius: f64, length: f64, x: f64, y: f64, yaw: f64, lying: bool) -> BindResult<Self> {
        Self::validated(SceneObject::new(Shape::Capsule { radius, length, lying }, x, y, yaw))
    }

    /// An open-topped hollow cylinder (a cup).
    #[staticmethod]
    #[pyo3(signature = (*, outer_radius, height, wall_thickness, bottom_thickness, x, y, yaw = 0.0))]
    fn hollow_cylinder(
        outer_radius: f64,
        height: f64,
        wall_thickness: f64,
        bottom_thickness: f64,
        x: f64,
        y: f64,
        yaw: f64,
    ) -> BindResult<Self> {
        let shape = Shape::HollowCylinder { outer_radius, height, wall_thickness, bottom_thickness };
        Self::validated(SceneObject::new(shape, x, y, yaw))
    }

    /// A cone frustum standing upright.
    #[staticmethod]
    #[pyo3(signature = (*, bottom_radius, top_radius, height, x, y, yaw = 0.0))]
    fn frustum(bottom_radius: f64, top_radius: f64, height: f64, x: f64, y: f64, yaw: f64) -> BindResult<Self> {
        Self::validated(SceneObject::new(Shape::Frustum { bottom_radius, top_radius, height }, x, y, yaw))
    }

    /// Rigid `parts` (placed in the compound's frame) with one identity.
    #[staticmethod]
    #[pyo3(signature = (*, parts, x, y, yaw = 0.0))]
    fn compound(parts: Vec<PySceneObject>, x: f64, y: f64, yaw: f64) -> BindResult<Self> {
        let parts = parts.into_iter().map(|p| p.inner).collect();
        Self::validated(SceneObject::new(Shape::Compound { parts }, x, y, yaw))
    }

    /// This object with a base height, tilt, fixedness and appearance (`texture_json`: the
    /// scene file's texture record, e.g. `{"kind": "stripes", "period_m": 0.02, "color": [1, 0, 0]}`).
    #[pyo3(signature = (*, z = 0.0, pitch = 0.0, roll = 0.0, fixed = false, color = afford_core::scene::DEFAULT_COLOR, texture_json = None, seed = 0))]
    #[allow(clippy::too_many_arguments)]
    fn placed(
        &self,
        z: f64,
        pitch: f64,
        roll: f64,
        fixed: bool,
        color: [f64; 3],
        texture_json: Option<&str>,
        seed: u64,
    ) -> BindResult<Self> {
        let texture = match texture_json {
            None => Texture::Uniform,
            Some(text) => serde_json::from_str(text).map_err(|e| CoreError::invalid("texture", text, e.to_string()))?,
        };
        let object =
            self.inner.clone().at_height(z).tilted(pitch, roll).with_fixed(fixed).with_appearance(Appearance {
                color,
                texture,
                seed,
            });
        Self::validated(object)
    }

    /// `"box"`, `"sphere"`, `"upright_cylinder"`, `"lying_cylinder"` (the names of
    /// `afford.sim.OBJECT_KINDS`), `"ellipsoid"`, `"upright_capsule"`, `"lying_capsule"`,
    /// `"hollow_cylinder"`, `"frustum"` or `"compound"`.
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

    /// Height the base rests at (m).
    #[getter]
    fn z(&self) -> f64 {
        self.inner.z
    }

    /// Tilt about y after the yaw (rad; compound parts only).
    #[getter]
    fn pitch(&self) -> f64 {
        self.inner.pitch
    }

    /// Tilt about x after yaw and pitch (rad; compound parts only).
    #[getter]
    fn roll(&self) -> f64 {
        self.inner.roll
    }

    /// Never moves in physics.
    #[getter]
    fn fixed(&self) -> bool {
        self.inner.fixed
    }

    /// Base colour `(r, g, b)` in [0, 1].
    #[getter]
    fn color(&self) -> (f64, f64, f64) {
        let [r, g, b] = self.inner.appearance.color;
        (r, g, b)
    }

    /// The texture as the scene file's JSON record.
    #[getter]
    fn texture_json(&self) -> String {
        // Plain numbers and strings always serialise.
        serde_json::to_string(&self.inner.appearance.texture).unwrap_or_default()
    }

    /// The texture's seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.appearance.seed
    }

    /// Semi-axes of an ellipsoid (m), else None.
    #[getter]
    fn semi_axes(&self) -> Option<(f64, f64, f64)> {
        match self.inner.shape {
            Shape::Ellipsoid { semi_axes: [a, b, c] } => Some((a, b, c)),
            _ => None,
        }
    }

    /// Outer radius of a hollow cylinder (m), else None.
    #[getter]
    fn outer_radius(&self) -> Option<f64> {
        match self.inner.shape {
            Shape::HollowCylinder { outer_radius, .. } => Some(outer_radius),
            _ => None,
        }
    }

    /// Height of a hollow cylinder or frustum (m), else None.
    #[getter]
    fn height(&self) -> Option<f64> {
        match self.inner.shape {
            Shape::HollowCylinder { height, .. } | Shape::Frustum { height, .. } => Some(height),
            _ => None,
        }
    }

    /// Wall thickness of a hollow cylinder (m), else None.
    #[getter]
    fn wall_thickness(&self) -> Option<f64> {
        match self.inner.shape {
            Shape::HollowCylinder { wall_thickness, .. } => Some(wall_thickness),
            _ => None,
        }
    }

    /// Bottom thickness of a hollow cylinder (m), else None.
    #[getter]
    fn bottom_thickness(&self) -> Option<f64> {
        match self.inner.shape {
            Shape::HollowCylinder { bottom_thickness, .. } => Some(bottom_thickness),
            _ => None,
        }
    }

    /// Bottom radius of a frustum (m), else None.
    #[getter]
    fn bottom_radius(&self) -> Option<f64> {
        match self.inner.shape {
            Shape::Frustum { bottom_radius, .. } => Some(bottom_radius),
            _ => None,
        }
    }

    /// Top radius of a frustum (m), else None.
    #[getter]
    fn top_radius(&self) -> Option<f64> {
        match self.inner.shape {
            Shape::Frustum { top_radius, .. } => Some(top_radius),
            _ => None,
        }
    }

    /// The parts of a compound (empty for other shapes).
    #[getter]
    fn parts(&self) -> Vec<PySceneObject> {
        match self.inner.shape {
            Shape::Compound { ref parts } => parts.iter().map(|p| PySceneObject { inner: p.clone() }).collect(),
            _ => Vec::new(),
        }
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

    /// Whether a cylinder or capsule lies on its side (False for other shapes).
    #[getter]
    fn lying(&self) -> bool {
        matches!(self.inner.shape, Shape::Cylinder { lying: true, .. } | Shape::Capsule { lying: true, .. })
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

    /// Parses a scene file (schema 1 to 3, or none): the validated scene and its description.
    #[staticmethod]
    fn read_document(text: &str) -> BindResult<(Self, String)> {
        let doc = SceneDocument::from_json(text)?;
        Ok((PyScene { inner: doc.scene }, doc.description))
    }

    /// The scene file's text (`"schema": 2`, or 3 when it uses what schema 3 added; the
    /// description when not empty; the objects).
    #[pyo3(signature = (description = ""))]
    fn to_document(&self, description: &str) -> String {
        SceneDocument { scene: self.inner.clone(), description: description.to_owned() }.to_json()
    }

    /// The objects, in order.
    #[getter]
    fn objects(&self) -> Vec<PySceneObject> {
        self.inner.objects().iter().map(|inner| PySceneObject { inner: inner.clone() }).collect()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!("Scene(<{} objects>)", self.inner.len())
    }
}
