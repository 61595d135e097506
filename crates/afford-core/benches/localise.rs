//! Seed 002's localisation of the standard tabletop frame (issue 11: frame to boxes <= 30 ms on
//! all cores), the native call `afford.tabletop.localise` makes: stage by stage in CPU time on
//! one thread (printed by the setup; the machine is shared, so CPU time is the work itself),
//! then whole on 1 and 2 threads, the points-based call (as before: the frame's points made
//! first) beside the depth-image one. `cargo bench -p afford-core --bench localise`

use std::hint::black_box;

use afford_core::cloud::euclidean::euclidean_clusters;
use afford_core::cloud::localise::{localise_depth, localise_frame, LocaliseConfig};
use afford_core::cloud::ransac::{off_plane_rows, segment_planes, PlaneConfig};
use afford_core::cloud::voxel::{voxel_downsample, voxel_downsample_reference};
use afford_core::rgbd::{look_at, KinectCamera, RenderOptions};
use criterion::{criterion_main, Criterion};

fn thread_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat").ok()?.split_whitespace().next()?.parse().ok()
}

/// Seed 002's localisation of the standard tabletop frame (issue 11: <= 30 ms on all cores):
/// the native call `afford.tabletop.localise` makes, stage by stage in CPU time on one thread
/// (printed by the setup), then whole on 1 and 2 threads.
fn bench_localise(c: &mut Criterion) {
    let text = include_str!("../../../python/afford/data/standard_tabletop.json");
    let scene = afford_core::scene::scene_from_json(text).expect("the standard tabletop loads");
    let pose = look_at([0.0, 0.0, 1.4], [0.85, 0.0, 0.75], [0.0, 0.0, 1.0]).expect("valid pose");
    let frame = KinectCamera::default().render(&scene, &pose, &RenderOptions::default()).expect("render");
    let k = frame.intrinsics;
    let intrinsics = [k.fx, k.fy, k.cx, k.cy];
    let config = LocaliseConfig {
        max_depth_m: 1.5,
        planes: PlaneConfig::default(),
        voxel_m: 0.005,
        tolerance_m: 0.05,
        min_size: 100,
        max_size: 20_000,
    };
    let points = frame.points_camera();
    let near: Vec<[f64; 3]> =
        points.iter().filter(|p| f64::from(p[2]) <= config.max_depth_m).map(|p| p.map(f64::from)).collect();
    let planes = segment_planes(&near, &config.planes).expect("valid");
    let inliers: Vec<&[usize]> = planes.iter().map(|p| p.inliers.as_slice()).collect();
    let rest: Vec<[f64; 3]> = off_plane_rows(&near, &inliers).expect("valid").into_iter().map(|r| near[r]).collect();
    let voxels = voxel_downsample(&rest, config.voxel_m).expect("valid").centroids;
    eprintln!(
        "localise: {} pixels, {} within 1.5 m, {} planes ({:?} inliers), {} off-plane, {} voxels",
        points.len(),
        near.len(),
        planes.len(),
        planes.iter().map(|p| p.inliers.len()).collect::<Vec<_>>(),
        rest.len(),
        voxels.len()
    );
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("thread pool");
    let stages: [(&str, &(dyn Fn() -> usize + Sync)); 10] = [
        ("points_camera", &|| frame.points_camera().len()),
        ("pass-through", &|| {
            points
                .iter()
                .filter(|p| f64::from(p[2]) <= config.max_depth_m)
                .map(|p| p.map(f64::from))
                .collect::<Vec<_>>()
                .len()
        }),
        ("segment_planes", &|| segment_planes(&near, &config.planes).expect("valid").len()),
        ("off-plane gather", &|| off_plane_rows(&near, &inliers).expect("valid").len()),
        ("voxel grid", &|| voxel_downsample(&rest, config.voxel_m).expect("valid").centroids.len()),
        ("voxel grid reference", &|| voxel_downsample_reference(&rest, config.voxel_m).expect("valid").centroids.len()),
        ("clusters", &|| euclidean_clusters(&voxels, 0.05, 100, 20_000).expect("valid").len()),
        ("localise_frame (points given)", &|| localise_frame(&points, &config, intrinsics).expect("valid").len()),
        ("points_camera + localise_frame (before)", &|| {
            localise_frame(&frame.points_camera(), &config, intrinsics).expect("valid").len()
        }),
        ("localise_depth (after)", &|| localise_depth(&frame.depth_m, &k, &config).expect("valid").len()),
    ];
    for (what, run) in stages {
        let reps = 10;
        let (cpu_ns, wall) = one.install(|| {
            let (cpu0, wall0) = (thread_cpu_ns(), std::time::Instant::now());
            (0..reps).for_each(|_| {
                black_box(run());
            });
            (thread_cpu_ns().zip(cpu0).map(|(b, a)| b - a), wall0.elapsed())
        });
        eprintln!(
            "localise stage {what}, 1 thread: {:.2} ms CPU, {:.2} ms wall",
            cpu_ns.map_or(f64::NAN, |ns| ns as f64 / f64::from(reps) / 1e6),
            wall.as_secs_f64() * 1e3 / f64::from(reps)
        );
    }
    let mut group = c.benchmark_group("cloud/standard_tabletop_localise");
    group.sample_size(10);
    for n in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("thread pool");
        group.bench_function(format!("points_camera_and_localise_frame_{n}_threads"), |b| {
            b.iter(|| {
                pool.install(|| localise_frame(&black_box(&frame).points_camera(), &config, intrinsics)).expect("valid")
            })
        });
        group.bench_function(format!("localise_depth_{n}_threads"), |b| {
            b.iter(|| pool.install(|| localise_depth(&black_box(&frame).depth_m, &k, &config)).expect("valid"))
        });
    }
    group.finish();
}

mod group {
    // Inside a private module the generated `benches` function needs no documentation.
    criterion::criterion_group!(benches, super::bench_localise);
}
criterion_main!(group::benches);
