//! The RGB-D rig: the fast path equals the parry reference on every pixel of random scenes,
//! frames are bit-identical at any thread count, and the depth effects do what their sources say.

mod common;

use afford_core::prelude::*;
use afford_core::rgbd::{
    look_at, CameraPose, CameraRig, ColorCamera, DepthNoise, Intrinsics, KinectCamera, KinectEffects, Light,
    RenderOptions, RenderPath, RgbdFrame, HIT_FLOOR, HIT_NOTHING,
};
use afford_core::scene::{Appearance, Texture};
use common::random_scene;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const TOLERANCE_M: f32 = 1e-4;

fn exact_camera(intr: Intrinsics) -> KinectCamera {
    KinectCamera::new(intr, KinectEffects::off()).expect("valid camera")
}

fn reference() -> RenderOptions {
    RenderOptions { path: RenderPath::Reference, ..RenderOptions::default() }
}

fn assert_same_depth(fast: &RgbdFrame, reference: &RgbdFrame, what: &str) {
    let w = fast.width();
    for i in 0..fast.depth_m.len() {
        let (a, b) = (fast.depth_m[i], reference.depth_m[i]);
        let same = fast.valid[i] == reference.valid[i] && (!fast.valid[i] || (a - b).abs() <= TOLERANCE_M);
        assert!(
            same,
            "{what}: pixel (u {}, v {}) fast {a} (valid {}, object {}) vs reference {b} (valid {}, object {})",
            i % w,
            i / w,
            fast.valid[i],
            fast.object_index[i],
            reference.valid[i],
            reference.object_index[i]
        );
    }
}

/// A random pose looking into the scene's region: mostly from above the floor towards a point
/// near the objects, sometimes an arbitrary rotation (rolled, upside down, from below the floor).
fn random_pose(rng: &mut ChaCha8Rng) -> CameraPose {
    let eye = [rng.random_range(-6.0..6.0), rng.random_range(-6.0..6.0), rng.random_range(0.05..3.0)];
    if rng.random_bool(0.15) {
        // A random rotation from a random unit quaternion.
        let q: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-6);
        let [w, x, y, z] = q.map(|v| v / n);
        let r = [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ];
        let eye = [eye[0], eye[1], if rng.random_bool(0.2) { -eye[2] } else { eye[2] }];
        return CameraPose::new(eye, r).expect("a rotation");
    }
    let target = [rng.random_range(-4.0..4.0), rng.random_range(-4.0..4.0), rng.random_range(0.0..0.8)];
    look_at(eye, target, [0.0, 0.0, 1.0])
        .unwrap_or_else(|_| look_at(eye, [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]).expect("valid"))
}

/// `n` random non-overlapping objects of every shape (the household ones too) within 4 m of the
/// origin, resting on the floor or on a base up to 1 m high (a table top, a shelf).
fn household_scene(rng: &mut ChaCha8Rng, n: usize) -> Scene {
    let mut objects: Vec<SceneObject> = Vec::new();
    let mut attempts = 0;
    while objects.len() < n && attempts < 200 {
        attempts += 1;
        let shape = match rng.random_range(0..10) {
            0 => Shape::Box {
                size: [rng.random_range(0.05..1.0), rng.random_range(0.05..1.0), rng.random_range(0.05..1.0)],
            },
            1 => Shape::Sphere { radius: rng.random_range(0.03..0.6) },
            k @ (2 | 3) => Shape::Cylinder {
                radius: rng.random_range(0.03..0.5),
                length: rng.random_range(0.05..1.2),
                lying: k == 3,
            },
            4 => Shape::Ellipsoid {
                semi_axes: [rng.random_range(0.03..0.5), rng.random_range(0.03..0.5), rng.random_range(0.03..0.5)],
            },
            k @ (5 | 6) => {
                let radius = rng.random_range(0.03..0.4);
                Shape::Capsule { radius, length: 2.0 * radius + rng.random_range(0.0..0.8), lying: k == 6 }
            }
            7 | 8 => {
                let outer_radius = rng.random_range(0.03..0.5);
                let height = rng.random_range(0.05..0.8);
                Shape::HollowCylinder {
                    outer_radius,
                    height,
                    wall_thickness: outer_radius * rng.random_range(0.05..0.9),
                    bottom_thickness: height * rng.random_range(0.05..0.9),
                }
            }
            _ => Shape::Frustum {
                bottom_radius: rng.random_range(0.02..0.5),
                top_radius: rng.random_range(0.0..0.5),
                height: rng.random_range(0.05..0.8),
            },
        };
        let object = SceneObject::new(
            shape,
            rng.random_range(-4.0..4.0),
            rng.random_range(-4.0..4.0),
            rng.random_range(-4.0..4.0),
        )
        .at_height(if rng.random_bool(0.5) { 0.0 } else { rng.random_range(0.0..1.0) });
        let mut candidate = objects.clone();
        candidate.push(object);
        if Scene::new(candidate.clone()).is_ok() {
            objects = candidate;
        }
    }
    Scene::new(objects).expect("validated above")
}

