//! One 640 x 480 Kinect frame (every depth effect on) and one 1280 x 960 HD frame of a tabletop
//! scene, on one thread and on all cores.
//!
//! `cargo bench -p afford-core --bench rgbd`

use std::hint::black_box;

use afford_core::rgbd::{look_at, CameraPose, ColorCamera, KinectCamera, RenderOptions};
use afford_core::scene::{Scene, SceneObject, Shape};
use criterion::{criterion_main, Criterion};

/// A table-sized block with household-sized objects on the floor around and in front of it,
/// seen from a robot head 1.3 m up.
fn tabletop() -> (Scene, CameraPose) {
    let objects = vec![
        SceneObject::new(Shape::Box { size: [0.8, 1.2, 0.75] }, 1.6, 0.0, 0.0),
        SceneObject::new(Shape::Box { size: [0.2, 0.07, 0.3] }, 1.0, 0.3, 0.3),
        SceneObject::new(Shape::Cylinder { radius: 0.035, length: 0.12, lying: false }, 1.0, -0.1, 0.0),
        SceneObject::new(Shape::Cylinder { radius: 0.04, length: 0.1, lying: false }, 0.9, 0.1, 0.0),
        SceneObject::new(Shape::Sphere { radius: 0.04 }, 0.95, -0.3, 0.0),
        SceneObject::new(Shape::Cylinder { radius: 0.03, length: 0.2, lying: true }, 1.05, -0.45, 0.4),
        SceneObject::new(Shape::Box { size: [0.15, 0.15, 0.1] }, 0.85, 0.5, 0.2),
        SceneObject::new(Shape::Sphere { radius: 0.06 }, 0.8, -0.6, 0.0),
    ];
    let scene = Scene::new(objects).expect("the bench scene is valid");
    let pose = look_at([0.0, 0.0, 1.3], [1.2, 0.0, 0.3], [0.0, 0.0, 1.0]).expect("valid pose");
    (scene, pose)
}

fn bench(c: &mut Criterion) {
    let (scene, pose) = tabletop();
    let kinect = KinectCamera::default();
    let color = ColorCamera::default();
    let options = RenderOptions::default();
    for threads in [1, 0] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        let label = if threads == 1 { "1 thread" } else { "all cores" };
        pool.install(|| {
            c.bench_function(&format!("kinect 640x480 frame, {label}"), |b| {
                b.iter(|| black_box(kinect.render(&scene, &pose, &options).expect("render")))
            });
            c.bench_function(&format!("hd 1280x960 frame, {label}"), |b| {
                b.iter(|| black_box(color.render(&scene, &pose, &options).expect("render")))
            });
        });
    }
}

fn benches() {
    let mut c = Criterion::default().configure_from_args().sample_size(30);
    bench(&mut c);
}

criterion_main!(benches);
