//! One 640 x 480 Kinect frame (every depth effect on) and one 1280 x 960 HD frame of a tabletop
//! scene, on one thread and on all cores (a frame's valid, object and dropout counts are printed
//! once, so a reader can see the scene is actually in view).
//!
//! `cargo bench -p afford-core --bench rgbd`

use std::hint::black_box;

use afford_core::rgbd::{look_at, CameraPose, ColorCamera, KinectCamera, RenderOptions};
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
    criterion::criterion_group!(benches, super::rgbd);
}
criterion_main!(group::benches);
