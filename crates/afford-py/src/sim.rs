//! `afford._core.TraversabilityWorld` and batch episode collection (afford-sim).

use afford_core::scanner::{RobotPose, Scanner, ScannerConfig};
use afford_core::scene::Scene;
use afford_sim::traversability::{
    collect_episodes_cancellable, episode_rng, random_objects, step_worlds, ActionOutcome, EpisodeConfig, ObjectKind,
    Observation, TraversabilityWorld, ACTIONS,
};
use afford_sim::SimError;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyReadwriteArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::BindResult;
use crate::scanner::PyScanner;
use crate::scene::{PyScene, PySceneObject};
use crate::threads::{detached, detached_interruptible};

fn outcome_dict<'py>(py: Python<'py>, outcome: &ActionOutcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("action", outcome.action)?;
    d.set_item("success", outcome.success)?;
    d.set_item("displacement_m", outcome.displacement_m)?;
    d.set_item("expected_displacement_m", outcome.expected_displacement_m)?;
    d.set_item("heading_change_rad", outcome.heading_change_rad)?;
    d.set_item("expected_heading_change_rad", outcome.expected_heading_change_rad)?;
    d.set_item("contacts", outcome.contacts.clone())?;
    let p = outcome.final_pose;
    d.set_item("final_pose", (p.x, p.y, p.yaw))?;
    Ok(d)
}

/// The traversability world of seed 000; see `afford.sim.TraversabilityWorld`.
#[pyclass(module = "afford._core", name = "TraversabilityWorld")]
pub struct PyTraversabilityWorld {
    inner: TraversabilityWorld,
}

#[pymethods]
impl PyTraversabilityWorld {
    /// The robot at the origin facing +x among the scene's objects.
    #[new]
    fn new(scene: &PyScene) -> BindResult<Self> {
        Ok(PyTraversabilityWorld { inner: TraversabilityWorld::new(scene.inner.objects().to_vec())? })
    }

    /// The robot's `(x, y, yaw)` (m, m, rad).
    #[getter]
    fn robot_pose(&self) -> (f64, f64, f64) {
        let p = self.inner.robot_pose();
        (p.x, p.y, p.yaw)
    }

    /// The objects where they are now, as a scene (not checked for the small resting
    /// interpenetrations physics leaves).
    fn current_scene(&self) -> BindResult<PyScene> {
        Ok(PyScene { inner: self.inner.current_scene()? })
    }

    /// Tries one action on a clone of the state; returns its outcome as a dict.
    fn try_action<'py>(&self, py: Python<'py>, name: &str) -> BindResult<Bound<'py, PyDict>> {
        let world = &self.inner;
        let outcome = py.detach(|| world.try_action(name))?;
        Ok(outcome_dict(py, &outcome)?)
    }

    /// Tries all seven actions from the current state; a list in `ACTIONS` order.
    fn try_all_actions<'py>(&self, py: Python<'py>) -> BindResult<Vec<Bound<'py, PyDict>>> {
        let world = &self.inner;
        let outcomes = py.detach(|| world.try_all_actions());
        Ok(outcomes.iter().map(|o| outcome_dict(py, o)).collect::<PyResult<_>>()?)
    }

    /// Puts the robot down at rest at `(x, y, yaw)`; the objects stay where they are.
    fn place_robot(&mut self, x: f64, y: f64, yaw: f64) -> BindResult<()> {
        Ok(self.inner.place_robot(RobotPose::new(x, y, yaw))?)
    }

    /// Executes one action and moves the world on.
    fn step_action<'py>(&mut self, py: Python<'py>, name: &str) -> BindResult<Bound<'py, PyDict>> {
        let world = &mut self.inner;
        let outcome = py.detach(|| world.step_action(name))?;
        Ok(outcome_dict(py, &outcome)?)
    }
}

