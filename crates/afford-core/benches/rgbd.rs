//! One 640 x 480 Kinect frame (every depth effect on) and one 1280 x 960 HD frame of a tabletop
//! scene, on one thread and on all cores (a frame's valid, object and dropout counts are printed
//! once, so a reader can see the scene is actually in view).
//!
//! `cargo bench -p afford-core --bench rgbd`

use std::hint::black_box;

use afford_core::rgbd::{look_at, CameraPose, ColorCamera, KinectCamera, KinectEffects, RenderOptions, RgbdFrame};
use afford_core::scene::{Appearance, Scene, SceneObject, Shape, Texture};
use criterion::{criterion_main, Criterion};

/// Seed 002's setting: a 1.2 x 0.8 m table (a 3 cm top on four legs) with seven household
/// objects on it (a cereal box, a can with a label band, a mug, a bowl, an apple, a ball, a
/// striped box), seen by a robot head 1.3 m up, 0.9 m from the table's edge.
fn tabletop() -> (Scene, CameraPose) {
    let wood =
        Appearance { color: [0.55, 0.38, 0.22], texture: Texture::Noise { scale_m: 0.05, amplitude: 0.2 }, seed: 1 };
    let top_z = 0.72;
    let mut objects = vec![SceneObject::new(Shape::Box { size: [0.8, 1.2, 0.03] }, 1.3, 0.0, 0.0)
        .at_height(top_z)
        .with_appearance(wood)];
    for (dx, dy) in [(-0.35, -0.55), (-0.35, 0.55), (0.35, -0.55), (0.35, 0.55)] {
        objects
            .push(SceneObject::new(Shape::Box { size: [0.05, 0.05, top_z] }, 1.3 + dx, dy, 0.0).with_appearance(wood));
    }
    let on_table = top_z + 0.03;
    let uniform = |color| Appearance { color, texture: Texture::Uniform, seed: 0 };
    let band = Appearance {
        color: [0.8, 0.1, 0.1],
        texture: Texture::LabelBand { z_min_m: -0.03, z_max_m: 0.03, color: [0.95, 0.95, 0.9] },
        seed: 0,
    };
    let stripes = Appearance {
        color: [0.2, 0.3, 0.8],
        texture: Texture::Stripes { period_m: 0.04, color: [0.9, 0.8, 0.2], axis: Default::default() },
        seed: 3,
    };
    let items = [
        (Shape::Box { size: [0.07, 0.2, 0.3] }, 1.15, 0.35, 0.3, uniform([0.9, 0.7, 0.1])),
        (Shape::Cylinder { radius: 0.033, length: 0.12, lying: false }, 1.05, 0.1, 0.0, band),
        (
            Shape::HollowCylinder { outer_radius: 0.04, height: 0.1, wall_thickness: 0.005, bottom_thickness: 0.01 },
            1.1,
            -0.1,
            0.0,
            uniform([0.9, 0.9, 0.85]),
        ),
        (
            Shape::HollowCylinder { outer_radius: 0.08, height: 0.06, wall_thickness: 0.006, bottom_thickness: 0.01 },
            1.35,
            -0.3,
            0.0,
            uniform([0.2, 0.6, 0.3]),
        ),
        (Shape::Ellipsoid { semi_axes: [0.04, 0.04, 0.037] }, 1.0, -0.35, 0.0, uniform([0.7, 0.1, 0.1])),
        (Shape::Sphere { radius: 0.05 }, 1.45, 0.1, 0.0, uniform([0.1, 0.3, 0.8])),
        (Shape::Box { size: [0.12, 0.12, 0.08] }, 1.5, 0.35, 0.5, stripes),
    ];
    for (shape, x, y, yaw, appearance) in items {
        objects.push(SceneObject::new(shape, x, y, yaw).at_height(on_table).with_appearance(appearance));
    }
    let scene = Scene::new(objects).expect("the bench scene is valid");
    let pose = look_at([0.0, 0.0, 1.3], [1.2, 0.0, 0.75], [0.0, 0.0, 1.0]).expect("valid pose");
    (scene, pose)
}

/// The standard tabletop (`Scene.standard_tabletop()`, the checked-in scene file) from
/// `afford.scene.STANDARD_TABLETOP_KINECT`'s pose: what `afford bench perception`'s "frame" times.
fn standard_tabletop() -> (Scene, CameraPose) {
    let text = include_str!("../../../python/afford/data/standard_tabletop.json");
    let scene = afford_core::scene::scene_from_json(text).expect("the standard tabletop loads");
    let pose = look_at([0.0, 0.0, 1.4], [0.85, 0.0, 0.75], [0.0, 0.0, 1.0]).expect("valid pose");
    (scene, pose)
}

