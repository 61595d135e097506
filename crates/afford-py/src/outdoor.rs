//! `afford._core.OutdoorWorld`: the outdoor world of seed 003 (afford-sim).

use afford_sim::outdoor::{OutdoorWorld, Pose6, ScenarioKind, StepReport};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::camera::{obstacle_dicts, surface_codes};
use crate::errors::BindResult;
use crate::threads::detached;

fn pose6(p: &Pose6) -> (f64, f64, f64, f64, f64, f64) {
    (p.x_m, p.y_m, p.z_m, p.yaw_rad, p.pitch_rad, p.roll_rad)
}

fn report_dict<'py>(py: Python<'py>, r: &StepReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("sim_time_s", r.sim_time_s)?;
    d.set_item("steps", r.steps)?;
    d.set_item("pose", pose6(&r.pose))?;
    let l = r.localized_pose;
    d.set_item("localized_pose", (l.x, l.y, l.yaw))?;
    d.set_item("wheel_odometry_m", r.wheel_odometry_m)?;
    d.set_item("true_progress_m", r.true_progress_m)?;
    d.set_item("bumper", r.bumper)?;
    d.set_item("drive_saturation", r.drive_saturation)?;
    Ok(d)
}

/// The outdoor world of seed 003; see `afford.sim.OutdoorWorld`.
#[pyclass(module = "afford._core", name = "OutdoorWorld")]
pub struct PyOutdoorWorld {
    inner: OutdoorWorld,
}

#[pymethods]
impl PyOutdoorWorld {
    /// Scenario `scenario` generated from `seed`, the robot at its start pose.
    #[new]
    #[pyo3(signature = (scenario = "tall_grass", seed = 0))]
    fn new(py: Python<'_>, scenario: &str, seed: u64) -> BindResult<Self> {
        let scenario = scenario.to_owned();
        let inner = detached(py, None, move || OutdoorWorld::from_name(&scenario, seed))?;
        Ok(PyOutdoorWorld { inner })
    }

    /// Drives at `v_m_s` and `omega_rad_s` for `duration_s` (whole 1/60 s steps); a dict of
    /// what the robot sensed.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        v_m_s: f64,
        omega_rad_s: f64,
        duration_s: f64,
    ) -> BindResult<Bound<'py, PyDict>> {
        let world = &mut self.inner;
        let report = detached(py, None, || world.step(v_m_s, omega_rad_s, duration_s))?;
        Ok(report_dict(py, &report)?)
    }

    /// The true pose `(x, y, z, yaw, pitch, roll)` (m, rad).
    fn pose(&self) -> (f64, f64, f64, f64, f64, f64) {
        pose6(&self.inner.pose())
    }

    /// Back to the start pose at time zero, the noise stream restarted.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Simulated time since construction or the last reset (s).
    #[getter]
    fn sim_time_s(&self) -> f64 {
        self.inner.sim_time_s()
    }

    /// The start pose `(x, y, yaw)`.
    #[getter]
    fn start(&self) -> (f64, f64, f64) {
        let s = self.inner.scenario().start;
        (s.x, s.y, s.yaw)
    }

    /// The goal point `(x, y)` (m).
    #[getter]
    fn goal(&self) -> (f64, f64) {
        let [x, y] = self.inner.scenario().goal_xy_m;
        (x, y)
    }

    /// The scenario's name.
    #[getter]
    fn scenario_name(&self) -> &'static str {
        self.inner.scenario().name
    }

    /// The scenario's seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.scenario().seed
    }

    /// The terrain as arrays: `origin_m`, `cell_m`, `heights_m` (float32, (ny, nx)),
    /// `surface` (uint8, (ny - 1, nx - 1), codes in `SURFACE_CLASSES` order),
    /// `obstacles` (list of dicts) and `texture_seed`.
    fn terrain_arrays<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyDict>> {
        let t = &self.inner.scenario().terrain;
        let d = PyDict::new(py);
        d.set_item("origin_m", (t.origin_m[0], t.origin_m[1]))?;
        d.set_item("cell_m", t.cell_m)?;
        d.set_item("heights_m", PyArray1::from_slice(py, &t.heights_m).reshape([t.ny, t.nx])?)?;
        d.set_item("surface", surface_codes(py, t)?)?;
        d.set_item("obstacles", obstacle_dicts(py, t)?)?;
        d.set_item("texture_seed", t.texture_seed)?;
        Ok(d)
    }
}

/// Registers the outdoor world and its constants on `_core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyOutdoorWorld>()?;
    m.add("OUTDOOR_SCENARIOS", ScenarioKind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>())?;
    // The seed-003 robot's body (length, width, height), read by the planner and the labeller.
    m.add("OUTDOOR_ROBOT_SIZE_M", afford_sim::outdoor::calibration::ROBOT_SIZE_M.to_vec())?;
    // The command limits `step` accepts, read by the Gymnasium env's action space.
    m.add("OUTDOOR_MAX_SPEED_M_S", afford_sim::outdoor::calibration::MAX_SPEED_M_S)?;
    m.add("OUTDOOR_MAX_YAW_RATE_RAD_S", afford_sim::outdoor::calibration::MAX_YAW_RATE_RAD_S)?;
    Ok(())
}
