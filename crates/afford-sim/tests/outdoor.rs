//! The outdoor world of seed 003: terrain following, grass, obstacles, sensing, determinism,
//! scenario reachability and input validation.

use afford_core::prelude::RobotPose;
use afford_core::terrain::{Obstacle, ObstacleKind, SurfaceClass, Terrain};
use afford_sim::outdoor::calibration::ROBOT_SIZE_M;
use afford_sim::outdoor::{free_path, free_path_exists, OutdoorWorld, Scenario, StepReport};

const HALF_LENGTH_M: f64 = 0.5 * ROBOT_SIZE_M[0];

/// A flat 16 m x 6 m terrain (x in [-2, 14], y in [-3, 3]) with `surface(x)` per cell and
/// `obstacles`.
fn flat(surface: impl Fn(f64) -> SurfaceClass, obstacles: Vec<Obstacle>) -> Scenario {
    let cell = 0.1;
    let (nx, ny) = (161, 61);
    let origin = [-2.0, -3.0];
    let mut cells = Vec::with_capacity((nx - 1) * (ny - 1));
    for _ in 0..ny - 1 {
        for ix in 0..nx - 1 {
            cells.push(surface(origin[0] + (ix as f64 + 0.5) * cell));
        }
    }
    let terrain = Terrain {
        origin_m: origin,
        cell_m: cell,
        nx,
        ny,
        heights_m: vec![0.0; nx * ny],
        surface: cells,
        obstacles,
        texture_seed: 0,
    };
    Scenario { name: "test", seed: 1, terrain, start: RobotPose::new(0.0, 0.0, 0.0), goal_xy_m: [10.0, 0.0] }
}

/// Drives at `v` for `seconds` in 0.5 s calls; returns the reports.
fn drive(world: &mut OutdoorWorld, v: f64, seconds: f64) -> Vec<StepReport> {
    (0..(seconds / 0.5).round() as usize).map(|_| world.step(v, 0.0, 0.5).expect("valid")).collect()
}

#[test]
fn bare_relief_reaches_the_speed_and_follows_the_ground() {
    let scenario = Scenario::generate("tall_grass", 4).expect("valid");
    let terrain = scenario.terrain.clone();
    let mut world = OutdoorWorld::new(scenario).expect("valid");
    let _settle = world.step(0.0, 0.0, 0.5).expect("valid");
    let reports = drive(&mut world, 0.8, 7.0);
    let mut worst_gap: f64 = 0.0;
    for r in &reports {
        let gap = r.pose.z_m - 0.5 * ROBOT_SIZE_M[2] - terrain.surface_height_at(r.pose.x_m, r.pose.y_m);
        worst_gap = worst_gap.max(gap.abs());
    }
    let last = reports.last().expect("some reports");
    let speed = last.true_progress_m / 0.5;
    println!("speed {speed:.3} m/s, worst height gap {worst_gap:.4} m, pose {:?}", last.pose);
    assert!((speed - 0.8).abs() < 0.06, "speed {speed}");
    assert!(worst_gap < 0.03, "body centre {worst_gap} m off the ground height");
    assert!(last.pose.y_m.abs() < 0.2 && last.pose.yaw_rad.abs() < 0.05, "{:?}", last.pose);
    assert!(!reports.iter().any(|r| r.bumper));
    assert!(last.drive_saturation == 0.0);
}

