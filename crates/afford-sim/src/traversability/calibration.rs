//! The calibration of the traversability world, in one place.
//!
//! One set of numbers serves every scene; nothing depends on an object's kind. Traversability
//! follows from physics: a sliding object resists with `mu m g` while a rolling one only needs
//! to be accelerated, so the drive-force cap decides. The lightest object meant to stop the
//! robot (an end-on lying cylinder of radius 0.12 m and length 0.6 m, 27 kg at 1000 kg/m^3)
//! needs `0.5 * 27 * 9.81 = 133 N` to slide, well above the 80 N cap; a sphere or a lying
//! cylinder hit across its axis rolls away under far less. The cap is kept below about
//! `0.9 mu g m` of the lightest blocker, because the 80 % displacement rule would not notice a
//! heavy object being pushed slowly (at 130 N the end-on cylinder already slides).
//!
//! The robot has zero friction (Min combine rule): with friction against the ground it could
//! not move, since traction lives only in the drive force, which is a planar force toward the
//! commanded velocity `F = m (v_des - v) / tau`, clipped to [`MAX_DRIVE_FORCE_N`], and a yaw
//! torque clipped to [`MAX_YAW_TORQUE_NM`], both applied as impulses every step. The force
//! also cancels sideways slip, as wheels would. The ground is a half-space (a large fixed
//! cuboid gave lying cylinders a spurious spin). Margins found when calibrating: the cap
//! works between 20 and 120 N, object density >= 800 kg/m^3, object friction >= 0.4; an
//! end-on cylinder blocks only within about 0.15 rad of straight on, beyond that it rolls off
//! sideways, which is physically right.

/// Physics time step (s).
pub const DT_S: f32 = 1.0 / 60.0;
/// Velocity-solver iterations per step.
pub const SOLVER_ITERATIONS: usize = 4;
/// Gravitational acceleration (m/s^2).
pub const GRAVITY_M_S2: f32 = 9.81;
/// Friction coefficient of the ground and of every object.
pub const FRICTION: f32 = 0.5;
/// Density of every object (kg/m^3).
pub const OBJECT_DENSITY_KG_M3: f32 = 1000.0;
/// The robot's body: full extents along x (forward), y (left) and z (up) (m).
pub const ROBOT_SIZE_M: [f64; 3] = [0.45, 0.33, 0.47];
/// The robot's mass (kg).
pub const ROBOT_MASS_KG: f32 = 20.0;
/// Separation of the left and right wheels (m), the body width.
pub const WHEEL_TRACK_M: f64 = 0.33;
/// Time constant of the drive controller (s).
pub const DRIVE_TIME_CONSTANT_S: f32 = 0.05;
/// Largest planar drive force (N).
pub const MAX_DRIVE_FORCE_N: f32 = 80.0;
/// Largest yaw torque (N m).
pub const MAX_YAW_TORQUE_NM: f32 = 13.2;
/// Wheel speed of forward, and mean wheel speed of the 30-degree arcs (m/s): 0.8 m per action,
/// about two body lengths, so forward's 80 % rule separates "stopped by an object" from "pushed
/// it aside" in the 0.5-2.0 m episodes.
pub const ACTION_SPEED_M_S: f64 = 0.4;
/// Duration of every action (s).
pub const ACTION_DURATION_S: f64 = 2.0;
/// Inner wheel speed of the 30-degree turns (m/s): the outer wheels run `0.8 - inner`, so the
/// centre keeps forward's 0.4 m/s on an arc of 1.53 m radius (the turns that replace forward
/// when it is not afforded, keeping the robot moving ahead).
pub const ARC_30_INNER_M_S: f64 =
    ACTION_SPEED_M_S - 0.5 * (std::f64::consts::FRAC_PI_6 / ACTION_DURATION_S) * WHEEL_TRACK_M;
/// Distance from the centre to the point the 60-degree turns turn about (m): just outside the
/// inner wheels (half the track is 0.165 m), so the inner wheels creep forward. Measured over
/// episodes 0..299 of seed 0 (`examples/episode_rates`, with the sharp-turn rule): about the
/// inner wheels (stopped) the 60-degree turns succeed in 86.3 / 86.7 %, whose 99.9 % interval
/// leaves the 20-90 % band; about 0.23 m in 78.7 %, about 0.30 m in 71.7 %.
pub const TURN_60_RADIUS_M: f64 = 0.25;
/// Inner wheel speed of the 60-degree turns (m/s): `w (r - track / 2)`.
pub const TURN_60_INNER_M_S: f64 =
    (std::f64::consts::FRAC_PI_3 / ACTION_DURATION_S) * (TURN_60_RADIUS_M - 0.5 * WHEEL_TRACK_M);
/// Outer wheel speed of the 60-degree turns (m/s): `w (r + track / 2)`.
pub const TURN_60_OUTER_M_S: f64 =
    (std::f64::consts::FRAC_PI_3 / ACTION_DURATION_S) * (TURN_60_RADIUS_M + 0.5 * WHEEL_TRACK_M);
/// Inner wheel speed of the 90-degree turns (m/s): stopped, so the robot pivots about its inner
/// wheels (turn radius half the track). Measured over episodes 0..299 of seed 0: 80.0 %
/// success; about a point 0.124 m from the centre (inner wheels reversed) 85.7 / 87.3 %, whose
/// 99.9 % interval leaves the 20-90 % band; about the centre (a pure pivot) 99.0 %.
pub const PIVOT_90_INNER_M_S: f64 = 0.0;
/// Outer wheel speed of the 90-degree turns (m/s): 90 degrees in 2 s about the inner wheels.
pub const TURN_90_OUTER_M_S: f64 = (std::f64::consts::FRAC_PI_2 / ACTION_DURATION_S) * WHEEL_TRACK_M;
/// An action succeeds when the robot achieves at least this fraction of the displacement the
/// same action achieves in free space and, for a turn, at least this fraction of its
/// free-space heading change (a pivot blocked from turning can still slide its 0.1-0.2 m).
pub const SUCCESS_FRACTION: f64 = 0.8;

/// Turns about a point closer than this to the centre (m) are sharp turns, judged by their
/// heading too: the 60- and 90-degree turns (0-0.3 m), not the 30-degree arcs (1.53 m).
pub const SHARP_TURN_RADIUS_M: f64 = 0.5;

/// Physics steps per action.
pub fn action_steps() -> usize {
    (ACTION_DURATION_S / f64::from(DT_S)).round() as usize
}
