//! The traversability world of seed 000 (sections 3.2, 4 and 5.1).

mod actions;
mod batch;
pub mod calibration;
mod episode;
mod physics;
mod world;

pub use self::episode::{
    collect_episodes, collect_episodes_cancellable, episode_rng, random_objects, EpisodeConfig, EpisodeRecord,
    ObjectKind, MAX_OBJECTS,
};

pub use self::actions::{Action, ACTIONS};

pub use self::batch::{step_worlds, Observation};

pub use self::world::{ActionOutcome, BodyState, TraversabilityWorld};