#[test]
fn tall_grass_slows_but_lets_the_robot_through() {
    let grass = |x: f64| if (3.0..6.0).contains(&x) { SurfaceClass::TallGrass } else { SurfaceClass::Ground };
    let mut world = OutdoorWorld::new(flat(grass, vec![])).expect("valid");
    let mut inside = vec![];
    let mut free = vec![];
    for _ in 0..40 {
        let r = world.step(0.5, 0.0, 0.5).expect("valid");
        let x = r.pose.x_m;
        if x - HALF_LENGTH_M > 3.3 && x + HALF_LENGTH_M < 6.0 {
            inside.push(r.true_progress_m / 0.5);
        } else if x + HALF_LENGTH_M < 2.8 && x > 0.5 {
            free.push(r.true_progress_m / 0.5);
        }
        assert!(r.drive_saturation < 0.5, "tall grass should not saturate the drive: {r:?}");
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (v_in, v_free) = (mean(&inside), mean(&free));
    let loss = 1.0 - v_in / v_free;
    println!("free {v_free:.3} m/s, in tall grass {v_in:.3} m/s, loss {:.1} %", 100.0 * loss);
    assert!((0.1..0.3).contains(&loss), "speed loss {loss}");
    assert!(world.pose().x_m - HALF_LENGTH_M > 6.0, "did not get through: {:?}", world.pose());
}

#[test]
fn dense_grass_stalls_the_robot_with_wheels_turning() {
    let grass = |x: f64| if x >= 3.0 { SurfaceClass::DenseGrass } else { SurfaceClass::Ground };
    for v in [0.3, 0.5, 1.0, 1.5] {
        let mut world = OutdoorWorld::new(flat(grass, vec![])).expect("valid");
        let reports = drive(&mut world, v, 14.0);
        let last = reports.last().expect("some reports");
        let penetration = last.pose.x_m + HALF_LENGTH_M - 3.0;
        println!("{v} m/s: front {penetration:.3} m into dense grass; last call {last:?}");
        assert!(penetration > 0.0 && penetration < 0.5, "{v} m/s: penetration {penetration}");
        assert!(last.wheel_odometry_m > 0.1 && last.true_progress_m.abs() < 0.01 * last.wheel_odometry_m, "{last:?}");
        assert!(last.drive_saturation > 0.95 && !last.bumper, "{last:?}");
        // Backing out meets only the viscous drag.
        let back = drive(&mut world, -0.5, 3.0);
        assert!(world.pose().x_m + HALF_LENGTH_M < 3.0, "could not back out: {:?}", back.last());
    }
}

fn obstacle_stops_the_robot(obstacle: Obstacle, face_x: f64) {
    let mut world = OutdoorWorld::new(flat(|_| SurfaceClass::Ground, vec![obstacle])).expect("valid");
    let reports = drive(&mut world, 0.6, 10.0);
    let last = reports.last().expect("some reports");
    let front = last.pose.x_m + HALF_LENGTH_M;
    println!("{:?}: front at {front:.3} (face {face_x}); last call {last:?}", obstacle.kind);
    assert!(reports.iter().any(|r| r.bumper) && last.bumper, "bumper never pressed");
    assert!(front < face_x + 0.03 && front > face_x - 0.1, "front {front}");
    assert!(last.true_progress_m.abs() < 0.01 && last.drive_saturation > 0.95, "{last:?}");
    assert!((last.pose.z_m - 0.5 * ROBOT_SIZE_M[2]).abs() < 0.03, "climbed: {:?}", last.pose);
    assert!(last.pose.pitch_rad.abs() < 0.05, "pitched: {:?}", last.pose);
    // Before the contact, no bumper.
    assert!(!reports[0].bumper);
}

#[test]
fn a_log_stops_the_robot_by_contact() {
    let log = Obstacle {
        kind: ObstacleKind::Log,
        x_m: 3.0,
        y_m: 0.0,
        yaw_rad: std::f64::consts::FRAC_PI_2,
        radius_m: 0.15,
        length_m: 2.5,
    };
    obstacle_stops_the_robot(log, 2.85);
}

#[test]
fn a_tree_stops_the_robot_by_contact() {
    let tree = Obstacle { kind: ObstacleKind::Tree, x_m: 3.0, y_m: 0.12, yaw_rad: 0.0, radius_m: 0.1, length_m: 3.0 };
    obstacle_stops_the_robot(tree, 2.9);
}

fn run(name: &str, seed: u64) -> Vec<String> {
    let mut world = OutdoorWorld::from_name(name, seed).expect("valid");
    let mut out = vec![];
    for (v, w, d) in [(0.8, 0.0, 3.0), (0.6, 0.4, 2.0), (1.0, -0.3, 4.0), (-0.4, 0.0, 1.0)] {
        out.push(format!("{:?}", world.step(v, w, d).expect("valid")));
    }
    out
}

#[test]
fn repeats_are_bit_identical() {
    for name in ["tall_grass", "obstacles"] {
        let a = run(name, 5);
        assert_eq!(a, run(name, 5));
        assert_ne!(a, run(name, 6));
    }
    // reset() repeats a fresh world.
    let mut world = OutdoorWorld::from_name("obstacles", 2).expect("valid");
    let first = world.step(0.7, 0.2, 2.0).expect("valid");
    world.reset();
    assert_eq!(world.sim_time_s(), 0.0);
    assert_eq!(format!("{first:?}"), format!("{:?}", world.step(0.7, 0.2, 2.0).expect("valid")));
}

#[test]
fn scenarios_are_reachable() {
    let half = 0.5 * ROBOT_SIZE_M[1];
    for seed in 0..10 {
        let s = Scenario::generate("tall_grass", seed).expect("valid");
        let (t, from, goal) = (&s.terrain, [s.start.x, s.start.y], s.goal_xy_m);
        assert!(free_path_exists(t, from, goal, half, |c| c != SurfaceClass::DenseGrass), "seed {seed}");
        assert!(!free_path_exists(t, from, goal, 0.0, |c| c == SurfaceClass::Ground), "seed {seed}: grass-free path");
        assert_eq!(t.surface_at(s.start.x, s.start.y), SurfaceClass::Ground);
        let dense = t.surface.iter().filter(|&&c| c == SurfaceClass::DenseGrass).count();
        assert!(dense > 100, "seed {seed}: {dense} dense cells");
        assert!(t.obstacles.is_empty());
        // The dense patch touches the straight line from start to goal.
        let on_line = (0..=200).any(|i| {
            let f = f64::from(i) / 200.0;
            t.surface_at(from[0] + f * (goal[0] - from[0]), from[1] + f * (goal[1] - from[1]))
                == SurfaceClass::DenseGrass
        });
        assert!(on_line, "seed {seed}: dense patch off the line");

        let s = Scenario::generate("obstacles", seed).expect("valid");
        let (t, from, goal) = (&s.terrain, [s.start.x, s.start.y], s.goal_xy_m);
        assert!(free_path_exists(t, from, goal, half, |c| c == SurfaceClass::Ground), "seed {seed}");
        assert!(t.surface.iter().all(|&c| c == SurfaceClass::Ground));
        let logs = t.obstacles.iter().filter(|o| o.kind == ObstacleKind::Log).count();
        let trees = t.obstacles.len() - logs;
        assert!(logs >= 2 && trees >= 3, "seed {seed}: {logs} logs, {trees} trees");
        // Something lies across the straight line: a straight corridor is blocked.
        let straight = (0..=200).all(|i| {
            let f = f64::from(i) / 200.0;
            let (x, y) = (from[0] + f * (goal[0] - from[0]), from[1] + f * (goal[1] - from[1]));
            t.obstacles.iter().all(|o| afford_sim::outdoor::scenario::footprint_distance_m(o, x, y) > half)
        });
        assert!(!straight, "seed {seed}: the straight line is free");
    }
}

#[test]
fn bad_input_names_the_parameter() {
    let mut world = OutdoorWorld::from_name("tall_grass", 0).expect("valid");
    let e = world.step(f64::NAN, 0.0, 1.0).expect_err("refused").to_string();
    assert!(e.contains("v_m_s"), "{e}");
    let e = world.step(0.5, f64::INFINITY, 1.0).expect_err("refused").to_string();
    assert!(e.contains("omega_rad_s"), "{e}");
    let e = world.step(0.5, 0.0, -1.0).expect_err("refused").to_string();
    assert!(e.contains("duration_s"), "{e}");
    assert_eq!(world.sim_time_s(), 0.0, "a refused step leaves the world unchanged");
    let e = OutdoorWorld::from_name("swamp", 0).err().expect("refused").to_string();
    assert!(e.contains("scenario") && e.contains("swamp"), "{e}");
}

/// Drives along `path` (pure pursuit on the true pose, 0.8 m look-ahead) for at most
/// `max_s`; returns (reached the goal, any bumper, calls with the drive mostly saturated).
fn follow(world: &mut OutdoorWorld, path: &[[f64; 2]], max_s: f64) -> (bool, bool, usize) {
    let goal = world.scenario().goal_xy_m;
    let (mut i, mut bumped, mut saturated) = (0, false, 0);
    for _ in 0..(max_s / 0.25) as usize {
        let p = world.pose();
        if (goal[0] - p.x_m).hypot(goal[1] - p.y_m) < 0.4 {
            return (true, bumped, saturated);
        }
        while i + 1 < path.len() && (path[i][0] - p.x_m).hypot(path[i][1] - p.y_m) < 0.8 {
            i += 1;
        }
        let bearing = (path[i][1] - p.y_m).atan2(path[i][0] - p.x_m) - p.yaw_rad;
        let error = bearing.sin().atan2(bearing.cos());
        let r = world.step(0.8 * error.cos().max(0.2), (2.5 * error).clamp(-1.5, 1.5), 0.25).expect("valid");
        bumped |= r.bumper;
        saturated += usize::from(r.drive_saturation > 0.5);
    }
    (false, bumped, saturated)
}

#[test]
fn planned_free_paths_are_drivable() {
    // The flood fill's path (dense grass and obstacles inflated by 0.5 m) is one the physics
    // lets the robot drive: through tall grass in one scenario, between logs and trees in the
    // other, without a bump or a stall (the one saturated call is the start from rest).
    for name in ["tall_grass", "obstacles"] {
        for seed in 0..3 {
            let scenario = Scenario::generate(name, seed).expect("valid");
            let (from, goal) = ([scenario.start.x, scenario.start.y], scenario.goal_xy_m);
            let path =
                free_path(&scenario.terrain, from, goal, 0.5, |c| c != SurfaceClass::DenseGrass).expect("a path");
            let mut world = OutdoorWorld::new(scenario).expect("valid");
            let (reached, bumped, saturated) = follow(&mut world, &path, 60.0);
            println!(
                "{name} {seed}: reached {reached} at {:.1} s, bumped {bumped}, saturated {saturated}",
                world.sim_time_s()
            );
            assert!(reached && !bumped && saturated <= 1, "{name} {seed}: {:?}", world.pose());
        }
    }
}

#[test]
fn driving_straight_at_the_goal_fails() {
    // What the paper's scenarios are for: the straight line meets dense grass (a stall, no
    // bump) or a log or trunk (a bump).
    for name in ["tall_grass", "obstacles"] {
        for seed in 0..3 {
            let scenario = Scenario::generate(name, seed).expect("valid");
            let goal = scenario.goal_xy_m;
            let mut world = OutdoorWorld::new(scenario).expect("valid");
            let (start, end) = ([0.0, 0.0], goal);
            let (reached, bumped, saturated) = follow(&mut world, &[start, end], 40.0);
            println!(
                "{name} {seed}: reached {reached}, bumped {bumped}, saturated calls {saturated}, {:?}",
                world.pose()
            );
            assert!(!reached && saturated > 10, "{name} {seed}");
            assert_eq!(bumped, name == "obstacles", "{name} {seed}");
        }
    }
}

#[test]
fn logs_are_never_climbed() {
    // The thinnest scenario log hit at the top speed, and a thick one hit obliquely: the flat
    // front face meets the log where its surface is vertical, so nothing lifts the body. An
    // oblique log deflects the robot along it (the contact is frictionless), never over it.
    for (radius_m, yaw_rad, v) in [(0.12, std::f64::consts::FRAC_PI_2, 2.0), (0.2, 2.2, 1.0), (0.15, 1.0, 1.0)] {
        let log = Obstacle { kind: ObstacleKind::Log, x_m: 3.0, y_m: 0.0, yaw_rad, radius_m, length_m: 2.5 };
        let mut world = OutdoorWorld::new(flat(|_| SurfaceClass::Ground, vec![log])).expect("valid");
        let reports = drive(&mut world, v, 6.0);
        let highest = reports.iter().map(|r| r.pose.z_m).fold(f64::MIN, f64::max);
        let steepest = reports.iter().map(|r| r.pose.pitch_rad.abs()).fold(0.0, f64::max);
        let p = world.pose();
        println!("r {radius_m} yaw {yaw_rad} v {v}: highest z {highest:.3}, steepest pitch {steepest:.3}, end {p:?}");
        assert!(reports.iter().any(|r| r.bumper), "no bump");
        assert!(highest < 0.5 * ROBOT_SIZE_M[2] + 0.03 && steepest < 0.1, "climbing");
        assert!(on_start_side(&log, &p), "got past the log: {p:?}");
    }
}

/// Whether the robot's centre is on the same side of the log's axis line as the start (0, 0).
fn on_start_side(log: &Obstacle, p: &afford_sim::outdoor::Pose6) -> bool {
    let (nx, ny) = (-log.yaw_rad.sin(), log.yaw_rad.cos());
    let side = (p.x_m - log.x_m) * nx + (p.y_m - log.y_m) * ny;
    let start = (0.0 - log.x_m) * nx + (0.0 - log.y_m) * ny;
    side * start > 0.0
}
