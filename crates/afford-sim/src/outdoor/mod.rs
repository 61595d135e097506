//! The outdoor world of seed 003 (Kim et al., on-line traversability learning outdoors).
//!
//! A [`Scenario`] (terrain with gentle relief, tall and dense grass, logs and trees; a start
//! pose and a goal) is generated from `(scenario, seed)` ([`scenario`]); [`OutdoorWorld`]
//! builds it in Rapier and drives a LAGR-like robot through it.
//!
//! # Physics, and why
//!
//! * The ground is a Rapier height field of the terrain's nodes; logs and trees are fixed
//!   cylinders resting on it. Grass is **not** a collider: the stereo-like camera sees its
//!   vertical extent, but the body passes through it.
//! * The robot is a frictionless 50 kg box whose only traction is the drive: a force
//!   proportional to wheel slip in the body's ground plane, clipped to a traction limit, and a
//!   clipped yaw torque, both applied as impulses each 1/60 s step (the seed-000 drive, with a
//!   slip-stiffness rationale). The box follows the relief under gravity (pitch and roll free).
//! * Grass resists as a force field: drag and stem-bending resistance scaled by the fraction of
//!   the footprint over each class. Tall grass only slows the robot (about 20-25 %); dense
//!   grass resists with more than the traction limit, so the robot stalls with its wheels
//!   turning. Logs and trunks stop it by contact. [`calibration`] holds every number and why.
//!
//! # Sensing
//!
//! [`StepReport`] carries what the paper's robot has: GPS + IMU pose (the true pose plus
//! seeded noise), wheel odometry against true progress (slip), a front bumper read from
//! Rapier's contact manifolds, and the fraction of steps with the drive at its cap (motor
//! current). No report field is computed from a surface class or an obstacle kind; the
//! classes act only through forces and colliders.
//!
//! # Limits
//!
//! The terrain has no walls: a robot driven past its edge falls off the height field (the
//! scenarios put 6-8 m of ground around the goal). Grass resists translation, not yaw. The
//! body is a box with no wheels or suspension, so nothing is climbable, however low.

pub mod calibration;
mod physics;
pub mod scenario;
mod world;

pub use self::scenario::{free_path, free_path_exists, Scenario, ScenarioConfig, ScenarioKind};
pub use self::world::{OutdoorWorld, Pose6, StepReport};
