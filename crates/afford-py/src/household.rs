//! `afford._core.HouseholdWorld`: the household world of seed 002 (afford-sim).

use afford_sim::household::calibration as cal;
use afford_sim::household::{GripperCommand, HouseholdConfig, HouseholdWorld, Location, Observation};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::BindResult;
use crate::scene::PyScene;
use crate::threads::detached;

fn observation_dict<'py>(py: Python<'py>, o: &Observation) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time_s", o.time_s)?;
    d.set_item("odometry", o.odometry.to_vec())?;
    d.set_item("odometry_forward_m", o.odometry_forward_m)?;
    d.set_item("hip_rad", o.hip_rad)?;
    d.set_item("hip_setpoint_rad", o.hip_setpoint_rad)?;
    d.set_item("neck_tilt_rad", o.neck_tilt_rad)?;
    d.set_item("finger_gap_m", o.finger_gap_m)?;
    d.set_item("finger_force_n", o.finger_force_n.to_vec())?;
    d.set_item("gripper", o.gripper.name())?;
    d.set_item("closed_on_nothing", o.closed_on_nothing)?;
    d.set_item("proximity_m", o.proximity_m)?;
    Ok(d)
}

/// The household world of seed 002; see `afford.sim.HouseholdWorld`.
#[pyclass(module = "afford._core", name = "HouseholdWorld")]
pub struct PyHouseholdWorld {
    inner: HouseholdWorld,
}

#[pymethods]
impl PyHouseholdWorld {
    /// The world of `seed` with object `target` at `location` and `clutter` objects beside it.
    #[new]
    #[pyo3(signature = (seed = 0, location = "table", target = "tea_box", clutter = 0))]
    fn new(py: Python<'_>, seed: u64, location: &str, target: &str, clutter: usize) -> BindResult<Self> {
        let config = HouseholdConfig {
            seed,
            location: Location::by_name(location)?,
            target: cal::object_index(target)?,
            clutter,
        };
        let inner = detached(py, None, move || HouseholdWorld::new(config))?;
        Ok(PyHouseholdWorld { inner })
    }

    /// One 10 Hz step; a dict of what the robot senses.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        forward_m_s: f64,
        turn_rad_s: f64,
        hip_rad_s: f64,
        gripper: &str,
    ) -> BindResult<Bound<'py, PyDict>> {
        let gripper = GripperCommand::by_name(gripper)?;
        let world = &mut self.inner;
        let o = detached(py, None, move || world.step(forward_m_s, turn_rad_s, hip_rad_s, gripper))?;
        Ok(observation_dict(py, &o)?)
    }

    /// What the robot senses now.
    fn observe<'py>(&self, py: Python<'py>) -> BindResult<Bound<'py, PyDict>> {
        Ok(observation_dict(py, &self.inner.observe())?)
    }

    /// Points the neck (rad from the horizontal, positive up).
    fn set_neck_tilt(&mut self, tilt_rad: f64) -> BindResult<()> {
        Ok(self.inner.set_neck_tilt(tilt_rad)?)
    }

    /// The Kinect's `(position, rotation)`: optical centre (m) and world-from-camera rows.
    fn kinect_pose(&self) -> ([f64; 3], [[f64; 3]; 3]) {
        self.inner.kinect_pose()
    }

    /// The experimenter moves placed object `index` by `(dx_m, dy_m)`; returns the length (m).
    fn push_object(&mut self, index: usize, dx_m: f64, dy_m: f64) -> BindResult<f64> {
        Ok(self.inner.push_object(index, dx_m, dy_m)?)
    }

    /// Evaluation: stands for `duration_s`; the placed index held throughout, or None.
    fn held(&mut self, py: Python<'_>, duration_s: f64) -> BindResult<Option<usize>> {
        let world = &mut self.inner;
        detached(py, None, move || world.held(duration_s))
    }

    /// The furniture, the objects where they are now and the robot as boxes.
    fn scene(&self) -> BindResult<PyScene> {
        Ok(PyScene { inner: self.inner.scene()? })
    }

    /// Truth: the base's `(x, y, yaw)`.
    fn truth_base_pose(&self) -> [f64; 3] {
        self.inner.truth_base_pose()
    }

    /// Truth: the start pose `(x, y, yaw)`, odometry's origin.
    fn truth_start_pose(&self) -> [f64; 3] {
        self.inner.truth_start_pose()
    }

    /// Truth: the tool centre point (m).
    fn truth_tcp_m(&self) -> [f64; 3] {
        self.inner.truth_tcp_m()
    }

    /// Truth: each placed object's `[x, y, z, qx, qy, qz, qw]` (target first).
    fn truth_object_poses(&self) -> Vec<[f64; 7]> {
        self.inner
            .truth_object_poses()
            .iter()
            .map(|p| {
                let [x, y, z] = p.position_m;
                let [a, b, c, d] = p.rotation_xyzw;
                [x, y, z, a, b, c, d]
            })
            .collect()
    }

    /// Truth: the placed object in the hand, lifted off its support, or None.
    fn truth_held_object(&self) -> Option<usize> {
        self.inner.truth_held_object()
    }

    /// Truth: the placed objects' names (target first).
    #[getter]
    fn object_names(&self) -> Vec<&'static str> {
        self.inner.placed_specs().iter().map(|&k| self.inner.specs()[k].name).collect()
    }

    /// Truth: the placed objects' classes, "simple" or "complex".
    #[getter]
    fn object_classes(&self) -> Vec<&'static str> {
        self.inner.placed_specs().iter().map(|&k| self.inner.specs()[k].class.name()).collect()
    }

    /// The seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.config().seed
    }

    /// The location's name.
    #[getter]
    fn location(&self) -> &'static str {
        self.inner.config().location.name()
    }

    /// Physics steps since construction.
    #[getter]
    fn steps_taken(&self) -> u64 {
        self.inner.steps_taken()
    }
}