#[test]
fn fast_equals_reference_on_1000_random_scenes() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261222);
    let mut object_pixels = 0usize;
    for case in 0..1000 {
        let intr = Intrinsics::KINECT.scaled(rng.random_range(0.04..0.12));
        let n = rng.random_range(0..12);
        // Half the scenes hold the scanner's four kinds on the floor, half every household shape.
        let scene = if case % 2 == 0 { random_scene(&mut rng, n) } else { household_scene(&mut rng, n) };
        let pose = random_pose(&mut rng);
        let camera = exact_camera(intr);
        let fast = camera.render(&scene, &pose, &RenderOptions::default()).expect("fast");
        let slow = camera.render(&scene, &pose, &reference()).expect("reference");
        assert_same_depth(&fast, &slow, &format!("case {case} ({intr:?}, {n} objects, {pose:?})"));
        object_pixels += fast.object_index.iter().filter(|&&i| i >= 0).count();
    }
    // The property means something only if objects are actually seen.
    assert!(object_pixels > 50_000, "only {object_pixels} object pixels in 1000 scenes");
}

#[test]
fn fast_equals_reference_at_full_resolution() {
    let scene = common::standard_scene();
    let pose = look_at([-0.5, 0.0, 1.2], [2.0, 0.0, 0.2], [0.0, 0.0, 1.0]).expect("valid");
    let camera = exact_camera(Intrinsics::KINECT);
    let fast = camera.render(&scene, &pose, &RenderOptions::default()).expect("fast");
    let slow = camera.render(&scene, &pose, &reference()).expect("reference");
    assert_same_depth(&fast, &slow, "standard scene");
    assert_eq!(fast.rgb.len(), 640 * 480);
}

fn frame_bits(f: &RgbdFrame) -> (Vec<u32>, Vec<[u8; 3]>, Vec<i32>, Vec<bool>) {
    (f.depth_m.iter().map(|v| v.to_bits()).collect(), f.rgb.clone(), f.object_index.clone(), f.valid.clone())
}

#[test]
fn frames_are_bit_identical_for_one_and_two_threads() {
    let scene = common::standard_scene();
    let pose = look_at([-0.5, 0.3, 1.0], [2.0, 0.0, 0.2], [0.0, 0.0, 1.0]).expect("valid");
    let kinect = KinectCamera::new(Intrinsics::KINECT.scaled(0.5), KinectEffects::default()).expect("valid");
    let options = RenderOptions { seed: 7, ..RenderOptions::default() };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        pool.install(|| frame_bits(&kinect.render(&scene, &pose, &options).expect("render")))
    };
    let one = run(1);
    assert_eq!(one, run(2));
    // The seed matters, and noise is on.
    let other = frame_bits(&kinect.render(&scene, &pose, &RenderOptions { seed: 8, ..options }).expect("render"));
    assert_ne!(one.0, other.0);
}

