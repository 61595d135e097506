//! [`OutdoorWorld`]: a scenario's terrain in Rapier and the robot's sensing.

use afford_core::prelude::RobotPose;
use afford_core::CoreError;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::calibration::{
    DT_S, LOCALIZATION_SIGMA_M, LOCALIZATION_YAW_SIGMA_RAD, MAX_SPEED_M_S, MAX_STEP_DURATION_S, MAX_YAW_RATE_RAD_S,
};
use super::physics::PhysicsState;
use super::scenario::Scenario;
use crate::traversability::episode_rng;
use crate::SimError;

/// The ChaCha8 stream of the localization noise (the scenario streams are 3001 and 3002).
const NOISE_STREAM: u64 = 3100;

/// A full pose: position (m) and Z-Y-X Euler angles (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose6 {
    /// World x (m).
    pub x_m: f64,
    /// World y (m).
    pub y_m: f64,
    /// World z of the body's centre (m).
    pub z_m: f64,
    /// Heading (rad); 0 faces +x.
    pub yaw_rad: f64,
    /// Rotation about the body's left axis (rad), positive nose down.
    pub pitch_rad: f64,
    /// Rotation about the body's forward axis (rad), positive left side up.
    pub roll_rad: f64,
}

/// What the robot senses over one [`OutdoorWorld::step`] call. Nothing here reveals a class.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Simulated time at the end of the call (s).
    pub sim_time_s: f64,
    /// Physics steps taken (each [`super::calibration::DT_S`]).
    pub steps: usize,
    /// The true pose at the end of the call.
    pub pose: Pose6,
    /// The true planar pose at the end of the call plus seeded Gaussian noise (GPS + IMU):
    /// 3 cm in x and y, 0.5 deg in yaw, drawn afresh each call (white, no drift).
    pub localized_pose: RobotPose,
    /// How far the wheels turned (m, signed, forward positive): the commanded speed
    /// integrated, since the wheels are speed-controlled and slip when the body is held.
    pub wheel_odometry_m: f64,
    /// How far the body actually moved along its heading (m, signed): the sum over physics
    /// steps of the planar displacement projected on the planar heading.
    pub true_progress_m: f64,
    /// The front face touched a fixed obstacle (log or trunk) in some physics step.
    pub bumper: bool,
    /// Fraction of the physics steps in which the drive force was at its traction cap
    /// (the motor-current cue; 0 for a call of zero steps).
    pub drive_saturation: f64,
}

/// The outdoor world of seed 003: a scenario's terrain, its obstacles and the robot.
///
/// Deterministic: the same scenario, seed and sequence of calls give bit-identical reports.
pub struct OutdoorWorld {
    scenario: Scenario,
    state: PhysicsState,
    noise: ChaCha8Rng,
    steps: u64,
}

impl OutdoorWorld {
    /// The robot at the scenario's start pose, at rest on the ground.
    ///
    /// # Errors
    /// A terrain that does not validate.
    pub fn new(scenario: Scenario) -> Result<Self, SimError> {
        scenario.terrain.validate()?;
        let s = scenario.start;
        s.validate()?;
        let state = PhysicsState::new(&scenario.terrain, (s.x, s.y, s.yaw));
        let noise = episode_rng(scenario.seed, NOISE_STREAM);
        Ok(OutdoorWorld { scenario, state, noise, steps: 0 })
    }

    /// Generates scenario `name` from `seed` and builds its world.
    ///
    /// # Errors
    /// An unknown `scenario` name.
    pub fn from_name(name: &str, seed: u64) -> Result<Self, SimError> {
        OutdoorWorld::new(Scenario::generate(name, seed)?)
    }

    /// The scenario this world was built from.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Simulated time since construction or the last reset (s).
    pub fn sim_time_s(&self) -> f64 {
        self.steps as f64 * f64::from(DT_S)
    }

