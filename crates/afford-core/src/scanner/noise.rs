//! Gaussian range noise, reproducible per pixel: row `r` draws from the ChaCha8 stream `r` of
//! the seed, one sample per column in order, so a cell-restricted scan sees exactly the noise
//! of the full scan and the thread count never matters.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;

/// Adds `N(0, std_m^2)` to every hit pixel's range, clamped to `[0, max_range_m]`.
pub(crate) fn add_range_noise(ranges: &mut [f32], hit: &[bool], width: usize, std_m: f64, seed: u64, max_range_m: f64) {
    ranges.par_chunks_mut(width).zip(hit.par_chunks(width)).enumerate().for_each(|(row, (range_row, hit_row))| {
        let mut rng = row_rng(seed, row as u64);
        for (range, &h) in range_row.iter_mut().zip(hit_row) {
            let z: f64 = rng.sample(StandardNormal);
            if h {
                *range = (f64::from(*range) + std_m * z).clamp(0.0, max_range_m) as f32;
            }
        }
    });
}

/// The ChaCha8 stream `stream` (one per image row) of `seed`: the one way sensors of the scanner
/// core draw reproducible per-pixel noise, independent of the thread count.
pub(crate) fn row_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}
