//! Prints each action's success rate over random episodes and the collection speed.
//!
//! `cargo run --release -p afford-sim --example episode_rates -- 3000`

use afford_core::prelude::{Scanner, ScannerConfig};
use afford_sim::traversability::{collect_episodes, EpisodeConfig, ACTIONS};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let n: u64 = std::env::args().nth(1).map(|s| s.parse()).transpose()?.unwrap_or(300);
    let scanner = Scanner::new(ScannerConfig::default())?;
    let ids: Vec<u64> = (0..n).collect();
    let start = std::time::Instant::now();
    let records = collect_episodes(&EpisodeConfig::default(), 0, &ids, &scanner)?;
    let elapsed = start.elapsed().as_secs_f64();
    println!("{n} episodes in {elapsed:.2} s ({:.1} episodes/s)", n as f64 / elapsed);
    for (i, action) in ACTIONS.iter().enumerate() {
        let successes = records.iter().filter(|r| r.outcomes[i].success).count();
        println!("{:>9}: {:.1} % success", action.name, 100.0 * successes as f64 / n as f64);
    }
    Ok(())
}