/// Steps `worlds[i]` by action index `actions[i]` (negative: no action) and writes each
/// world's observation after it into row `i` of `out` (C-contiguous float32, one row per
/// world), in parallel with the GIL released; returns each outcome as a dict (or `None`).
/// See `afford.envs.TraversabilityVectorEnv`.
#[pyfunction]
#[pyo3(signature = (worlds, actions, scanner, out, *, observation = "features", threads = None))]
fn step_traversability_worlds<'py>(
    py: Python<'py>,
    mut worlds: Vec<PyRefMut<'py, PyTraversabilityWorld>>,
    actions: Vec<i64>,
    scanner: PyRef<'py, PyScanner>,
    mut out: PyReadwriteArray2<'py, f32>,
    observation: &str,
    threads: Option<usize>,
) -> BindResult<Vec<Option<Bound<'py, PyDict>>>> {
    let observation = Observation::from_name(observation)?;
    let actions: Vec<Option<usize>> = actions.iter().map(|&a| usize::try_from(a).ok()).collect();
    let scanner = &scanner.inner;
    let out = out.as_slice_mut().map_err(|_| {
        SimError::from(afford_core::CoreError::invalid("out", "a non-contiguous array", "must be C-contiguous"))
    })?;
    let mut inners: Vec<&mut TraversabilityWorld> = worlds.iter_mut().map(|w| &mut w.inner).collect();
    let outcomes = detached(py, threads, || step_worlds(&mut inners, &actions, scanner, observation, out))?;
    Ok(outcomes.iter().map(|o| o.as_ref().map(|o| outcome_dict(py, o)).transpose()).collect::<PyResult<_>>()?)
}

/// An episode config; `None` fields take afford-sim's defaults (their one home).
fn episode_config(
    n_objects: Option<usize>,
    kinds: Option<Vec<String>>,
    min_distance_m: Option<f64>,
    max_distance_m: Option<f64>,
) -> Result<EpisodeConfig, SimError> {
    let defaults = EpisodeConfig::default();
    let kinds = match kinds {
        None => defaults.kinds,
        Some(names) => names.iter().map(|k| ObjectKind::from_name(k)).collect::<Result<Vec<_>, _>>()?,
    };
    let config = EpisodeConfig {
        n_objects: n_objects.unwrap_or(defaults.n_objects),
        kinds,
        min_distance_m: min_distance_m.unwrap_or(defaults.min_distance_m),
        max_distance_m: max_distance_m.unwrap_or(defaults.max_distance_m),
    };
    config.validate()?;
    Ok(config)
}

/// The objects of episode `episode_id` under `root_seed` (seed 000, section 5.1).
#[pyfunction]
#[pyo3(signature = (*, root_seed, episode_id = 0, n_objects = None, kinds = None, min_distance_m = None,
    max_distance_m = None))]
fn random_traversability_objects(
    root_seed: u64,
    episode_id: u64,
    n_objects: Option<usize>,
    kinds: Option<Vec<String>>,
    min_distance_m: Option<f64>,
    max_distance_m: Option<f64>,
) -> BindResult<Vec<PySceneObject>> {
    let config = episode_config(n_objects, kinds, min_distance_m, max_distance_m)?;
    let objects = random_objects(&mut episode_rng(root_seed, episode_id), &config)?;
    Ok(objects.into_iter().map(|inner| PySceneObject { inner }).collect())
}

/// Collects episodes `episode_ids` in parallel with the GIL released; returns a dict of
/// arrays (see `afford.collect.episode_table` for the columns).
#[pyfunction]
#[pyo3(signature = (episode_ids, *, root_seed, n_objects = None, kinds = None, min_distance_m = None,
    max_distance_m = None, threads = None))]
