//! The tabletop world of seed 001 (Chavez-Garcia et al., sections IV-A, IV-B and V-A): a fixed
//! table, five objects placed at random per reset, and a Baxter-like hand (a force-limited
//! Cartesian palm and two force-limited prismatic fingers; the arm's kinematics left out) that
//! leans on, pokes, opens and closes. Outcomes come from physics alone; the objects' poses are
//! returned as truth for evaluation. Perception (supervoxels, tracking) is afford-core's and the
//! experiment's, not this world's.
//!
//! Left out, on purpose: the arm's kinematics (the palm is what a Cartesian controller at the
//! wrist makes of it); a retract or home move (each action starts where the last one ended, as
//! eq. 1 has it, and its straight path may meet other objects, which physics then decides;
//! `reset` is the way home); the hand's orientation (level, fingers across the robot's y).

pub mod calibration;
pub(crate) mod physics;
mod world;

pub use self::world::{ObjectPose, TabletopAction, TabletopOutcome, TabletopWorld, TABLETOP_ACTIONS};
