//! Random episodes (seed 000, section 5.1) and their parallel collection.

use afford_core::features::traversability::traversability_features;
use afford_core::prelude::{RangeImage, ScanOptions, Scanner, Scene, SceneObject, Shape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

use super::world::{overlaps_robot_at_origin, ActionOutcome, TraversabilityWorld};
use crate::SimError;

/// The four object kinds of seed 000. Used only to generate scenes and to break results down
/// for evaluation: no outcome ever looks at it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ObjectKind {
    /// A rectangular box.
    Box,
    /// A sphere.
    Sphere,
    /// A cylinder standing on its end.
    UprightCylinder,
    /// A cylinder lying on its side.
    LyingCylinder,
}

impl ObjectKind {
    /// All kinds, in a fixed order.
    pub const ALL: [ObjectKind; 4] =
        [ObjectKind::Box, ObjectKind::Sphere, ObjectKind::UprightCylinder, ObjectKind::LyingCylinder];

    /// The name used on the command line and in Python.
    pub fn name(&self) -> &'static str {
        match self {
            ObjectKind::Box => "box",
            ObjectKind::Sphere => "sphere",
            ObjectKind::UprightCylinder => "upright_cylinder",
            ObjectKind::LyingCylinder => "lying_cylinder",
        }
    }

    /// Parses [`ObjectKind::name`].
    pub fn from_name(name: &str) -> Result<Self, SimError> {
        ObjectKind::ALL.into_iter().find(|k| k.name() == name).ok_or_else(|| {
            SimError::Core(afford_core::CoreError::invalid(
                "kinds",
                format!("{name:?}"),
                "expected box, sphere, upright_cylinder or lying_cylinder",
            ))
        })
    }

    /// The kind of a scene object; `None` for the shapes seed 000 does not draw (ellipsoids,
    /// capsules, hollow cylinders, frusta, compounds).
    pub fn of(object: &SceneObject) -> Option<Self> {
        Some(match object.shape {
            Shape::Box { .. } => ObjectKind::Box,
            Shape::Sphere { .. } => ObjectKind::Sphere,
            Shape::Cylinder { lying: false, .. } => ObjectKind::UprightCylinder,
            Shape::Cylinder { lying: true, .. } => ObjectKind::LyingCylinder,
            _ => return None,
        })
    }
}

/// How random episodes are drawn.
///
/// Objects are scattered in the robot's frontal half-plane (bearing in [-90, +90] deg) at
/// centre distances in `[min_distance_m, max_distance_m]` from the robot's centre, with
/// uniform headings. Sizes are drawn so that blockers are heavy enough that the 80 N drive
/// cannot slide them (boxes >= 0.26 m a side, upright cylinders r >= 0.12 m and L >= 0.4 m,
/// lying cylinders r >= 0.12 m and L >= 0.5 m, all >= 17 kg); whether an object blocks is
/// still decided by physics alone.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeConfig {
    /// Objects per episode.
    pub n_objects: usize,
    /// The kinds to draw from, uniformly.
    pub kinds: Vec<ObjectKind>,
    /// Nearest object centre (m).
    pub min_distance_m: f64,
    /// Farthest object centre (m).
    pub max_distance_m: f64,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        EpisodeConfig { n_objects: 10, kinds: ObjectKind::ALL.to_vec(), min_distance_m: 0.5, max_distance_m: 2.0 }
    }
}

/// Most objects an episode may hold.
pub const MAX_OBJECTS: usize = 64;

impl EpisodeConfig {
    /// Checks the counts and distances.
    pub fn validate(&self) -> Result<(), SimError> {
        if self.n_objects > MAX_OBJECTS {
            return Err(afford_core::CoreError::invalid(
                "n_objects",
                self.n_objects,
                format!("must be in [0, {MAX_OBJECTS}]"),
            )
            .into());
        }
        if self.kinds.is_empty() {
            return Err(afford_core::CoreError::invalid("kinds", "[]", "must name at least one kind").into());
        }
        let (lo, hi) = (self.min_distance_m, self.max_distance_m);
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo && hi <= 100.0) {
            return Err(afford_core::CoreError::invalid(
                "max_distance_m",
                format!("{hi} (min_distance_m {lo})"),
                "need 0 < min_distance_m < max_distance_m <= 100",
            )
            .into());
        }
        Ok(())
    }
}

/// The generator of episode `episode_id` under `root_seed`: ChaCha8 seeded by the root seed,
/// on stream `episode_id`, so every episode is independent of every other and of the order
/// or thread they run on.
pub fn episode_rng(root_seed: u64, episode_id: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(root_seed);
    rng.set_stream(episode_id);
    rng
}