/// Camera at height `h_m` pitched `pitch_rad` down over an empty floor: the depth of pixel
/// (u, v) is where its ray meets z = 0, computed here in the camera frame: the floor's normal
/// n_c = R^T e_z, the point z (a, b, 1) on it has n_c . (a, b, 1) z = -h.
#[test]
fn effects_off_give_the_exact_floor_distance() {
    let h_m = 1.1;
    let pitch = 0.5_f64;
    let pose = look_at([0.0, 0.0, h_m], [1.0, 0.0, h_m - pitch.tan()], [0.0, 0.0, 1.0]).expect("valid");
    let intr = Intrinsics::KINECT.scaled(0.25);
    let frame = exact_camera(intr).render(&Scene::default(), &pose, &RenderOptions::default()).expect("render");
    let r = pose.rotation();
    let n_c = [r[2][0], r[2][1], r[2][2]];
    let mut floor = 0;
    for v in 0..intr.height {
        for u in 0..intr.width {
            let i = v * intr.width + u;
            let (a, b) = ((u as f64 - intr.cx) / intr.fx, (v as f64 - intr.cy) / intr.fy);
            let dot = n_c[0] * a + n_c[1] * b + n_c[2];
            if dot < 0.0 {
                let z = -h_m / dot;
                assert!(frame.valid[i] && frame.object_index[i] == HIT_FLOOR, "({u}, {v})");
                assert!((f64::from(frame.depth_m[i]) - z).abs() <= 1e-6 * z, "({u}, {v}): {} vs {z}", frame.depth_m[i]);
                floor += 1;
            } else {
                assert!(!frame.valid[i] && frame.object_index[i] == HIT_NOTHING && frame.depth_m[i].is_nan());
            }
        }
    }
    assert!(floor > intr.len() / 2);
    for p in frame.points_world().iter().filter(|p| !p[0].is_nan()) {
        assert!(p[2].abs() < 1e-5 * (1.0 + p[0].abs()), "{p:?}");
    }
}

/// A box face straight ahead at distance d: every pixel on it reads depth d exactly.
fn wall_scene(distance_m: f64) -> (Scene, CameraPose) {
    let scene = Scene::new(vec![SceneObject::new(Shape::Box { size: [0.2, 3.0, 3.0] }, distance_m + 0.1, 0.0, 0.0)])
        .expect("valid");
    let pose = look_at([0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 0.0, 1.0]).expect("valid");
    (scene, pose)
}

#[test]
fn the_blind_zone_and_the_far_limit_hold_no_depth() {
    let intr = Intrinsics::KINECT.scaled(0.1);
    for (distance, expect_valid) in [(0.3, false), (0.44, false), (0.6, true), (4.5, true), (5.5, false)] {
        let (scene, pose) = wall_scene(distance);
        let effects = KinectEffects { edge_dropout: 0.0, ..KinectEffects::default() };
        let frame = KinectCamera::new(intr, effects)
            .expect("valid")
            .render(&scene, &pose, &RenderOptions::default())
            .expect("render");
        let centre = (intr.height / 2) * intr.width + intr.width / 2;
        assert_eq!(frame.object_index[centre], 0);
        assert_eq!(frame.valid[centre], expect_valid, "wall at {distance} m");
        for (&z, &ok) in frame.depth_m.iter().zip(&frame.valid) {
            assert_eq!(ok, !z.is_nan());
            assert!(!ok || (0.45..=5.0).contains(&z), "{z}");
        }
        // With the effects off the wall reads exactly.
        let exact = exact_camera(intr).render(&scene, &pose, &RenderOptions::default()).expect("render");
        assert!((f64::from(exact.depth_m[centre]) - distance).abs() < 1e-6);
    }
}

#[test]
fn depth_noise_has_the_published_spread_and_quantisation_its_lattice() {
    let distance = 2.0;
    let (scene, pose) = wall_scene(distance);
    let intr = Intrinsics::KINECT.scaled(0.5);
    let only_noise = KinectEffects { disparity_step_px: 0.0, edge_dropout: 0.0, ..KinectEffects::default() };
    let frame = KinectCamera::new(intr, only_noise)
        .expect("valid")
        .render(&scene, &pose, &RenderOptions::default())
        .expect("render");
    let errors: Vec<f64> = frame
        .depth_m
        .iter()
        .zip(&frame.object_index)
        .filter(|(z, &o)| o == 0 && !z.is_nan())
        .map(|(&z, _)| f64::from(z) - distance)
        .collect();
    assert!(errors.len() > 10_000);
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let sd = (errors.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / errors.len() as f64).sqrt();
    let expected = 1.425e-3 * distance * distance;
    assert!((sd - expected).abs() < 0.05 * expected, "sd {sd} vs {expected}");
    assert!(mean.abs() < 0.05 * expected, "mean {mean}");

    let only_quantised = KinectEffects { depth_noise: DepthNoise::Off, edge_dropout: 0.0, ..KinectEffects::default() };
    let frame = KinectCamera::new(intr, only_quantised)
        .expect("valid")
        .render(&scene, &pose, &RenderOptions::default())
        .expect("render");
    let fb = intr.fx * 0.075;
    for (&z, _) in frame.depth_m.iter().zip(&frame.object_index).filter(|(z, &o)| o == 0 && !z.is_nan()) {
        // The reading is f b / (k / 8) for an integer k, the nearest such to 2 m.
        let k = fb / f64::from(z) * 8.0;
        assert!((k - k.round()).abs() < 1e-3, "{z}: {k}");
        assert!((f64::from(z) - distance).abs() <= 0.5 * distance * distance / fb * 0.125 * 1.01);
    }
}

