//! The error type of afford-sim.

use afford_core::CoreError;
use thiserror::Error;

/// Everything afford-sim can refuse.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// An error of the scene, scanner or features.
    #[error(transparent)]
    Core(#[from] CoreError),
    /// An action name that is not one of `ACTIONS`.
    #[error("unknown action {name:?}; expected one of {expected}")]
    UnknownAction {
        /// The name given.
        name: String,
        /// The valid names, comma separated.
        expected: String,
    },
    /// A scene object overlaps the robot's body at its start pose.
    #[error("objects[{index}] overlaps the robot at its start pose")]
    OverlapsRobot {
        /// Index of the object.
        index: usize,
    },
    /// A long call stopped early because its caller set the cancel flag (e.g. on Ctrl-C).
    #[error("cancelled before it finished")]
    Cancelled,
}
