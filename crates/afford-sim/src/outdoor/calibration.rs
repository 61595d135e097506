//! The calibration of the outdoor world of seed 003, in one place.
//!
//! Every outcome follows from these forces; none looks at a class to decide what happens.
//!
//! # The robot and its drive
//!
//! A LAGR-like vehicle reduced to a box of 0.9 x 0.7 x 0.5 m and 50 kg with **no ground
//! clearance** and a flat vertical front face. Its collider has zero friction (Min combine
//! rule), so all traction comes from the drive: wheels turning at the commanded speed pull the
//! body with a force proportional to the slip velocity, `F = k (v_wheel - v_body)` in the
//! body's ground plane (the linear part of a tyre's traction curve; `k` =
//! [`TRACTION_STIFFNESS_N_S_M`]), clipped to the traction limit [`MAX_DRIVE_FORCE_N`], plus a
//! yaw torque clipped to [`MAX_YAW_TORQUE_NM`], both applied as impulses every step (as in the
//! seed-000 world). The same force cancels sideways slip, as wheels would. Because the wheels
//! are speed-controlled, they keep turning at the commanded speed when the body is held: wheel
//! odometry is the commanded speed integrated, and the drive sits at its cap (wheels slipping,
//! the motor-current cue) whenever the body is held back by more than it can pull. The cap is
//! reached at a slip of `200 / 800 = 0.25 m/s`, so a held robot saturates the drive for any
//! commanded speed of 0.25 m/s or more; below that a stall shows only as lost progress.
//!
//! On a slope the drive also carries the downhill pull of gravity, `m g sin(slope)`, 43 N at
//! 5 deg: the scenarios keep slopes under 10 deg (85 N), well inside the 200 N cap, at a
//! steady speed loss of `m g sin(slope) / k` (0.05 m/s at 5 deg).
//!
//! # Grass
//!
//! Grass is not a collider. Stems resist a body pushing through them: a Coulomb-like bending
//! resistance against forward motion (stems stand up in front; reversing rolls back over the
//! track already flattened, so it only meets the viscous part) and a viscous drag on the whole
//! planar velocity. Both scale with the fraction of the footprint over each class, sampled at
//! [`FOOTPRINT_SAMPLES`] body points against the terrain. The resistance can only bring the
//! body to rest, never push it backwards (a static resistance, like friction).
//!
//! * Tall, sparse grass: 20 N plus 200 N s/m. With the traction stiffness of 800 N s/m the
//!   steady speed is `(k v - 20) / (k + 200)`: 24 % slower at 0.5 m/s (25 % measured in
//!   `tests/outdoor.rs`), 22 % at 1 m/s; the drive needs `20 + 200 v` (176 N at 1 m/s), below
//!   its cap, so tall grass at up to about 1.1 m/s never saturates it.
//! * Dense grass: 700 N plus 400 N s/m, 3.5 times the drive cap at full cover. The robot stalls
//!   as soon as `700 f >= 200`, i.e. once `f = 0.29` of its footprint (its front 0.26 m) is in
//!   dense grass, plus the little its momentum carries it: measured, its front stops 0.25,
//!   0.28, 0.36 and 0.43 m into the patch at 0.3, 0.5, 1 and 1.5 m/s, the wheels still turning.
//!   A robot brushing a patch with a narrow strip of its footprint (under 0.29) is only slowed.
//!
//! Grass does not resist yaw: the robot can turn on the spot inside dense grass.
//!
//! # Logs and trees
//!
//! Fixed cylinders. The box's flat front face meets a lying cylinder of radius `r` at the
//! height of its axis, where the cylinder's surface is vertical, so the contact normal is
//! horizontal and gives no lift at all: no log can be climbed by this body, whatever its
//! radius (the scenario logs have 0.12-0.2 m). A trunk stops it the same way. The 200 N cap
//! cannot move a fixed collider; the robot stalls against it and its bumper (the front face)
//! reports the contact. The contact is frictionless (the robot's zero friction, Min rule), so
//! a log hit obliquely or a trunk hit off-centre turns the robot square to it, or lets it slide
//! along, rather than holding its heading; measured at 2 m/s into a 0.12 m log, the body rises
//! 1.2 cm on impact and pitches under 2 deg.