    /// The robot's true pose.
    pub fn pose(&self) -> Pose6 {
        let [x_m, y_m, z_m, yaw_rad, pitch_rad, roll_rad] = self.state.pose6();
        Pose6 { x_m, y_m, z_m, yaw_rad, pitch_rad, roll_rad }
    }

    /// Back to the start pose at time zero, with the noise stream restarted: what follows
    /// repeats a fresh world's run bit for bit.
    pub fn reset(&mut self) {
        let s = self.scenario.start;
        self.state = PhysicsState::new(&self.scenario.terrain, (s.x, s.y, s.yaw));
        self.noise = episode_rng(self.scenario.seed, NOISE_STREAM);
        self.steps = 0;
    }

    /// Drives with forward speed `v_m_s` and yaw rate `omega_rad_s` for `duration_s`,
    /// rounded to whole physics steps of 1/60 s.
    ///
    /// # Errors
    /// A non-finite or out-of-range `v_m_s` (|v| <= 2), `omega_rad_s` (|omega| <= 2) or
    /// `duration_s` (in [0, 600]); the world is unchanged then.
    pub fn step(&mut self, v_m_s: f64, omega_rad_s: f64, duration_s: f64) -> Result<StepReport, SimError> {
        if !(v_m_s.is_finite() && v_m_s.abs() <= MAX_SPEED_M_S) {
            return Err(
                CoreError::invalid("v_m_s", v_m_s, format!("must be finite with |v_m_s| <= {MAX_SPEED_M_S}")).into()
            );
        }
        if !(omega_rad_s.is_finite() && omega_rad_s.abs() <= MAX_YAW_RATE_RAD_S) {
            return Err(CoreError::invalid(
                "omega_rad_s",
                omega_rad_s,
                format!("must be finite with |omega_rad_s| <= {MAX_YAW_RATE_RAD_S}"),
            )
            .into());
        }
        if !(duration_s.is_finite() && (0.0..=MAX_STEP_DURATION_S).contains(&duration_s)) {
            return Err(
                CoreError::invalid("duration_s", duration_s, format!("must be in [0, {MAX_STEP_DURATION_S}]")).into()
            );
        }
        let steps = (duration_s / f64::from(DT_S)).round() as usize;
        let (mut saturated, mut bumper, mut progress) = (0usize, false, 0.0);
        // One pose per step: the pose after a step is the pose before the next.
        let mut before = self.state.pose6();
        for _ in 0..steps {
            let outcome = self.state.drive_step(&self.scenario.terrain, before, v_m_s as f32, omega_rad_s as f32);
            let after = self.state.pose6();
            progress += (after[0] - before[0]) * before[3].cos() + (after[1] - before[1]) * before[3].sin();
            saturated += usize::from(outcome.saturated);
            bumper |= outcome.bumper;
            before = after;
        }
        self.steps += steps as u64;
        let pose = self.pose();
        Ok(StepReport {
            sim_time_s: self.sim_time_s(),
            steps,
            pose,
            localized_pose: self.localize(pose),
            wheel_odometry_m: v_m_s * steps as f64 * f64::from(DT_S),
            true_progress_m: progress,
            bumper,
            drive_saturation: if steps == 0 { 0.0 } else { saturated as f64 / steps as f64 },
        })
    }

    fn localize(&mut self, pose: Pose6) -> RobotPose {
        // Both standard deviations are positive constants, so the distributions exist.
        let xy = Normal::new(0.0, LOCALIZATION_SIGMA_M).unwrap_or_else(|_| unreachable!());
        let yaw = Normal::new(0.0, LOCALIZATION_YAW_SIGMA_RAD).unwrap_or_else(|_| unreachable!());
        let (dx, dy, dyaw) = (xy.sample(&mut self.noise), xy.sample(&mut self.noise), yaw.sample(&mut self.noise));
        let heading = pose.yaw_rad + dyaw;
        RobotPose::new(pose.x_m + dx, pose.y_m + dy, heading.sin().atan2(heading.cos()))
    }
}
