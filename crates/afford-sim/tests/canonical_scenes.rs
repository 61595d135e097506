//! The calibration holds: physics alone decides what stops the robot (seed 000, section 3.2).

use afford_core::scene::{SceneObject, Shape};
use afford_sim::traversability::{TraversabilityWorld, ACTIONS};

fn forward(objects: Vec<SceneObject>) -> afford_sim::traversability::ActionOutcome {
    let world = TraversabilityWorld::new(objects).expect("valid scene");
    world.try_action("forward").expect("known action")
}

fn sphere(radius: f64, x: f64, y: f64) -> SceneObject {
    SceneObject::new(Shape::Sphere { radius }, x, y, 0.0)
}

fn boxed(size: [f64; 3], x: f64, y: f64, yaw: f64) -> SceneObject {
    SceneObject::new(Shape::Box { size }, x, y, yaw)
}

fn cylinder(radius: f64, length: f64, lying: bool, x: f64, y: f64, yaw: f64) -> SceneObject {
    SceneObject::new(Shape::Cylinder { radius, length, lying }, x, y, yaw)
}

#[test]
fn free_space_every_action_succeeds() {
    let world = TraversabilityWorld::new(vec![]).expect("empty world");
    for (outcome, action) in world.try_all_actions().iter().zip(&ACTIONS) {
        assert!(outcome.success, "{outcome:?}");
        assert!(outcome.contacts.is_empty());
        // Against the kinematics of the wheel-speed pair held for 2 s: a chord of 2 R sin(theta / 2)
        // (forward: v T), the heading change theta.
        let theta = action.heading_change_rad();
        let chord = if theta == 0.0 { 0.8 } else { 2.0 * action.turn_radius_m() * (0.5 * theta).sin().abs() };
        assert!((outcome.expected_displacement_m - chord).abs() < 0.03, "{outcome:?} vs chord {chord}");
        assert!((outcome.expected_heading_change_rad - theta).abs() < 0.05, "{outcome:?} vs {theta}");
        assert!((outcome.heading_change_rad - theta).abs() < 0.05, "{outcome:?}");
    }
    assert_eq!(ACTIONS[0].name, "forward");
}

#[test]
fn close_in_front_of_a_wall_the_sharpest_turns_still_turn_away() {
    // A wall 0.15 m ahead of the robot's front (the robot's front face is 0.225 m from its centre).
    let wall = boxed([0.2, 4.0, 0.5], 0.225 + 0.15 + 0.1, 0.0, 0.0);
    let world = TraversabilityWorld::new(vec![wall]).expect("valid scene");
    let outcomes = world.try_all_actions();
    let success: Vec<bool> = outcomes.iter().map(|o| o.success).collect();
    // Forward and the arcs drive into it; the 90-degree pivots about the inner wheels sweep the
    // outer front corner 0.40 m about the pivot, 0.175 m beyond the front face: they graze the
    // wall and still turn; the 60-degree turns about a point 0.25 m out reach farther ahead.
    assert_eq!(&success[..3], &[false, false, false], "{outcomes:?}");
    assert!(success[5] && success[6], "{outcomes:?}");
}

#[test]
fn flush_against_a_wall_no_action_succeeds() {
    // The dead end of issue 15: every turn about a point off the centre drives the outer front
    // corner forward, into the wall; forward and the arcs push it. Only a pivot about the centre
    // (not one of the seven) slides back as its corner pushes and turns away.
    let wall = boxed([0.2, 4.0, 0.5], 0.225 + 0.1, 0.0, 0.0);
    let world = TraversabilityWorld::new(vec![wall]).expect("valid scene");
    let outcomes = world.try_all_actions();
    assert!(outcomes.iter().all(|o| !o.success), "{outcomes:?}");
    let pivot = afford_sim::traversability::Action::from_wheel_speeds("pivot_90", -0.1296, 0.1296);
    let outcome = world.try_custom_action(&pivot);
    assert!(outcome.success && outcome.heading_change_rad > 0.8 * outcome.expected_heading_change_rad, "{outcome:?}");
    // It got there by being pushed back, not through the wall.
    let end = outcome.final_pose;
    assert!(end.x < -0.02, "{outcome:?}");
}

