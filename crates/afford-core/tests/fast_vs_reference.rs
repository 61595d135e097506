//! The fast scanner equals the parry reference on every pixel of random scenes.

mod common;

use afford_core::prelude::*;
use common::random_scene;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const TOLERANCE_M: f32 = 1e-4;

fn random_config(rng: &mut ChaCha8Rng) -> ScannerConfig {
    let v_fov = rng.random_range(0.2..std::f64::consts::PI);
    let top = rng.random_range(-std::f64::consts::FRAC_PI_2 + v_fov..=std::f64::consts::FRAC_PI_2);
    ScannerConfig {
        width: rng.random_range(8..90),
        height: rng.random_range(8..90),
        h_fov_rad: if rng.random_bool(0.2) { 2.0 * std::f64::consts::PI } else { rng.random_range(0.2..6.2) },
        v_fov_rad: v_fov,
        pitch_top_rad: top,
        max_range_m: rng.random_range(1.0..12.0),
        mount_forward_m: rng.random_range(-0.3..0.3),
        mount_height_m: rng.random_range(0.05..1.5),
    }
}

fn assert_same(fast: &RangeImage, reference: &RangeImage, what: &str) {
    let w = fast.width();
    for i in 0..fast.ranges.len() {
        let (a, b) = (fast.ranges[i], reference.ranges[i]);
        assert!(
            (a - b).abs() <= TOLERANCE_M && fast.hit[i] == reference.hit[i],
            "{what}: pixel ({}, {}) fast {a} (hit {}, object {}) vs reference {b} (hit {}, object {})",
            i / w,
            i % w,
            fast.hit[i],
            fast.object_index[i],
            reference.hit[i],
            reference.object_index[i]
        );
    }
}

#[test]
fn fast_equals_reference_on_1000_random_scenes() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261213);
    let mut object_pixels = 0usize;
    for case in 0..1000 {
        let config = random_config(&mut rng);
        let n = rng.random_range(0..12);
        let scene = random_scene(&mut rng, n);
        let pose =
            RobotPose::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-4.0..4.0));
        let scanner = Scanner::new(config).expect("valid config");
        let fast = scanner.scan(&scene, pose, &ScanOptions::default()).expect("fast scan");
        let reference = scanner
            .scan(&scene, pose, &ScanOptions { path: ScanPath::Reference, ..ScanOptions::default() })
            .expect("reference scan");
        assert_same(&fast, &reference, &format!("case {case} ({config:?}, {n} objects, {pose:?})"));
        object_pixels += fast.object_index.iter().filter(|&&i| i >= 0).count();
    }
    // The property means something only if objects are actually seen.
    assert!(object_pixels > 50_000, "only {object_pixels} object pixels in 1000 scenes");
}

#[test]
fn fast_equals_reference_on_the_standard_scene_at_full_resolution() {
    let scene = common::standard_scene();
    let scanner = Scanner::new(ScannerConfig::default()).expect("default config");
    for pose in [RobotPose::default(), RobotPose::new(0.3, -0.2, 0.4)] {
        let fast = scanner.scan(&scene, pose, &ScanOptions::default()).expect("fast scan");
        let reference = scanner
            .scan(&scene, pose, &ScanOptions { path: ScanPath::Reference, ..ScanOptions::default() })
            .expect("reference scan");
        assert_same(&fast, &reference, &format!("standard scene from {pose:?}"));
        let seen: std::collections::BTreeSet<i32> = fast.object_index.iter().copied().filter(|&i| i >= 0).collect();
        assert!(seen.len() >= 8, "only objects {seen:?} visible");
    }
}

/// A single household shape (the shapes the scanner casts through the geometry core).
fn household_shape(rng: &mut ChaCha8Rng) -> Shape {
    match rng.random_range(0..5) {
        0 => Shape::Ellipsoid {
            semi_axes: [rng.random_range(0.03..0.4), rng.random_range(0.03..0.4), rng.random_range(0.03..0.4)],
        },
        1 => {
            let radius = rng.random_range(0.03..0.3);
            Shape::Capsule { radius, length: 2.0 * radius + rng.random_range(0.0..0.6), lying: rng.random_bool(0.5) }
        }
        2 => {
            let outer_radius = rng.random_range(0.03..0.4);
            let height = rng.random_range(0.05..0.6);
            Shape::HollowCylinder {
                outer_radius,
                height,
                wall_thickness: outer_radius * rng.random_range(0.05..0.9),
                bottom_thickness: height * rng.random_range(0.05..0.9),
            }
        }
        3 => Shape::Frustum {
            bottom_radius: rng.random_range(0.0..0.4),
            top_radius: rng.random_range(0.02..0.4),
            height: rng.random_range(0.05..0.6),
        },
        _ => {
            Shape::Box { size: [rng.random_range(0.05..0.6), rng.random_range(0.05..0.6), rng.random_range(0.05..0.6)] }
        }
    }
}

#[test]
fn fast_equals_reference_on_300_random_household_scenes() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut object_pixels = 0usize;
    for case in 0..300 {
        let config = random_config(&mut rng);
        let n = rng.random_range(1..8);
        let objects: Vec<SceneObject> = (0..n)
            .map(|_| {
                let shape = if rng.random_bool(0.3) {
                    let parts = (0..rng.random_range(1..4))
                        .map(|_| {
                            SceneObject::new(
                                household_shape(&mut rng),
                                rng.random_range(-0.3..0.3),
                                rng.random_range(-0.3..0.3),
                                rng.random_range(-3.0..3.0),
                            )
                            .at_height(rng.random_range(0.0..0.3))
                            .tilted(rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5))
                        })
                        .collect();
                    Shape::Compound { parts }
                } else {
                    household_shape(&mut rng)
                };
                SceneObject::new(
                    shape,
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0),
                )
                .at_height(rng.random_range(0.0..0.8))
            })
            .collect();
        // Overlaps do not matter to a scan.
        let scene = Scene::from_physics(objects).expect("valid objects");
        let pose =
            RobotPose::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-4.0..4.0));
        let scanner = Scanner::new(config).expect("valid config");
        let fast = scanner.scan(&scene, pose, &ScanOptions::default()).expect("fast scan");
        let reference = scanner
            .scan(&scene, pose, &ScanOptions { path: ScanPath::Reference, ..ScanOptions::default() })
            .expect("reference scan");
        assert_same(&fast, &reference, &format!("household case {case} ({config:?}, {n} objects, {pose:?})"));
        object_pixels += fast.object_index.iter().filter(|&&i| i >= 0).count();
    }
    assert!(object_pixels > 10_000, "only {object_pixels} object pixels in 300 scenes");
}
