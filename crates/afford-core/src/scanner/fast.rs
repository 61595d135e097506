//! The fast path: each primitive is intersected analytically with only the pixels inside its
//! angular footprint (a conservative bound from its bounding sphere), z-buffered over the
//! ground plane, which depends on the row alone.

use std::f64::consts::PI;

use rayon::prelude::*;

use super::geometry::LocalPrimitive;
use super::range_image::{OBJECT_INDEX_GROUND, OBJECT_INDEX_NOTHING};
use super::{PixelRect, ScannerConfig};

/// Rows per parallel work item: small enough to balance two to many cores, large enough that
/// per-band setup stays negligible.
const ROWS_PER_BAND: usize = 16;

/// Per-scanner tables shared by every scan.
#[derive(Debug, Clone)]
pub(crate) struct FastTables {
    /// `(sin, cos)` of each row's pitch.
    pub(crate) row_sin_cos: Vec<(f64, f64)>,
    /// `(sin, cos)` of each column's yaw.
    pub(crate) col_sin_cos: Vec<(f64, f64)>,
    /// Ground-plane distance of each row's rays, infinity where they never reach it in range.
    pub(crate) row_ground_t: Vec<f64>,
}

impl FastTables {
    pub(crate) fn new(config: &ScannerConfig) -> Self {
        let row_sin_cos: Vec<_> = (0..config.height).map(|r| config.row_pitch_rad(r).sin_cos()).collect();
        let col_sin_cos = (0..config.width).map(|c| config.col_yaw_rad(c).sin_cos()).collect();
        let row_ground_t = row_sin_cos
            .iter()
            .map(|&(sp, _)| {
                let t = if sp < 0.0 { config.mount_height_m / -sp } else { f64::INFINITY };
                if t <= config.max_range_m {
                    t
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        FastTables { row_sin_cos, col_sin_cos, row_ground_t }
    }
}

/// The pixel rectangle (possibly several, around the yaw wrap) a bounding sphere can touch.
struct Footprint {
    rows: (usize, usize),
    cols: [(usize, usize); 3],
}

fn footprint(config: &ScannerConfig, center: [f64; 3], radius: f64) -> Option<Footprint> {
    let (h, w) = (config.height, config.width);
    let dist = (center[0] * center[0] + center[1] * center[1] + center[2] * center[2]).sqrt();
    if dist - radius > config.max_range_m {
        return None;
    }
    // Rows and columns are widened by one pixel against rounding in the bounds.
    let rows = if dist <= radius * (1.0 + 1e-9) {
        (0, h)
    } else {
        let alpha = (radius / dist).asin();
        let pitch = (center[2] / dist).asin();
        pixel_span(config.pitch_top_rad, config.pitch_step_rad(), pitch - alpha, pitch + alpha, h)?
    };
    let rho = (center[0] * center[0] + center[1] * center[1]).sqrt();
    let mut cols = [(0, 0); 3];
    if rho <= radius * (1.0 + 1e-9) {
        cols[0] = (0, w);
    } else {
        let beta = (radius / rho).asin();
        let yaw = center[1].atan2(center[0]);
        for (k, shift) in [-2.0 * PI, 0.0, 2.0 * PI].iter().enumerate() {
            let span =
                pixel_span(0.5 * config.h_fov_rad, config.yaw_step_rad(), yaw - beta + shift, yaw + beta + shift, w);
            cols[k] = span.unwrap_or((0, 0));
        }
        if cols.iter().all(|&(a, b)| a >= b) {
            return None;
        }
    }
    Some(Footprint { rows, cols })
}

/// Half-open pixel range whose centres `top - (i + 0.5) * step` fall in `[lo, hi]`, widened by
/// one pixel each way, clipped to `[0, n)`; `None` when empty.
fn pixel_span(top: f64, step: f64, lo: f64, hi: f64, n: usize) -> Option<(usize, usize)> {
    let first = ((top - hi) / step - 0.5).ceil() - 1.0;
    let last = ((top - lo) / step - 0.5).floor() + 1.0;
    let first = first.max(0.0);
    let last = last.min(n as f64 - 1.0);
    if first > last {
        return None;
    }
    Some((first as usize, last as usize + 1))
}

/// Fills `t_out` / `index_out` (row-major, the full image) for the pixels inside `rects`.
pub(crate) fn scan_fast(
    config: &ScannerConfig,
    tables: &FastTables,
    primitives: &[(LocalPrimitive, [f64; 3], f64)],
    rects: &[PixelRect],
    t_out: &mut [f64],
    index_out: &mut [i32],
) {
    let w = config.width;
    let footprints: Vec<Option<Footprint>> =
        primitives.iter().map(|(_, center, radius)| footprint(config, *center, *radius)).collect();
    t_out
        .par_chunks_mut(ROWS_PER_BAND * w)
        .zip(index_out.par_chunks_mut(ROWS_PER_BAND * w))
        .enumerate()
        .for_each(|(band, (t_band, index_band))| {
            let row0 = band * ROWS_PER_BAND;
            let row1 = row0 + t_band.len() / w;
            for rect in rects {
                let (r0, r1) = (rect.row0.max(row0), rect.row1.min(row1));
                for r in r0..r1 {
                    let ground = tables.row_ground_t[r];
                    let code = if ground.is_finite() { OBJECT_INDEX_GROUND } else { OBJECT_INDEX_NOTHING };
                    let base = (r - row0) * w;
                    t_band[base + rect.col0..base + rect.col1].fill(ground);
                    index_band[base + rect.col0..base + rect.col1].fill(code);
                }
            }
            for (i, ((primitive, _, _), fp)) in primitives.iter().zip(&footprints).enumerate() {
                let Some(fp) = fp else { continue };
                let (fr0, fr1) = (fp.rows.0.max(row0), fp.rows.1.min(row1));
                if fr0 >= fr1 {
                    continue;
                }
                for rect in rects {
                    let (r0, r1) = (fr0.max(rect.row0), fr1.min(rect.row1));
                    for &(fc0, fc1) in &fp.cols {
                        let (c0, c1) = (fc0.max(rect.col0), fc1.min(rect.col1));
                        if c0 >= c1 {
                            continue;
                        }
                        for r in r0..r1 {
                            let (sp, cp) = tables.row_sin_cos[r];
                            let base = (r - row0) * w;
                            let t_row = &mut t_band[base + c0..base + c1];
                            let index_row = &mut index_band[base + c0..base + c1];
                            for ((t_best, index), &(sy, cy)) in
                                t_row.iter_mut().zip(index_row.iter_mut()).zip(&tables.col_sin_cos[c0..c1])
                            {
                                let t = primitive.intersect([cp * cy, cp * sy, sp]);
                                if t < *t_best && t <= config.max_range_m {
                                    *t_best = t;
                                    *index = i as i32;
                                }
                            }
                        }
                    }
                }
            }
        });
}