#[test]
fn a_sphere_rolls_away() {
    for radius in [0.08, 0.15, 0.25] {
        let outcome = forward(vec![sphere(radius, 0.5 + radius, 0.0)]);
        assert!(outcome.success, "sphere r={radius}: {outcome:?}");
        assert_eq!(outcome.contacts, vec![0], "sphere r={radius} must be touched");
    }
}

#[test]
fn a_box_stops_the_robot() {
    for size in [[0.3, 0.4, 0.3], [0.5, 0.5, 0.25], [0.3, 0.3, 0.5]] {
        let outcome = forward(vec![boxed(size, 0.45 + 0.5 * size[0], 0.0, 0.0)]);
        assert!(!outcome.success, "box {size:?}: {outcome:?}");
        assert_eq!(outcome.contacts, vec![0]);
    }
}

#[test]
fn an_upright_cylinder_stops_the_robot() {
    for (radius, length) in [(0.12, 0.4), (0.2, 0.6)] {
        let outcome = forward(vec![cylinder(radius, length, false, 0.45 + radius, 0.0, 0.0)]);
        assert!(!outcome.success, "upright cylinder r={radius}: {outcome:?}");
    }
}

#[test]
fn a_lying_cylinder_rolls_across_its_axis_and_blocks_end_on() {
    let across = forward(vec![cylinder(0.12, 0.6, true, 0.5, 0.0, std::f64::consts::FRAC_PI_2)]);
    assert!(across.success, "across: {across:?}");
    assert_eq!(across.contacts, vec![0]);
    let end_on = forward(vec![cylinder(0.12, 0.6, true, 0.65, 0.0, 0.0)]);
    assert!(!end_on.success, "end-on: {end_on:?}");
}

#[test]
fn a_gap_between_boxes_passes_only_the_robot_wide_enough() {
    let gap = |width: f64| {
        let size = [0.4, 0.4, 0.4];
        let y = 0.5 * width + 0.2;
        forward(vec![boxed(size, 0.8, y, 0.0), boxed(size, 0.8, -y, 0.0)])
    };
    let wide = gap(0.45);
    assert!(wide.success, "0.45 m gap: {wide:?}");
    let narrow = gap(0.25);
    assert!(!narrow.success, "0.25 m gap: {narrow:?}");
}

#[test]
fn try_action_leaves_the_world_unchanged() {
    let objects = vec![sphere(0.15, 0.7, 0.05), boxed([0.3, 0.3, 0.3], 1.0, -0.5, 0.3)];
    let world = TraversabilityWorld::new(objects).expect("valid");
    let before = bits(&world);
    let first = world.try_all_actions();
    assert_eq!(bits(&world), before, "trying actions must not move a body");
    assert_eq!(first, world.try_all_actions(), "trying actions must not change the world");
}

/// Every body's pose and velocities, as raw bits.
fn bits(world: &TraversabilityWorld) -> Vec<[u32; 13]> {
    world.body_states().iter().map(|b| b.to_bits()).collect()
}

/// A world mid-episode: the robot has pushed a sphere (still rolling) and is pressed against a
/// box it keeps driving into, so the narrow phase holds live contacts with warm-start impulses,
/// islands are awake and the broad phase has pairs. A clone that dropped any of that state (a
/// fresh narrow phase, island manager or broad phase) would step differently.
fn mid_episode() -> TraversabilityWorld {
    let objects = vec![
        sphere(0.1, 0.5, 0.2),
        boxed([0.4, 0.4, 0.4], 0.9, 0.0, 0.0),
        cylinder(0.12, 0.6, true, 0.9, 0.75, std::f64::consts::FRAC_PI_2),
        // Far from everything until the robot is put down facing it.
        boxed([0.4, 0.4, 0.4], 0.0, -1.5, 0.0),
    ];
    let mut world = TraversabilityWorld::new(objects).expect("valid scene");
    let pushed = world.step_action("forward").expect("known action");
    assert!(!pushed.success && pushed.contacts.contains(&1), "the box must stop the robot: {pushed:?}");
    let moving = world.body_states().iter().any(|b| b.linvel_m_s.iter().any(|v| v.abs() > 1e-3));
    assert!(moving, "something must still be moving when the world is cloned");
    world
}

