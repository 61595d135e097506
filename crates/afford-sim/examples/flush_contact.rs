//! What each action does in front of a wall: the robot facing a heavy wall at a gap (m) and an
//! angle (degrees, the wall's normal against the robot's heading), as a forward that ends in
//! contact leaves it. For the dead-end question of issue 15: which actions can leave.
//!
//! `cargo run --release -p afford-sim --example flush_contact -- [GAP_M:ANGLE_DEG ...] [-- LEFT:RIGHT ...]`

use afford_core::scene::{SceneObject, Shape};
use afford_sim::traversability::{Action, TraversabilityWorld, ACTIONS};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let split = args.iter().position(|a| a == "--").unwrap_or(args.len());
    let mut places = Vec::new();
    for spec in &args[..split] {
        let (g, a) = spec.split_once(':').ok_or("places are GAP_M:ANGLE_DEG")?;
        places.push((g.parse::<f64>()?, a.parse::<f64>()?));
    }
    if places.is_empty() {
        places = vec![(0.0, 0.0), (0.02, 0.0), (0.05, 0.0), (0.1, 0.0), (0.0, 20.0), (0.0, -20.0)];
    }
    let mut candidates = Vec::new();
    for spec in args.iter().skip(split + 1) {
        let (l, r) = spec.split_once(':').ok_or("candidates are LEFT:RIGHT wheel speeds (m/s)")?;
        let name: &'static str = Box::leak(spec.clone().into_boxed_str());
        candidates.push(Action::from_wheel_speeds(name, l.parse()?, r.parse()?));
    }
    for (gap_m, angle_deg) in places {
        let angle = angle_deg.to_radians();
        // The wall's near face touches the robot's nearest front corner at `gap_m`: the corner
        // (0.225, +-0.165) is `0.225 cos a + 0.165 |sin a|` from the centre along the normal.
        let reach = 0.225 * angle.cos() + 0.165 * angle.sin().abs();
        let centre = reach + gap_m + 0.1;
        let wall =
            SceneObject::new(Shape::Box { size: [0.2, 6.0, 0.5] }, centre * angle.cos(), centre * angle.sin(), angle);
        let world = TraversabilityWorld::new(vec![wall])?;
        println!("wall gap {gap_m:.3} m, angle {angle_deg:+.0} deg:");
        let outcomes = world.try_all_actions();
        let custom: Vec<_> = candidates.iter().map(|a| world.try_custom_action(a)).collect();
        for o in outcomes.iter().chain(&custom) {
            println!(
                "  {:>14}: {} displacement {:.3}/{:.3} m, heading {:+.1}/{:+.1} deg",
                o.action,
                if o.success { "ok    " } else { "FAILED" },
                o.displacement_m,
                o.expected_displacement_m,
                o.heading_change_rad.to_degrees(),
                o.expected_heading_change_rad.to_degrees()
            );
        }
    }
    let _ = ACTIONS;
    Ok(())
}
