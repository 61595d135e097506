//! Prints each action's success rate over random episodes (physics only, no scan), and
//! optionally that of candidate wheel-speed pairs, for calibrating the actions.
//!
//! `cargo run --release -p afford-sim --example episode_rates -- 3000 [--min-distance-m D] [--max-distance-m D] [LEFT:RIGHT ...]`

use afford_sim::traversability::{episode_rng, random_objects, Action, EpisodeConfig, TraversabilityWorld, ACTIONS};
use rayon::prelude::*;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: u64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(300);
    let mut candidates = Vec::new();
    let mut config = EpisodeConfig::default();
    let mut args = args.peekable();
    while let Some(flag) = args.peek().filter(|a| a.starts_with("--")).cloned() {
        args.next();
        let value: f64 = args.next().ok_or(format!("{flag} needs a value"))?.parse()?;
        match flag.as_str() {
            "--max-distance-m" => config.max_distance_m = value,
            "--min-distance-m" => config.min_distance_m = value,
            _ => return Err(format!("unknown flag {flag}").into()),
        }
    }
    for spec in args {
        let (l, r) = spec.split_once(':').ok_or("candidates are LEFT:RIGHT wheel speeds (m/s)")?;
        let name: &'static str = Box::leak(spec.clone().into_boxed_str());
        candidates.push(Action::from_wheel_speeds(name, l.parse()?, r.parse()?));
    }
    let ids: Vec<u64> = (0..n).collect();
    let start = std::time::Instant::now();
    let rows: Vec<Vec<bool>> = ids
        .par_iter()
        .map(|&id| {
            let objects = random_objects(&mut episode_rng(0, id), &config).expect("placeable");
            let world = TraversabilityWorld::new(objects).expect("valid scene");
            let mut row: Vec<bool> = world.try_all_actions().iter().map(|o| o.success).collect();
            row.extend(candidates.iter().map(|a| world.try_custom_action(a).success));
            row
        })
        .collect();
    let elapsed = start.elapsed().as_secs_f64();
    println!("{n} episodes in {elapsed:.2} s ({:.1} episodes/s)", n as f64 / elapsed);
    for (i, action) in ACTIONS.iter().chain(&candidates).enumerate() {
        let successes = rows.iter().filter(|r| r[i]).count();
        println!(
            "{:>14} ({:+.3}, {:+.3} m/s, {:+.0} deg): {:.1} % success",
            action.name,
            action.left_m_s,
            action.right_m_s,
            action.heading_change_rad().to_degrees(),
            100.0 * successes as f64 / n as f64
        );
    }
    Ok(())
}