#[test]
fn dropouts_hit_black_surfaces_and_depth_edges() {
    let intr = Intrinsics::KINECT.scaled(0.25);
    let pose = look_at([0.0, 0.0, 1.2], [2.0, 0.0, 0.0], [0.0, 0.0, 1.0]).expect("valid");
    let black_only = KinectEffects { edge_dropout: 0.0, black_dropout: 1.0, ..KinectEffects::default() };
    let camera = KinectCamera::new(intr, black_only).expect("valid");
    let black_floor = RenderOptions { floor_albedo: [0.05, 0.05, 0.05], ..RenderOptions::default() };
    let frame = camera.render(&Scene::default(), &pose, &black_floor).expect("render");
    assert!(frame.object_index.contains(&HIT_FLOOR) && !frame.valid.contains(&true));
    // The rgb still shows the floor.
    assert!(frame.rgb.iter().any(|c| c[0] == 13));

    let scene = Scene::new(vec![SceneObject::new(Shape::Box { size: [0.3, 0.3, 0.5] }, 2.0, 0.0, 0.0)]).expect("valid");
    let edges_only = KinectEffects { edge_dropout: 1.0, black_dropout: 0.0, ..KinectEffects::off() };
    let frame = KinectCamera::new(intr, edges_only)
        .expect("valid")
        .render(&scene, &pose, &RenderOptions::default())
        .expect("render");
    let exact = exact_camera(intr).render(&scene, &pose, &RenderOptions::default()).expect("render");
    let (w, h) = (intr.width, intr.height);
    let mut edges = 0;
    for v in 0..h {
        for u in 0..w {
            let i = v * w + u;
            if !exact.valid[i] {
                assert!(!frame.valid[i]);
                continue;
            }
            let z = exact.depth_m[i];
            let mut neighbours = vec![];
            if u > 0 {
                neighbours.push(i - 1)
            }
            if u + 1 < w {
                neighbours.push(i + 1)
            }
            if v > 0 {
                neighbours.push(i - w)
            }
            if v + 1 < h {
                neighbours.push(i + w)
            }
            let edge = neighbours
                .iter()
                .any(|&j| !exact.valid[j] || (exact.depth_m[j] - z).abs() > 0.04 * exact.depth_m[j].min(z));
            edges += usize::from(edge);
            assert_eq!(frame.valid[i], !edge, "pixel ({u}, {v}): edge {edge}");
            if !edge {
                assert_eq!(frame.depth_m[i], z);
            }
        }
    }
    assert!(edges > 20, "{edges} edge pixels");
    assert!(frame.valid.iter().filter(|&&ok| ok).count() > intr.len() / 3);
}