#[test]
fn a_clone_of_a_stepped_world_steps_bit_for_bit_like_the_original() {
    let mut original = mid_episode();
    let mut clone = original.clone();
    assert_eq!(bits(&clone), bits(&original), "cloning copies every body");
    // On into the box, then put down facing the far box (a pair the broad phase has never
    // reported) and into it, then a turn against it.
    let far = afford_core::scanner::RobotPose::new(0.0, -0.9, -std::f64::consts::FRAC_PI_2);
    for (step, name) in ["forward", "place", "forward", "left_90"].into_iter().enumerate() {
        if name == "place" {
            original.place_robot(far).expect("free pose");
            clone.place_robot(far).expect("free pose");
        } else {
            let a = original.step_action(name).expect("known action");
            let b = clone.step_action(name).expect("known action");
            assert_eq!(a, b, "step {step}: {name}");
            assert_eq!(a.displacement_m.to_bits(), b.displacement_m.to_bits(), "step {step}: {name}");
            if step == 2 {
                assert!(!a.success && a.contacts == vec![3], "the far box must stop the robot: {a:?}");
            }
        }
        assert_eq!(bits(&clone), bits(&original), "every body after step {step}: {name}");
    }
}

#[test]
fn trying_an_action_mid_episode_is_executing_it_on_the_original() {
    let world = mid_episode();
    let tried = world.try_all_actions();
    for (i, action) in ACTIONS.iter().enumerate() {
        // A world built and stepped anew, not a clone: the original that `try` stands for.
        let mut original = mid_episode();
        let executed = original.step_action(action.name).expect("known action");
        assert_eq!(tried[i], executed, "{}", action.name);
        assert_eq!(tried[i].displacement_m.to_bits(), executed.displacement_m.to_bits(), "{}", action.name);
        let poses = |p: afford_core::scanner::RobotPose| [p.x.to_bits(), p.y.to_bits(), p.yaw.to_bits()];
        assert_eq!(poses(tried[i].final_pose), poses(executed.final_pose), "{}", action.name);
    }
}

#[test]
fn unknown_actions_and_overlaps_are_refused() {
    let world = TraversabilityWorld::new(vec![]).expect("empty");
    let err = world.try_action("backward").expect_err("unknown");
    assert!(err.to_string().contains("backward"));
    assert!(TraversabilityWorld::new(vec![sphere(0.2, 0.1, 0.0)]).is_err());
}

#[test]
fn outcomes_have_plausible_displacements() {
    let free = forward(vec![]);
    assert!((free.expected_displacement_m - 0.8).abs() < 0.05, "{free:?}");
    let blocked = forward(vec![boxed([0.4, 0.4, 0.4], 0.65, 0.0, 0.0)]);
    // The box's near face is 0.225 m ahead of the robot's front: it drives there and stalls.
    assert!((blocked.displacement_m - 0.225).abs() < 0.03, "blocked robot moved {blocked:?}");
}

#[test]
fn a_robot_placed_in_front_of_a_box_is_stopped_by_it_and_one_placed_clear_is_not() {
    use afford_core::scanner::RobotPose;
    // A box 2 m to the robot's left; the robot is put down facing it, then facing away.
    let mut world = TraversabilityWorld::new(vec![boxed([0.4, 0.4, 0.4], 0.0, 2.0, 0.0)]).expect("valid scene");
    let facing = RobotPose::new(0.0, 1.35, std::f64::consts::FRAC_PI_2);
    world.place_robot(facing).expect("free pose");
    let pose = world.robot_pose();
    assert!(
        (pose.x - facing.x).abs() < 1e-6 && (pose.y - facing.y).abs() < 1e-6 && (pose.yaw - facing.yaw).abs() < 1e-6
    );
    let blocked = world.try_action("forward").expect("known action");
    assert!(!blocked.success && blocked.contacts == vec![0], "{blocked:?}");
    world.place_robot(RobotPose::new(0.0, 1.35, -std::f64::consts::FRAC_PI_2)).expect("free pose");
    let clear = world.try_action("forward").expect("known action");
    assert!(clear.success && clear.contacts.is_empty(), "{clear:?}");
    // On the box, or nowhere: refused, and the robot stays where it was.
    assert!(world.place_robot(RobotPose::new(0.0, 1.9, 0.0)).is_err());
    assert!(world.place_robot(RobotPose::new(f64::NAN, 0.0, 0.0)).expect_err("a NaN x").to_string().contains('x'));
    assert!((world.robot_pose().yaw + std::f64::consts::FRAC_PI_2).abs() < 1e-6);
}
