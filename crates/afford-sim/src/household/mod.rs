//! The household world of seed 002 (chapter 5, sections 5.1-5.3): a floor, a table and an open
//! fridge with a shelf; ten household objects (five simple, five complex) with real masses and
//! friction, one target placed per seed at a location with optional clutter beside it; and the
//! thesis's mobile manipulator: a differential base with wheel odometry, one revolute hip
//! raising a level carriage with a force-limited two-finger gripper, a palm proximity sensor
//! and the Kinect + HD rig on a tilting neck (eq. 5.4's offsets). Controlled at 10 Hz
//! ([`HouseholdWorld::step`]); a grasp succeeds through contacts only
//! ([`HouseholdWorld::held`]). Everything named `truth_*` is for evaluation, never for control;
//! [`HouseholdWorld::push_object`] is the experimenter's hand moving an object (fig. 5.11).
//!
//! Left out, on purpose: the Delft hand's three curling phalanges (two independent
//! force-limited fingers stand in, see [`calibration`]); collisions of the arm beam and the
//! head (only the base, column, palm and fingers touch the world); the fridge's door; the
//! neck's pan and its dynamics (the tilt is set exactly); tipping of the base (planar).
//! Perception (tracker, locator) and the state machine are the experiment's, not this world's.

pub mod calibration;
mod world;

pub use self::world::{BodyPose, GripperCommand, HouseholdConfig, HouseholdWorld, Location, Observation};