/// Registers the household world and its constants on `_core`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyHouseholdWorld>()?;
    let py = m.py();
    let objects = PyDict::new(py);
    for spec in cal::objects() {
        let d = PyDict::new(py);
        d.set_item("class", spec.class.name())?;
        d.set_item("mass_kg", spec.mass_kg)?;
        d.set_item("friction", f64::from(spec.friction))?;
        objects.set_item(spec.name, d)?;
    }
    m.add("HOUSEHOLD_OBJECTS", objects)?;
    m.add("HOUSEHOLD_LOCATIONS", cal::LOCATIONS.to_vec())?;
    let d = PyDict::new(py);
    d.set_item("control_dt_s", cal::CONTROL_DT_S)?;
    d.set_item("physics_dt_s", f64::from(cal::DT_S))?;
    d.set_item("substeps", cal::SUBSTEPS)?;
    d.set_item("table_top_z_m", cal::TABLE_TOP_Z_M)?;
    d.set_item("fridge_shelf_z_m", cal::FRIDGE_SHELF_Z_M)?;
    d.set_item("max_forward_m_s", cal::MAX_FORWARD_M_S)?;
    d.set_item("max_turn_rad_s", cal::MAX_TURN_RAD_S)?;
    d.set_item("max_hip_rad_s", cal::MAX_HIP_RAD_S)?;
    d.set_item("hip_limits_rad", cal::HIP_LIMITS_RAD.to_vec())?;
    d.set_item("hip_m", cal::HIP_M.map(f64::from).to_vec())?;
    d.set_item("arm_length_m", f64::from(cal::ARM_LENGTH_M))?;
    d.set_item("tcp_x_m", cal::TCP_X_M)?;
    d.set_item("neck_from_tcp_m", cal::NECK_FROM_TCP_M.to_vec())?;
    d.set_item("neck_tilt_limits_rad", cal::NECK_TILT_LIMITS_RAD.to_vec())?;
    d.set_item("neck_home_rad", cal::NECK_HOME_RAD)?;
    d.set_item("proximity_range_m", cal::PROXIMITY_RANGE_M)?;
    d.set_item("max_finger_gap_m", cal::MAX_FINGER_GAP_M)?;
    d.set_item("min_finger_gap_m", cal::MIN_FINGER_GAP_M)?;
    d.set_item("finger_force_n", f64::from(cal::FINGER_FORCE_N))?;
    d.set_item("wheel_track_m", cal::WHEEL_TRACK_M)?;
    d.set_item("wheel_radius_true_m", cal::WHEEL_RADIUS_TRUE_M)?;
    d.set_item("wheel_radius_nominal_m", cal::WHEEL_RADIUS_NOMINAL_M)?;
    d.set_item("max_clutter", cal::MAX_CLUTTER)?;
    d.set_item("max_push_m", cal::MAX_PUSH_M)?;
    m.add("HOUSEHOLD_CALIBRATION", d)?;
    Ok(())
}
