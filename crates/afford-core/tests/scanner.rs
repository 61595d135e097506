//! Scanner behaviour beyond fast == reference: restricted scans, noise, batches, bad input.

mod common;

use afford_core::prelude::*;
use afford_core::scanner::{OBJECT_INDEX_GROUND, OBJECT_INDEX_UNSCANNED};

fn standard() -> (Scene, Scanner) {
    (common::standard_scene(), Scanner::new(ScannerConfig::default()).expect("default scanner"))
}

#[test]
fn a_cell_restricted_scan_equals_the_full_scan_on_its_cells_only() {
    let (scene, scanner) = standard();
    let full = scanner.scan(&scene, RobotPose::default(), &ScanOptions::default()).expect("scan");
    let cells = CellSelection::new(vec![(15, 15), (0, 0), (29, 29), (20, 3)]).expect("cells");
    for path in [ScanPath::Fast, ScanPath::Reference] {
        let options = ScanOptions { path, cells: Some(cells.clone()), ..ScanOptions::default() };
        let part = scanner.scan(&scene, RobotPose::default(), &options).expect("scan");
        let inside = |r: usize, c: usize| cells.cells().contains(&(r / 24, c / 24));
        for r in 0..720 {
            for c in 0..720 {
                let i = r * 720 + c;
                if inside(r, c) {
                    assert!(part.scanned[i]);
                    assert!((part.ranges[i] - full.ranges[i]).abs() <= 1e-4, "{path:?} ({r}, {c})");
                    assert_eq!(part.hit[i], full.hit[i]);
                } else {
                    assert!(!part.scanned[i] && part.ranges[i].is_nan() && !part.hit[i]);
                    assert_eq!(part.object_index[i], OBJECT_INDEX_UNSCANNED);
                }
            }
        }
    }
}

#[test]
fn noise_is_seeded_and_only_on_hits() {
    let (scene, scanner) = standard();
    let noisy = |seed| {
        let options = ScanOptions { noise_std_m: 0.01, noise_seed: seed, ..ScanOptions::default() };
        scanner.scan(&scene, RobotPose::default(), &options).expect("scan")
    };
    let clean = scanner.scan(&scene, RobotPose::default(), &ScanOptions::default()).expect("scan");
    let (a, b, c) = (noisy(1), noisy(1), noisy(2));
    assert_eq!(a, b);
    assert_ne!(a.ranges, c.ranges);
    for i in 0..clean.ranges.len() {
        if !clean.hit[i] {
            assert_eq!(a.ranges[i], clean.ranges[i]);
        }
    }
    let moved = a.ranges.iter().zip(&clean.ranges).filter(|(x, y)| x != y).count();
    assert!(moved > 400_000, "{moved}");
}

#[test]
fn a_batch_equals_single_scans_whatever_the_thread_count() {
    let (scene, scanner) = standard();
    let poses = [RobotPose::default(), RobotPose::new(0.2, 0.1, 0.3), RobotPose::new(-0.5, 0.0, -1.0)];
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let batch = scanner.scan_batch(&scene, &poses, &ScanOptions::default()).expect("batch");
    let single: Vec<_> = one
        .install(|| poses.iter().map(|&p| scanner.scan(&scene, p, &ScanOptions::default()).expect("scan")).collect());
    assert_eq!(batch, single);
}

#[test]
fn row_zero_is_the_top_and_column_zero_the_far_left() {
    let scene = Scene::new(vec![SceneObject::new(Shape::Box { size: [0.3, 0.3, 0.3] }, 0.8, 1.0, 0.0)]).expect("scene");
    let scanner = Scanner::new(ScannerConfig { width: 60, height: 60, ..ScannerConfig::default() }).expect("scanner");
    let image = scanner.scan(&scene, RobotPose::default(), &ScanOptions::default()).expect("scan");
    // The top row looks 10 deg up: no ground; the bottom row sees ground.
    assert!(image.object_index[..60].iter().all(|&i| i != OBJECT_INDEX_GROUND));
    assert!(image.object_index[59 * 60..].iter().all(|&i| i == OBJECT_INDEX_GROUND));
    // The box at +y (the robot's left) appears in the left half.
    let cols: Vec<usize> = (0..3600).filter(|&i| image.object_index[i] == 0).map(|i| i % 60).collect();
    assert!(!cols.is_empty() && cols.iter().all(|&c| c < 30), "{cols:?}");
}