#[test]
fn the_rig_places_the_hd_camera_by_eq_3_6_and_projects_boxes_by_eqs_3_8_to_3_12() {
    let rig = CameraRig::default();
    let kinect_pose = look_at([0.2, -0.1, 1.3], [2.0, 0.5, 0.4], [0.0, 0.0, 1.0]).expect("valid");
    let color_pose = rig.color_pose(&kinect_pose).expect("valid");
    // A world point's HD-camera coordinates are R X_k + T (R its nearest rotation: within 2e-4).
    let world = [1.7, 0.3, 0.6];
    let xk = kinect_pose.to_camera(world);
    let xc = color_pose.to_camera(world);
    let r = rig.rotation();
    let t = rig.translation_m();
    for i in 0..3 {
        let want = r[i][0] * xk[0] + r[i][1] * xk[1] + r[i][2] * xk[2] + t[i];
        assert!((xc[i] - want).abs() < 1e-3, "{i}: {} vs {want}", xc[i]);
    }
    // The eqs. by hand at 1.5 m, for the corners of the box (100, 200)-(300, 260).
    let z = 1.5;
    let by_hand = |u: f64, v: f64| {
        let (xkw, ykw) = ((u - 313.4031) / 521.1204 * z, (v - 256.1400) / 520.5478 * z);
        let xcw = 0.9996 * xkw - 0.0123 * ykw - 0.0262 * z + 0.0147016;
        let ycw = 0.0125 * xkw + 0.9999 * ykw + 0.0072 * z + 0.0408244;
        (xcw / z * 990.2451 + 670.8475, ycw / z * 989.2745 + 418.1278)
    };
    let (x, y) = by_hand(100.0, 200.0);
    let (px, py) = rig.project_pixel(100.0, 200.0, z).expect("valid");
    assert!((px - x).abs() < 1e-9 && (py - y).abs() < 1e-9);
    let corners = [by_hand(100.0, 200.0), by_hand(300.0, 200.0), by_hand(100.0, 260.0), by_hand(300.0, 260.0)];
    let want = [
        corners.iter().map(|c| c.0).fold(f64::INFINITY, f64::min),
        corners.iter().map(|c| c.1).fold(f64::INFINITY, f64::min),
        corners.iter().map(|c| c.0).fold(f64::NEG_INFINITY, f64::max),
        corners.iter().map(|c| c.1).fold(f64::NEG_INFINITY, f64::max),
    ];
    let b = rig.project_box(100.0, 200.0, 300.0, 260.0, z).expect("valid");
    for k in 0..4 {
        assert!((b[k] - want[k]).abs() < 1e-9, "{b:?} vs {want:?}");
    }
    // The skew of R shows: the box's left edge comes from its bottom-left corner.
    assert!(want[0] < corners[0].0);
    assert!(rig.project_pixel(1.0, 1.0, 0.0).expect_err("zero depth").to_string().contains("depth_m"));
    // The rig renders both frames; the HD one at 1280 x 960.
    let scene = Scene::new(vec![SceneObject::new(Shape::Sphere { radius: 0.2 }, 2.0, 0.5, 0.0)]).expect("valid");
    let small = CameraRig::new(
        KinectCamera::new(Intrinsics::KINECT.scaled(0.1), KinectEffects::default()).expect("valid"),
        ColorCamera::new(Intrinsics::COLOR.scaled(0.05)).expect("valid"),
        *rig.rotation(),
        rig.translation_m(),
    )
    .expect("valid");
    let (k, c) = small.render(&scene, &kinect_pose, &RenderOptions::default()).expect("render");
    assert_eq!((k.width(), c.width()), (64, 64));
    assert_eq!(ColorCamera::default().intrinsics().width, 1280);
}

#[test]
fn bad_intrinsics_and_effects_are_refused_by_name() {
    let bad = [
        (Intrinsics { fx: f64::NAN, ..Intrinsics::KINECT }, "fx"),
        (Intrinsics { width: 0, ..Intrinsics::KINECT }, "width"),
        (Intrinsics { cy: f64::INFINITY, ..Intrinsics::KINECT }, "cy"),
    ];
    for (intr, name) in bad {
        let e = KinectCamera::new(intr, KinectEffects::default()).expect_err("bad");
        assert!(e.to_string().contains(name), "{e}");
    }
    let e = KinectCamera::new(Intrinsics::KINECT, KinectEffects { max_depth_m: 0.1, ..KinectEffects::default() })
        .expect_err("bad");
    assert!(e.to_string().contains("max_depth_m"), "{e}");
}

/// A random appearance: every texture kind, colours from black to white (so scenes with and
/// without black surfaces both occur), random seeds.
fn random_appearance(rng: &mut ChaCha8Rng) -> Appearance {
    let colour = |rng: &mut ChaCha8Rng| {
        let top = if rng.random_bool(0.3) { 0.15 } else { 1.0 };
        [0, 1, 2].map(|_| rng.random_range(0.0..top))
    };
    let color = colour(rng);
    let texture = match rng.random_range(0..5) {
        0 => Texture::Uniform,
        1 => Texture::Stripes { period_m: rng.random_range(0.005..0.5), color: colour(rng), axis: Default::default() },
        2 => Texture::Checker { cell_m: rng.random_range(0.005..0.5), color: colour(rng) },
        3 => Texture::Noise { scale_m: rng.random_range(0.003..0.5), amplitude: rng.random_range(0.0..1.0) },
        _ => {
            let z = rng.random_range(-0.3..0.3);
            Texture::LabelBand { z_min_m: z, z_max_m: z + rng.random_range(0.01..0.3), color: colour(rng) }
        }
    };
    Appearance { color, texture, seed: rng.random() }
}