#[allow(clippy::too_many_arguments)] // the documented keywords of a collection run
fn collect_traversability<'py>(
    py: Python<'py>,
    episode_ids: Vec<u64>,
    root_seed: u64,
    n_objects: Option<usize>,
    kinds: Option<Vec<String>>,
    min_distance_m: Option<f64>,
    max_distance_m: Option<f64>,
    threads: Option<usize>,
) -> BindResult<Bound<'py, PyDict>> {
    let config = episode_config(n_objects, kinds, min_distance_m, max_distance_m)?;
    let scanner = Scanner::new(ScannerConfig::default()).map_err(SimError::from)?;
    // Ctrl-C stops the batch after the episodes in flight and raises KeyboardInterrupt.
    let records = detached_interruptible(py, threads, |cancel| {
        collect_episodes_cancellable(&config, root_seed, &episode_ids, &scanner, cancel)
    })?;
    let n = records.len();
    let n_actions = ACTIONS.len();
    let width = records.first().map_or(0, |r| r.features.len());
    let mut features = Vec::with_capacity(n * width);
    let mut success = Vec::with_capacity(n * n_actions);
    let mut displacement = Vec::with_capacity(n * n_actions);
    let mut expected = Vec::with_capacity(n * n_actions);
    let mut poses = Vec::with_capacity(n * n_actions * 3);
    let contacts = PyList::empty(py);
    let scenes = PyList::empty(py);
    for record in &records {
        features.extend_from_slice(&record.features);
        let mut episode_contacts = Vec::with_capacity(n_actions);
        for outcome in &record.outcomes {
            success.push(outcome.success);
            displacement.push(outcome.displacement_m);
            expected.push(outcome.expected_displacement_m);
            poses.extend([outcome.final_pose.x, outcome.final_pose.y, outcome.final_pose.yaw]);
            episode_contacts.push(outcome.contacts.clone());
        }
        contacts.append(episode_contacts)?;
        let scene = Scene::from_physics(record.objects.clone()).map_err(SimError::from)?;
        scenes.append(afford_core::scene::scene_to_json(&scene))?;
    }
    let out = PyDict::new(py);
    out.set_item("episode_id", episode_ids.into_pyarray(py))?;
    out.set_item("features", PyArray1::from_vec(py, features).reshape([n, width])?)?;
    out.set_item("success", PyArray1::from_vec(py, success).reshape([n, n_actions])?)?;
    out.set_item("displacement_m", PyArray1::from_vec(py, displacement).reshape([n, n_actions])?)?;
    out.set_item("expected_displacement_m", PyArray1::from_vec(py, expected).reshape([n, n_actions])?)?;
    out.set_item("final_pose", PyArray1::from_vec(py, poses).reshape([n, n_actions, 3])?)?;
    out.set_item("contacts", contacts)?;
    out.set_item("scene_json", scenes)?;
    Ok(out)
}

/// Registers the sim classes and functions on `_core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTraversabilityWorld>()?;
    m.add_function(wrap_pyfunction!(random_traversability_objects, m)?)?;
    m.add_function(wrap_pyfunction!(collect_traversability, m)?)?;
    m.add_function(wrap_pyfunction!(step_traversability_worlds, m)?)?;
    m.add("TRAVERSABILITY_ACTIONS", ACTIONS.iter().map(|a| a.name).collect::<Vec<_>>())?;
    m.add("TRAVERSABILITY_OBJECT_KINDS", ObjectKind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>())?;
    m.add("TRAVERSABILITY_SUCCESS_FRACTION", afford_sim::traversability::calibration::SUCCESS_FRACTION)?;
    // Each action's (left, right) wheel speeds (m/s), in ACTIONS order.
    m.add("TRAVERSABILITY_WHEEL_SPEEDS_M_S", ACTIONS.iter().map(|a| a.wheel_speeds_m_s()).collect::<Vec<_>>())?;
    // The seed-000 robot's body (length, width, height), read by the apertures experiment.
    m.add("TRAVERSABILITY_ROBOT_SIZE_M", afford_sim::traversability::calibration::ROBOT_SIZE_M.to_vec())?;
    let defaults = EpisodeConfig::default();
    let d = PyDict::new(m.py());
    d.set_item("n_objects", defaults.n_objects)?;
    d.set_item("min_distance_m", defaults.min_distance_m)?;
    d.set_item("max_distance_m", defaults.max_distance_m)?;
    m.add("TRAVERSABILITY_EPISODE_DEFAULTS", d)?;
    m.add("TRAVERSABILITY_MAX_OBJECTS", afford_sim::traversability::MAX_OBJECTS)?;
    Ok(())
}
