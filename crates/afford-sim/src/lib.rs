//! afford-sim: the Rapier worlds in which a robot learns what its surroundings afford.
//!
//! Each world owns its bodies, forces and what the robot senses of its own motion; scenes and
//! sensors come from afford-core, so the scanner and the camera see what the physics steps.
//!
//! | module | what | seed |
//! |---|---|---|
//! | [`traversability`] | [`traversability::TraversabilityWorld`]: a Kurt3D-like robot on flat ground among boxes, spheres and cylinders; seven moves tried from a clone of the whole Rapier state; `calibration` (every constant, with why), random episodes and their rayon collection seeded by (root seed, episode id) | 000 (Ugur & Sahin) |
//! | [`outdoor`] | [`outdoor::OutdoorWorld`]: a height-field terrain with tall and dense grass, logs and trees; [`outdoor::Scenario`] (`tall_grass`, `obstacles`) from (scenario, seed); `step(v, omega, duration)` reports localized pose, wheel odometry, bumper and drive saturation; `calibration` | 003 (Kim et al.) |
//! | [`tabletop`] | [`tabletop::TabletopWorld`]: a fixed table, five objects (a sliding blue cube, a green block fixed to the table, a ball, a steel block too heavy to push, an irregular toy) placed per seeded reset, a Baxter-like hand (force-limited Cartesian palm, force-limited fingers); `lean_t`, `poke`, `open_g`, `close_g` towards a poi; contact force, finger gap, hand movement, object poses as truth; `calibration` | 001 (Chavez-Garcia et al.) |
//! | [`household`] | [`household::HouseholdWorld`]: a floor, a table and an open fridge with a shelf, ten objects (five simple, five complex; real masses and friction), one target per seed at a location with optional clutter; a differential base with wheel odometry, a revolute hip raising a level carriage, a force-limited two-finger gripper, a palm proximity ray, the Kinect + HD rig on a tilting neck (eq. 5.4); 10 Hz `step`, `held(2 s)`, `truth_*` for evaluation; `calibration` | 002 (chapter 5) |
//! | [`error`] | [`SimError`]: the core's errors plus the worlds' own | all |
//!
//! The Rapier sets both worlds step live in one private module (`rapier`): a world clones
//! them as a whole and continues bit for bit (tested against stepping the original). Outcomes
//! come from physics alone, never from an object's kind or a terrain class.

pub mod error;
pub mod household;
pub mod outdoor;
mod rapier;
pub mod tabletop;
pub mod traversability;

pub use error::SimError;