/// Random Kinect effects: the defaults, all off, Nguyen's model (surface angles), and random
/// ranges, disparity steps (powers of two and not, tiny ones that bypass the look-up) and
/// dropout probabilities.
fn random_effects(rng: &mut ChaCha8Rng) -> KinectEffects {
    match rng.random_range(0..5) {
        0 => KinectEffects::default(),
        1 => KinectEffects::off(),
        2 => KinectEffects { depth_noise: DepthNoise::Nguyen, ..KinectEffects::default() },
        _ => {
            let min_depth_m = rng.random_range(0.0..1.0);
            KinectEffects {
                min_depth_m,
                max_depth_m: if rng.random_bool(0.2) {
                    f64::INFINITY
                } else {
                    min_depth_m + rng.random_range(0.5..9.0)
                },
                depth_noise: DepthNoise::Khoshelham { coefficient_per_m: rng.random_range(0.0..0.01) },
                disparity_step_px: [0.0, 0.125, 0.25, 0.1, 0.003, 1.0][rng.random_range(0..6)],
                baseline_m: rng.random_range(0.02..0.2),
                edge_jump_fraction: rng.random_range(0.005..0.2),
                edge_dropout: [0.0, 1e-20, 0.5, 1.0][rng.random_range(0..4)],
                black_albedo: rng.random_range(0.0..0.3),
                black_dropout: [0.0, 1e-20, 0.95, 1.0][rng.random_range(0..4)],
            }
        }
    }
}

fn assert_same_bits(new: &RgbdFrame, previous: &RgbdFrame, what: &str) {
    let (a, b) = (frame_bits(new), frame_bits(previous));
    for (i, (x, y)) in a.0.iter().zip(&b.0).enumerate() {
        assert_eq!(x, y, "{what}: depth bits at pixel {i}");
    }
    assert!(a.1 == b.1 && a.2 == b.2 && a.3 == b.3, "{what}: rgb, object index or valid differ");
}

/// The renderer equals its previous twin (`render_previous`: the effects pass before it
/// worked in place and quantised by look-up) bit for bit: every pixel and channel of 300
/// random scenes with random textures, effects, floors, lights and seeds, Kinect and colour
/// camera, and the standard tabletop at full size.
#[test]
fn the_renderer_equals_its_previous_twin_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261222_2);
    let mut dark_floors = 0;
    for case in 0..300 {
        let intr = Intrinsics::KINECT.scaled(rng.random_range(0.05..0.2));
        let n = rng.random_range(0..10);
        let base = if case % 2 == 0 { random_scene(&mut rng, n) } else { household_scene(&mut rng, n) };
        let objects: Vec<SceneObject> =
            base.objects().iter().map(|o| o.clone().with_appearance(random_appearance(&mut rng))).collect();
        let scene = Scene::new(objects).expect("the same objects, repainted");
        let pose = random_pose(&mut rng);
        let floor = if rng.random_bool(0.2) { 0.12 } else { 1.0 };
        dark_floors += usize::from(floor < 1.0);
        let options = RenderOptions {
            floor_albedo: [0, 1, 2].map(|_| rng.random_range(0.0..floor)),
            seed: rng.random(),
            light: if rng.random_bool(0.3) {
                Light { direction: [0.3, -0.2, 0.9], diffuse: 0.6, ambient: 0.4 }
            } else {
                Light::default()
            },
            ..RenderOptions::default()
        };
        let camera = KinectCamera::new(intr, random_effects(&mut rng)).expect("valid");
        let what = format!("case {case} ({n} objects, {:?})", camera.effects());
        let new = camera.render(&scene, &pose, &options).expect("render");
        assert_same_bits(&new, &camera.render_previous(&scene, &pose, &options).expect("render"), &what);
        let color = ColorCamera::new(intr).expect("valid");
        let new = color.render(&scene, &pose, &options).expect("render");
        assert_same_bits(&new, &color.render_previous(&scene, &pose, &options).expect("render"), &what);
    }
    assert!(dark_floors > 20);
    let text = include_str!("../../../python/afford/data/standard_tabletop.json");
    let scene = afford_core::scene::scene_from_json(text).expect("the standard tabletop loads");
    let pose = look_at([0.0, 0.0, 1.4], [0.85, 0.0, 0.75], [0.0, 0.0, 1.0]).expect("valid");
    for seed in [0, 1] {
        let options = RenderOptions { seed, ..RenderOptions::default() };
        let kinect = KinectCamera::default();
        let new = kinect.render(&scene, &pose, &options).expect("render");
        assert!(new.valid.iter().filter(|&&ok| ok).count() > 200_000);
        assert_same_bits(&new, &kinect.render_previous(&scene, &pose, &options).expect("render"), "standard tabletop");
    }
}