#[test]
fn bad_configs_and_poses_are_refused_by_name() {
    let bad = [
        ScannerConfig { width: 0, ..ScannerConfig::default() },
        ScannerConfig { height: 100_000, ..ScannerConfig::default() },
        ScannerConfig { h_fov_rad: 7.0, ..ScannerConfig::default() },
        ScannerConfig { v_fov_rad: f64::NAN, ..ScannerConfig::default() },
        ScannerConfig { max_range_m: -1.0, ..ScannerConfig::default() },
    ];
    for (config, name) in bad.iter().zip(["width", "height", "h_fov_rad", "v_fov_rad", "max_range_m"]) {
        let err = Scanner::new(*config).expect_err("invalid");
        assert!(err.to_string().contains(name), "{err}");
    }
    let (scene, scanner) = standard();
    let err = scanner.scan(&scene, RobotPose::new(f64::NAN, 0.0, 0.0), &ScanOptions::default()).expect_err("nan");
    assert!(err.to_string().contains("robot_pose.x"));
    assert!(CellSelection::new(vec![(30, 0)]).is_err());
}

#[test]
fn scanning_into_a_reused_image_equals_a_fresh_scan() {
    let (scene, scanner) = standard();
    let cells =
        ScanOptions { cells: Some(CellSelection::new(vec![(15, 15)]).expect("cells")), ..ScanOptions::default() };
    let poses = [RobotPose::default(), RobotPose::new(0.3, 0.2, 0.5)];
    let mut reused = scanner.scan(&scene, poses[1], &ScanOptions::default()).expect("scan");
    // Full after full, restricted after full, full after restricted: stale pixels never leak.
    for (pose, options) in
        [(poses[0], ScanOptions::default()), (poses[1], cells.clone()), (poses[0], ScanOptions::default())]
    {
        scanner.scan_into(&scene, pose, &options, &mut reused).expect("scan");
        let fresh = scanner.scan(&scene, pose, &options).expect("scan");
        assert_eq!(reused.robot_pose, fresh.robot_pose);
        assert_eq!(reused.hit, fresh.hit);
        assert_eq!(reused.object_index, fresh.object_index);
        assert_eq!(reused.scanned, fresh.scanned);
        assert!(reused.ranges.iter().zip(&fresh.ranges).all(|(a, b)| a.to_bits() == b.to_bits()));
    }
    // A bad pose leaves the image as it was.
    let before = reused.clone();
    assert!(scanner.scan_into(&scene, RobotPose::new(f64::NAN, 0.0, 0.0), &cells, &mut reused).is_err());
    assert_eq!(reused.object_index, before.object_index);
}

#[test]
fn a_scan_into_a_recycled_image_equals_a_scan_into_a_fresh_one() {
    let (scene, scanner) = standard();
    let fresh_scanner = Scanner::new(*scanner.config()).expect("config");
    let cells = ScanOptions { cells: Some(CellSelection::new(vec![(3, 7)]).expect("cells")), ..ScanOptions::default() };
    let noisy = ScanOptions { noise_std_m: 0.01, noise_seed: 5, ..ScanOptions::default() };
    let poses = [RobotPose::new(0.3, 0.2, 0.5), RobotPose::default(), RobotPose::new(-0.4, 0.1, -1.0)];
    let mut previous = scanner.scan(&scene, poses[0], &noisy).expect("scan");
    for (pose, options) in [(poses[1], ScanOptions::default()), (poses[2], cells), (poses[0], noisy)] {
        scanner.pool().recycle(previous);
        assert_eq!(scanner.pool().len(), 1);
        let pooled = scanner.scan(&scene, pose, &options).expect("scan");
        assert!(scanner.pool().is_empty(), "the scan took the spare image");
        // Nothing is ever recycled into this one: every scan starts from fresh buffers.
        let fresh = fresh_scanner.scan(&scene, pose, &options).expect("scan");
        assert_eq!((pooled.robot_pose, &pooled.hit, &pooled.scanned), (fresh.robot_pose, &fresh.hit, &fresh.scanned));
        assert_eq!(pooled.object_index, fresh.object_index);
        assert!(pooled.ranges.iter().zip(&fresh.ranges).all(|(a, b)| a.to_bits() == b.to_bits()));
        previous = pooled;
    }
    for _ in 0..5 {
        scanner.pool().recycle(previous.clone());
    }
    assert_eq!(scanner.pool().len(), afford_core::scanner::MAX_SPARE_IMAGES, "the pool is bounded");
}
