//! The tabletop world of seed 001 (Chavez-Garcia et al., sections IV-A, IV-B and V-A): a fixed
//! table, five objects placed at random per reset, and a Baxter-like hand (a force-limited
//! Cartesian palm and two force-limited prismatic fingers; the arm's kinematics left out) that
//! leans on, pokes, opens and closes. Outcomes come from physics alone; the objects' poses are
//! returned as truth for evaluation. Perception (supervoxels, tracking) is afford-core's and the
//! experiment's, not this world's.

pub mod calibration;
mod physics;
mod world;

pub use self::world::{ObjectPose, TabletopAction, TabletopOutcome, TabletopWorld, TABLETOP_ACTIONS};