fn random_shape(rng: &mut ChaCha8Rng, kind: ObjectKind) -> Shape {
    match kind {
        ObjectKind::Box => {
            Shape::Box { size: [rng.random_range(0.26..0.5), rng.random_range(0.26..0.5), rng.random_range(0.26..0.5)] }
        }
        ObjectKind::Sphere => Shape::Sphere { radius: rng.random_range(0.08..0.25) },
        ObjectKind::UprightCylinder => {
            Shape::Cylinder { radius: rng.random_range(0.12..0.2), length: rng.random_range(0.4..0.6), lying: false }
        }
        ObjectKind::LyingCylinder => {
            Shape::Cylinder { radius: rng.random_range(0.12..0.18), length: rng.random_range(0.5..0.8), lying: true }
        }
    }
}

/// Draws `config.n_objects` non-overlapping objects that do not touch the robot at the origin.
pub fn random_objects(rng: &mut ChaCha8Rng, config: &EpisodeConfig) -> Result<Vec<SceneObject>, SimError> {
    config.validate()?;
    let mut objects: Vec<SceneObject> = Vec::with_capacity(config.n_objects);
    let mut attempts = 0;
    while objects.len() < config.n_objects {
        attempts += 1;
        if attempts > 10_000 {
            return Err(afford_core::CoreError::invalid(
                "n_objects",
                config.n_objects,
                "could not place that many objects without overlaps; widen the distance range",
            )
            .into());
        }
        let kind = config.kinds[rng.random_range(0..config.kinds.len())];
        let shape = random_shape(rng, kind);
        let bearing = rng.random_range(-std::f64::consts::FRAC_PI_2..std::f64::consts::FRAC_PI_2);
        let distance = rng.random_range(config.min_distance_m..config.max_distance_m);
        let yaw = rng.random_range(0.0..std::f64::consts::TAU);
        let candidate = SceneObject::new(shape, distance * bearing.cos(), distance * bearing.sin(), yaw);
        if overlaps_robot_at_origin(&candidate) {
            continue;
        }
        let mut trial = objects.clone();
        trial.push(candidate);
        if Scene::new(trial.clone()).is_ok() {
            objects = trial;
        }
    }
    Ok(objects)
}

/// One collected episode: what the robot saw before acting and what each action did.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeRecord {
    /// The episode's id.
    pub episode_id: u64,
    /// The root seed it was drawn under.
    pub root_seed: u64,
    /// The scene.
    pub objects: Vec<SceneObject>,
    /// The 35,100 features of the initial scan.
    pub features: Vec<f32>,
    /// The seven outcomes, in `ACTIONS` order.
    pub outcomes: Vec<ActionOutcome>,
}

/// Collects the episodes `episode_ids` in parallel (rayon), in the order given; the result
/// does not depend on the thread count.
pub fn collect_episodes(
    config: &EpisodeConfig,
    root_seed: u64,
    episode_ids: &[u64],
    scanner: &Scanner,
) -> Result<Vec<EpisodeRecord>, SimError> {
    collect_episodes_cancellable(config, root_seed, episode_ids, scanner, &AtomicBool::new(false))
}

/// [`collect_episodes`] that stops early with [`SimError::Cancelled`] once `cancel` is set
/// (checked before each episode, so a caller waits at most for the episodes in flight).
pub fn collect_episodes_cancellable(
    config: &EpisodeConfig,
    root_seed: u64,
    episode_ids: &[u64],
    scanner: &Scanner,
    cancel: &AtomicBool,
) -> Result<Vec<EpisodeRecord>, SimError> {
    config.validate()?;
    episode_ids
        .par_iter()
        // One image buffer per worker: a fresh 720 x 720 image costs as much in page faults
        // as the scan itself.
        .map_init(
            || None,
            |image: &mut Option<RangeImage>, &episode_id| {
                if cancel.load(Ordering::Relaxed) {
                    return Err(SimError::Cancelled);
                }
                let mut rng = episode_rng(root_seed, episode_id);
                let objects = random_objects(&mut rng, config)?;
                let world = TraversabilityWorld::new(objects.clone())?;
                let image = match image {
                    Some(image) => {
                        world.scan_into(scanner, &ScanOptions::default(), image)?;
                        image
                    }
                    None => image.insert(world.scan(scanner, &ScanOptions::default())?),
                };
                let features = traversability_features(image, None)?;
                let outcomes = world.try_all_actions();
                Ok(EpisodeRecord { episode_id, root_seed, objects, features, outcomes })
            },
        )
        .collect()
}
