//! Helpers shared by the integration tests (each test file includes this module).
#![allow(dead_code)] // not every test file uses every helper

use afford_core::prelude::*;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// The shipped standard benchmark scene.
pub fn standard_scene() -> Scene {
    let text = include_str!("../../../../python/afford/data/standard_scene.json");
    afford_core::scene::scene_from_json(text).expect("standard scene parses")
}

/// `n` random, non-overlapping primitives of every kind within 4 m of the origin.
pub fn random_scene(rng: &mut ChaCha8Rng, n: usize) -> Scene {
    let mut objects: Vec<SceneObject> = Vec::new();
    while objects.len() < n {
        let shape = match rng.random_range(0..4) {
            0 => Shape::Box {
                size: [rng.random_range(0.05..1.0), rng.random_range(0.05..1.0), rng.random_range(0.05..1.0)],
            },
            1 => Shape::Sphere { radius: rng.random_range(0.03..0.6) },
            k => Shape::Cylinder {
                radius: rng.random_range(0.03..0.5),
                length: rng.random_range(0.05..1.2),
                lying: k == 3,
            },
        };
        let object = SceneObject::new(
            shape,
            rng.random_range(-4.0..4.0),
            rng.random_range(-4.0..4.0),
            rng.random_range(-4.0..4.0),
        );
        let mut candidate = objects.clone();
        candidate.push(object);
        if Scene::new(candidate.clone()).is_ok() {
            objects = candidate;
        }
    }
    Scene::new(objects).expect("validated above")
}