/// Physics time step (s).
pub const DT_S: f32 = 1.0 / 60.0;
/// Velocity-solver iterations per step.
pub const SOLVER_ITERATIONS: usize = 4;
/// Gravitational acceleration (m/s^2).
pub const GRAVITY_M_S2: f32 = 9.81;
/// Friction coefficient of the ground and the obstacles (the robot's is zero, Min rule).
pub const FRICTION: f32 = 0.5;
/// The robot's body: full extents along x (forward), y (left) and z (up) (m).
pub const ROBOT_SIZE_M: [f64; 3] = [0.9, 0.7, 0.5];
/// The robot's mass (kg).
pub const ROBOT_MASS_KG: f32 = 50.0;
/// Slope of the traction force against slip velocity (N s/m): `m / k = 62.5 ms` to reach the
/// commanded speed, as stiff as the seed-000 drive.
pub const TRACTION_STIFFNESS_N_S_M: f32 = 800.0;
/// Traction limit, the cap of the planar drive force (N): 0.4 of the weight, a traction
/// coefficient typical of wheels on grass and soil.
pub const MAX_DRIVE_FORCE_N: f32 = 200.0;
/// Time constant of the yaw-rate controller (s).
pub const YAW_TIME_CONSTANT_S: f32 = 0.1;
/// Largest yaw torque (N m): the traction limit applied as opposite forces at half the track.
pub const MAX_YAW_TORQUE_NM: f32 = 70.0;
/// Bending resistance of tall grass at full footprint cover (N).
pub const TALL_GRASS_RESISTANCE_N: f32 = 20.0;
/// Viscous drag of tall grass at full footprint cover (N s/m).
pub const TALL_GRASS_DRAG_N_S_M: f32 = 200.0;
/// Bending resistance of dense grass at full footprint cover (N), 3.5 times the drive cap.
pub const DENSE_GRASS_RESISTANCE_N: f32 = 700.0;
/// Viscous drag of dense grass at full footprint cover (N s/m).
pub const DENSE_GRASS_DRAG_N_S_M: f32 = 400.0;
/// Footprint sample points along x and y of the body (about 0.1 m apart, one per cell).
pub const FOOTPRINT_SAMPLES: [usize; 2] = [9, 7];
/// A contact point counts as the bumper's when it lies within this distance of the front face (m).
pub const BUMPER_FACE_TOLERANCE_M: f64 = 0.03;
/// A manifold point counts when its signed distance is at most this (m). Rapier recycles a
/// pair's manifold while the pair barely moves, so a resting contact can report the distance
/// of an earlier update (1.6 cm seen against a log the robot was pressed on); the pair must
/// also have solver contacts, so the robot is really held by it.
pub const CONTACT_DISTANCE_M: f32 = 0.02;
/// Depth by which trunks and logs are sunk into the ground so that relief leaves no gap (m).
pub const OBSTACLE_SINK_M: f64 = 0.03;
/// Largest commanded speed magnitude (m/s).
pub const MAX_SPEED_M_S: f64 = 2.0;
/// Largest commanded yaw-rate magnitude (rad/s).
pub const MAX_YAW_RATE_RAD_S: f64 = 2.0;
/// Longest single step call (s).
pub const MAX_STEP_DURATION_S: f64 = 600.0;
/// Standard deviation of the localized x and y (m), GPS + IMU through a Kalman filter.
pub const LOCALIZATION_SIGMA_M: f64 = 0.03;
/// Standard deviation of the localized heading (rad), 0.5 deg.
pub const LOCALIZATION_YAW_SIGMA_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// How far above the ground the robot is dropped at its start pose (m).
pub const START_DROP_M: f64 = 0.01;