/// The issue-11 "frame" case: one 640 x 480 Kinect frame (default effects) of the standard
/// tabletop on one thread (the target: <= 3 ms), and the HD frame of the same view.
fn standard(c: &mut Criterion) {
    let (scene, pose) = standard_tabletop();
    let kinect = KinectCamera::default();
    let color = ColorCamera::default();
    let options = RenderOptions::default();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("thread pool");
    // CPU time per frame as well as criterion's wall time: on a machine shared with other work
    // the wall time counts the waits for a core.
    let exact = KinectCamera::new(*kinect.intrinsics(), KinectEffects::off()).expect("valid camera");
    let renders: [(&str, &(dyn Fn() -> RgbdFrame + Sync)); 4] = [
        ("kinect", &|| kinect.render(&scene, &pose, &options).expect("render")),
        // The renderer before its effects pass worked in place and quantised by look-up.
        ("kinect, previous", &|| kinect.render_previous(&scene, &pose, &options).expect("render")),
        ("kinect, effects off", &|| exact.render(&scene, &pose, &options).expect("render")),
        ("hd", &|| color.render(&scene, &pose, &options).expect("render")),
    ];
    for (what, render) in renders {
        let frames = 20;
        let (cpu_ns, wall) = pool.install(|| {
            let (cpu0, wall0) = (thread_cpu_ns(), std::time::Instant::now());
            for _ in 0..frames {
                black_box(render());
            }
            (thread_cpu_ns().zip(cpu0).map(|(b, a)| b - a), wall0.elapsed())
        });
        let n = if what == "hd" { 1280.0 * 960.0 } else { 640.0 * 480.0 };
        match cpu_ns {
            Some(ns) => eprintln!(
                "standard tabletop, {what}: {:.2} ms CPU per frame ({:.1} ns per pixel), {:.2} ms wall",
                ns as f64 / frames as f64 / 1e6,
                ns as f64 / frames as f64 / n,
                wall.as_secs_f64() * 1e3 / frames as f64
            ),
            None => eprintln!("standard tabletop, {what}: {:.2} ms wall", wall.as_secs_f64() * 1e3 / frames as f64),
        }
    }
    let mut group = c.benchmark_group("rgbd_standard");
    group.sample_size(30);
    group.bench_function("kinect_640x480_1_threads", |b| {
        pool.install(|| b.iter(|| kinect.render(black_box(&scene), black_box(&pose), &options).expect("render")))
    });
    group.bench_function("kinect_previous_640x480_1_threads", |b| {
        pool.install(|| {
            b.iter(|| kinect.render_previous(black_box(&scene), black_box(&pose), &options).expect("render"))
        })
    });
    // The stages apart: casting and shading alone (no effects), and the HD camera.
    group.bench_function("kinect_effects_off_640x480_1_threads", |b| {
        pool.install(|| b.iter(|| exact.render(black_box(&scene), black_box(&pose), &options).expect("render")))
    });
    group.bench_function("hd_1280x960_1_threads", |b| {
        pool.install(|| b.iter(|| color.render(black_box(&scene), black_box(&pose), &options).expect("render")))
    });
    group.finish();
}

/// This thread's CPU time (ns) from Linux's `/proc/thread-self/schedstat`; `None` elsewhere.
fn thread_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
}

fn rgbd(c: &mut Criterion) {
    let (scene, pose) = tabletop();
    let kinect = KinectCamera::default();
    let color = ColorCamera::default();
    let options = RenderOptions::default();
    let frame = kinect.render(&scene, &pose, &options).expect("render");
    let objects = frame.object_index.iter().filter(|&&i| i >= 5).count();
    let valid = frame.valid.iter().filter(|&&v| v).count();
    eprintln!("tabletop frame: {objects} pixels on the 7 objects, {valid} of {} valid", frame.valid.len());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("rgbd_tabletop");
    group.sample_size(30);
    for threads in [1, cores] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
        group.bench_function(format!("kinect_640x480_{threads}_threads"), |b| {
            pool.install(|| b.iter(|| kinect.render(black_box(&scene), black_box(&pose), &options).expect("render")))
        });
        group.bench_function(format!("hd_1280x960_{threads}_threads"), |b| {
            pool.install(|| b.iter(|| color.render(black_box(&scene), black_box(&pose), &options).expect("render")))
        });
    }
    group.finish();
}

mod group {
    // Inside a private module the generated `benches` function needs no documentation.
    criterion::criterion_group!(benches, super::standard, super::rgbd);
}
criterion_main!(group::benches);
