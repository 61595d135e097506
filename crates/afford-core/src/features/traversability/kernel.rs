//! The per-cell kernel and the public entry point.

use std::sync::{Arc, Mutex};

use rayon::prelude::*;

use super::bins::{angle_keys, AngleBins};
use super::{FEATURES_PER_CELL, GRID_COLS, GRID_ROWS, N_BINS};
use crate::error::CoreError;
use crate::scanner::{CellSelection, RangeImage, ScannerConfig};

/// A normal is degenerate when `|n|^2 <= DEGENERATE * |dh|^2 |dv|^2`: the two differences are
/// parallel to within 1e-12 rad (or one of them is zero).
const DEGENERATE: f64 = 1e-24;

/// Offset of the phi histogram in a cell's block.
const PHI_OFFSET: usize = 3;
/// Offset of the theta histogram in a cell's block.
const THETA_OFFSET: usize = 3 + N_BINS;

/// The traversability features of the whole image (`cells = None`: [`super::N_FEATURES`]
/// values) or only of `cells` (`cells.len() * 39` values, in the selection's sorted order,
/// each block laid out exactly as in the full vector). See the [module docs](super) for the
/// definition. Work is spread over the current rayon pool, one cell at a time; the result is
/// bit-identical whatever the thread count.
///
/// # Errors
/// [`CoreError::InvalidParameter`] naming `"image"` if a side is not a multiple of 60, the
/// scanner configuration is invalid, a scanned range is NaN, infinite or negative, or (without
/// `cells`) the image is not fully scanned; naming `"cells"` if a pixel of a requested cell was
/// not scanned. [`CoreError::Shape`] if an array's length is not `height * width`.
pub fn traversability_features(image: &RangeImage, cells: Option<&CellSelection>) -> Result<Vec<f32>, CoreError> {
    let grid = Grid::new(image)?;
    let cells_given = cells.is_some();
    let all;
    let cells = match cells {
        Some(selection) => selection.cells(),
        None => {
            all = CellSelection::all();
            all.cells()
        }
    };
    let bins = AngleBins::get();
    let mut out = vec![0.0_f32; cells.len() * FEATURES_PER_CELL];
    let outcomes: Vec<Result<(), BadPixel>> = out
        .par_chunks_mut(FEATURES_PER_CELL)
        .zip(cells.par_iter())
        .with_min_len(GRID_COLS)
        .map_init(
            || Scratch::new(grid.cell_rows, grid.cell_cols),
            |scratch, (block, &(row, col))| grid.cell(image, bins, row, col, scratch, block),
        )
        .collect();
    for outcome in outcomes {
        outcome.map_err(|bad| bad.into_error(cells_given))?;
    }
    Ok(out)
}

/// Why a cell could not be computed.
#[derive(Debug)]
enum BadPixel {
    /// Full-resolution pixel `pixel` of cell `cell` was not scanned.
    Unscanned { cell: (usize, usize), pixel: (usize, usize) },
    /// Full-resolution pixel `pixel` reads `value`, which is not a range.
    Range { pixel: (usize, usize), value: f32 },
}

impl BadPixel {
    fn into_error(self, cells_given: bool) -> CoreError {
        match self {
            BadPixel::Unscanned { cell, pixel } if cells_given => CoreError::invalid(
                "cells",
                format!("{cell:?}"),
                format!("pixel {pixel:?} of the cell was not scanned; scan these cells (or the whole image) first"),
            ),
            BadPixel::Unscanned { pixel, .. } => CoreError::invalid(
                "image",
                format!("a cell-restricted scan (pixel {pixel:?} not scanned)"),
                "features of the whole image need a full scan; pass cells for a restricted one",
            ),
            BadPixel::Range { pixel, value } => CoreError::invalid(
                "image",
                format!("range {value} at pixel {pixel:?}"),
                "scanned ranges must be finite and >= 0",
            ),
        }
    }
}

/// Per-thread buffers for one cell, on a grid padded by one pixel on every side whose border
/// is never valid, so that neighbour look-ups need no bounds tests.
struct Scratch {
    /// Downscaled points in the scanner frame (m), one array per coordinate.
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// Nonzero where the downscaled pixel has a surface.
    valid: Vec<u8>,
    /// One row of column sums (top + bottom reading) and column hit counts, full resolution.
    column_sum: Vec<f64>,
    column_hits: Vec<u8>,
}

impl Scratch {
    fn new(cell_rows: usize, cell_cols: usize) -> Self {
        let len = (cell_rows + 2) * (cell_cols + 2);
        Scratch {
            x: vec![0.0; len],
            y: vec![0.0; len],
            z: vec![0.0; len],
            valid: vec![0; len],
            column_sum: vec![0.0; 2 * cell_cols],
            column_hits: vec![0; 2 * cell_cols],
        }
    }
}

/// Counts of normals per phi and per theta bin (only the first 18 entries of each are used),
/// in two copies: lane `i` of [`add_normals`] counts into copy `i`, so that consecutive
/// increments of the same bin do not wait for each other. The copies are added at the end.
type Histograms = [([u32; 32], [u32; 32]); 2];

/// Running totals of a cell's downscale.
struct Totals {
    /// Smallest, largest and sum (row-major) of the downscaled ranges.
    min: f64,
    max: f64,
    sum: f64,
    /// Bit 31 is set iff some reading may not be a range (see [`unreadable_bits`]).
    bits: u32,
    /// Valid downscaled pixels.
    valid: usize,
}

/// The image's geometry at half resolution.
struct Grid {
    /// Full-resolution width.
    width: usize,
    /// Downscaled pixels per cell, vertically and horizontally.
    cell_rows: usize,
    cell_cols: usize,
    /// The directions of the downscaled pixels.
    directions: Arc<Directions>,
    /// `frequency[k] = k / (cell_rows * cell_cols)`, the histogram value of `k` normals.
    frequency: Vec<f32>,
}

/// Pitch and yaw of the downscaled pixels of one scanner geometry.
#[derive(Debug)]
struct Directions {
    /// `(height, width, pitch_top, v_fov, h_fov)` bits: what the directions depend on.
    key: (usize, usize, u64, u64, u64),
    /// `(sin, cos)` of each downscaled row's pitch.
    rows: Vec<(f64, f64)>,
    /// Cosine and sine of each downscaled column's yaw.
    cos_yaw: Vec<f64>,
    sin_yaw: Vec<f64>,
}

impl Directions {
    /// The directions for `config` at half resolution, from a small cache of recent
    /// geometries (a call would otherwise spend about 2 % of its time in sin and cos).
    fn of(config: &ScannerConfig) -> Arc<Directions> {
        static RECENT: Mutex<Vec<Arc<Directions>>> = Mutex::new(Vec::new());
        let key = (
            config.height,
            config.width,
            config.pitch_top_rad.to_bits(),
            config.v_fov_rad.to_bits(),
            config.h_fov_rad.to_bits(),
        );
        // A poisoned lock only costs the cache.
        if let Ok(recent) = RECENT.lock() {
            if let Some(found) = recent.iter().find(|d| d.key == key) {
                return Arc::clone(found);
            }
        }
        let half = ScannerConfig { height: config.height / 2, width: config.width / 2, ..*config };
        let directions = Arc::new(Directions {
            key,
            rows: (0..half.height).map(|r| half.row_pitch_rad(r).sin_cos()).collect(),
            cos_yaw: (0..half.width).map(|c| half.col_yaw_rad(c).cos()).collect(),
            sin_yaw: (0..half.width).map(|c| half.col_yaw_rad(c).sin()).collect(),
        });
        if let Ok(mut recent) = RECENT.lock() {
            if recent.len() >= 8 {
                recent.remove(0);
            }
            recent.push(Arc::clone(&directions));
        }
        directions
    }
}

impl Grid {
    fn new(image: &RangeImage) -> Result<Self, CoreError> {
        let config = image.config;
        let (h, w) = (config.height, config.width);
        if h == 0 || w == 0 || h % (2 * GRID_ROWS) != 0 || w % (2 * GRID_COLS) != 0 {
            return Err(CoreError::invalid(
                "image",
                format!("{h}x{w} pixels"),
                format!(
                    "height and width must be positive multiples of {} (a 2 x 2 downscale, then {GRID_ROWS} x {GRID_COLS} cells)",
                    2 * GRID_ROWS
                ),
            ));
        }
        config.validate()?;
        for (name, len) in [
            ("image.ranges", image.ranges.len()),
            ("image.hit", image.hit.len()),
            ("image.scanned", image.scanned.len()),
        ] {
            if len != h * w {
                return Err(CoreError::Shape {
                    name: name.into(),
                    got: format!("({len},)"),
                    expected: format!("({},) = height x width = {h} x {w}", h * w),
                });
            }
        }
        let (cell_rows, cell_cols) = (h / (2 * GRID_ROWS), w / (2 * GRID_COLS));
        let n_pixels = cell_rows * cell_cols;
        Ok(Grid {
            width: w,
            cell_rows,
            cell_cols,
            directions: Directions::of(&config),
            frequency: (0..=n_pixels).map(|k| k as f32 / n_pixels as f32).collect(),
        })
    }

    /// Writes the 39 features of cell `(row, col)` into `out`.
    fn cell(
        &self,
        image: &RangeImage,
        bins: &AngleBins,
        row: usize,
        col: usize,
        scratch: &mut Scratch,
        out: &mut [f32],
    ) -> Result<(), BadPixel> {
        let (ch, cw, w) = (self.cell_rows, self.cell_cols, self.width);
        let (r0, c0) = (row * ch, col * cw);
        // The cell's full-resolution block: rows 2 r0 .. 2 (r0 + ch), columns x0 .. x0 + 2 cw.
        let (x0, span) = (2 * c0, 2 * cw);
        for y in 2 * r0..2 * (r0 + ch) {
            let scanned = &image.scanned[y * w + x0..][..span];
            // A non-short-circuiting test vectorises; the search runs only on failure.
            if !scanned.iter().fold(true, |all, &s| all & s) {
                let x = scanned.iter().position(|&s| !s).unwrap_or(0);
                return Err(BadPixel::Unscanned { cell: (row, col), pixel: (y, x0 + x) });
            }
        }

        // Downscale, points, distances.
        let stride = cw + 2;
        let n_pixels = ch * cw;
        let Scratch { x, y, z, valid, column_sum, column_hits } = scratch;
        let mut totals = Totals { min: f64::INFINITY, max: f64::NEG_INFINITY, sum: 0.0, bits: 0, valid: 0 };
        for rr in 0..ch {
            let full_row = 2 * (r0 + rr);
            let base = (rr + 1) * stride + 1;
            downscale_row(
                [&image.ranges[full_row * w + x0..][..span], &image.ranges[(full_row + 1) * w + x0..][..span]],
                [&image.hit[full_row * w + x0..][..span], &image.hit[(full_row + 1) * w + x0..][..span]],
                self.directions.rows[r0 + rr],
                [&self.directions.cos_yaw[c0..][..cw], &self.directions.sin_yaw[c0..][..cw]],
                &mut x[base..][..cw],
                &mut y[base..][..cw],
                &mut z[base..][..cw],
                &mut valid[base..][..cw],
                column_sum,
                column_hits,
                &mut totals,
            );
        }
        if totals.bits & 0x8000_0000 != 0 {
            if let Some(bad) = self.first_unreadable(image, r0, c0) {
                return Err(bad);
            }
        }
        out[0] = totals.min as f32;
        out[1] = totals.max as f32;
        out[2] = (totals.sum / n_pixels as f64) as f32;

        // Normals and their histograms: none in a cell without surfaces, and no validity tests
        // in a cell whose every pixel has one (most cells).
        let (x, y, z, valid) = (&x[..], &y[..], &z[..], &valid[..]);
        let mut histograms: Histograms = [([0; 32], [0; 32]); 2];
        // Points are at most `max` from the scanner, so `|dh|^2 |dv|^2 <= 16 max^4`: above
        // this (with a margin for rounding) a normal is certainly not degenerate.
        let bins = (bins, DEGENERATE * 17.0 * totals.max.powi(4));
        if totals.valid > 0 {
            for rr in 0..ch {
                let base = (rr + 1) * stride + 1;
                if totals.valid == n_pixels {
                    // The cell's first and last rows have no neighbour above, below.
                    let up = if rr == 0 { base } else { base - stride };
                    let down = if rr + 1 == ch { base } else { base + stride };
                    histogram_full_row(bins, [x, y, z], [up, base, down], cw, &mut histograms);
                } else {
                    histogram_row(bins, [x, y, z], valid, [base, cw, stride], &mut histograms);
                }
            }
        }
        // Each count is at most the cell's pixels, so it indexes the frequencies.
        let frequency = |count: u32| self.frequency.get(count as usize).copied().unwrap_or(1.0);
        let [(phi0, theta0), (phi1, theta1)] = &histograms;
        for b in 0..N_BINS {
            out[PHI_OFFSET + b] = frequency(phi0[b] + phi1[b]);
            out[THETA_OFFSET + b] = frequency(theta0[b] + theta1[b]);
        }
        Ok(())
    }

    /// The first (row-major) pixel of a cell whose reading is not a range.
    fn first_unreadable(&self, image: &RangeImage, r0: usize, c0: usize) -> Option<BadPixel> {
        let (ys, xs) = (2 * r0..2 * (r0 + self.cell_rows), 2 * c0..2 * (c0 + self.cell_cols));
        for y in ys.clone() {
            for x in xs.clone() {
                let value = image.ranges[y * self.width + x];
                if !(0.0..f32::INFINITY).contains(&value) {
                    return Some(BadPixel::Range { pixel: (y, x), value });
                }
            }
        }
        None
    }
}

/// Downscales one row of a cell: `readings` and `hits` are the two full-resolution rows
/// (`2 cw` pixels each), `(sin, cos)` the row's pitch, `yaw` the columns' `[cos, sin]` of yaw;
/// writes the `cw` points and validity flags and adds to `totals`; `column_sum` and
/// `column_hits` are scratch.
///
/// A block's readings `tl, tr, bl, br` are summed as `(tl + bl) + (tr + br)` in f64, so that
/// the column sums come from one pass that vectorises; its hit readings likewise (a miss adding
/// 0), so that with four hits both sums are the same number.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn downscale_row(
    [top, bottom]: [&[f32]; 2],
    [top_hit, bottom_hit]: [&[bool]; 2],
    (sin_pitch, cos_pitch): (f64, f64),
    [cos_yaw, sin_yaw]: [&[f64]; 2],
    // Separate arguments (not an array) keep the compiler's knowledge that they do not alias.
    px: &mut [f64],
    py: &mut [f64],
    pz: &mut [f64],
    valid: &mut [u8],
    column_sum: &mut [f64],
    column_hits: &mut [u8],
    totals: &mut Totals,
) {
    let cw = valid.len();
    let (top, bottom, top_hit, bottom_hit) =
        (&top[..2 * cw], &bottom[..2 * cw], &top_hit[..2 * cw], &bottom_hit[..2 * cw]);
    totals.bits |= unreadable_bits(top) | unreadable_bits(bottom);
    let (column_sum, column_hits) = (&mut column_sum[..2 * cw], &mut column_hits[..2 * cw]);
    for x in 0..2 * cw {
        column_sum[x] = f64::from(top[x]) + f64::from(bottom[x]);
        column_hits[x] = u8::from(top_hit[x]) + u8::from(bottom_hit[x]);
    }
    let (cos_yaw, sin_yaw) = (&cos_yaw[..cw], &sin_yaw[..cw]);
    let (px, py, pz) = (&mut px[..cw], &mut py[..cw], &mut pz[..cw]);
    let (mut min, mut max, mut sum, mut n_valid) = (totals.min, totals.max, totals.sum, totals.valid);
    for cc in 0..cw {
        let all_sum = column_sum[2 * cc] + column_sum[2 * cc + 1];
        let n_hits = column_hits[2 * cc] + column_hits[2 * cc + 1];
        // The mean of the hits, or of all four readings if none hit. With all four hit the
        // sum of the hits is `all_sum`, added in the same order.
        let r = if n_hits & 3 == 0 {
            all_sum / 4.0
        } else {
            let hit = |i: usize| {
                let (t, b) = (2 * cc + i, 2 * cc + i);
                let t = if top_hit[t] { f64::from(top[t]) } else { 0.0 };
                let b = if bottom_hit[b] { f64::from(bottom[b]) } else { 0.0 };
                t + b
            };
            (hit(0) + hit(1)) / f64::from(n_hits)
        };
        if r < min {
            min = r;
        }
        if r > max {
            max = r;
        }
        sum += r;
        n_valid += usize::from(n_hits > 0);
        px[cc] = r * (cos_pitch * cos_yaw[cc]);
        py[cc] = r * (cos_pitch * sin_yaw[cc]);
        pz[cc] = r * sin_pitch;
        valid[cc] = n_hits;
    }
    (totals.min, totals.max, totals.sum, totals.valid) = (min, max, sum, n_valid);
}

/// Bit 31 is set iff some reading is not a range: its bits `b` are at least those of `+inf`
/// (`0x7F80_0000`: infinities, NaN, and every negative number, -0 included, which the exact
/// check then accepts). The sign bit of `b | (b + 2^23)` tells; integer arithmetic only, so
/// that it vectorises.
#[inline(always)]
fn unreadable_bits(readings: &[f32]) -> u32 {
    readings.iter().fold(0_u32, |acc, &r| {
        let b = r.to_bits();
        acc | b | b.wrapping_add(0x0080_0000)
    })
}

/// `L` values computed lane by lane.
#[inline(always)]
fn lanes<const L: usize>(f: impl FnMut(usize) -> f64) -> [f64; L] {
    std::array::from_fn(f)
}

/// A point (or difference) for `L` pixels at once: `[x, y, z]`, each `L` lanes.
type Points<const L: usize> = [[f64; L]; 3];

/// The normals of `L` valid pixels at `centre` from their horizontal and vertical neighbours
/// (each already replaced by the centre where missing), oriented toward the scanner, added to
/// the histograms unless degenerate. Every lane does the same arithmetic as a single pixel
/// (`L = 1`); two lanes let the compiler use packed instructions. A normal with
/// `|n|^2 > sure` is certainly not degenerate, which spares the exact test.
#[inline(always)]
fn add_normals<const L: usize>(
    (bins, sure): (&AngleBins, f64),
    centre: Points<L>,
    [right, left]: [Points<L>; 2],
    [down, up]: [Points<L>; 2],
    histograms: &mut Histograms,
) {
    let dh: Points<L> = std::array::from_fn(|a| lanes(|i| right[a][i] - left[a][i]));
    let dv: Points<L> = std::array::from_fn(|a| lanes(|i| down[a][i] - up[a][i]));
    let dot = |p: &Points<L>, q: &Points<L>| lanes::<L>(|i| p[0][i] * q[0][i] + p[1][i] * q[1][i] + p[2][i] * q[2][i]);
    let n: Points<L> = [
        lanes(|i| dh[1][i] * dv[2][i] - dh[2][i] * dv[1][i]),
        lanes(|i| dh[2][i] * dv[0][i] - dh[0][i] * dv[2][i]),
        lanes(|i| dh[0][i] * dv[1][i] - dh[1][i] * dv[0][i]),
    ];
    // Toward the scanner: multiplying by -1 negates exactly.
    let facing = dot(&n, &centre);
    let sign = lanes::<L>(|i| if facing[i] > 0.0 { -1.0 } else { 1.0 });
    let n: Points<L> = std::array::from_fn(|a| lanes(|i| n[a][i] * sign[i]));
    let n2 = dot(&n, &n);
    let (latitude, longitude) = angle_keys(n, n2);
    let mut counts = [1_u32; L];
    if !n2.iter().all(|&n2| n2 > sure) {
        let (dh2, dv2) = (dot(&dh, &dh), dot(&dv, &dv));
        counts = std::array::from_fn(|i| u32::from(n2[i] > DEGENERATE * dh2[i] * dv2[i]));
    }
    for (i, &count) in counts.iter().enumerate() {
        // Degenerate normals may give any key (even NaN); they count zero. Bins are below
        // 18, so the masks only spare bounds tests.
        let (phi, theta) = &mut histograms[i & 1];
        phi[bins.phi_bin(latitude[i]) & 31] += count;
        theta[bins.theta_bin(longitude[i]) & 31] += count;
    }
}

/// Adds the normals of one row of a cell all of whose pixels are valid: `up`, `centre` and
/// `down` start the rows above, this one and below on the padded grid (`centre` itself where
/// the cell ends), `cw` is the row's length; the first and last columns have no left, right
/// neighbour.
#[inline(always)]
fn histogram_full_row(
    bins: (&AngleBins, f64),
    [x, y, z]: [&[f64]; 3],
    [up, centre, down]: [usize; 3],
    cw: usize,
    histograms: &mut Histograms,
) {
    let (xu, xc, xd) = (&x[up..][..cw], &x[centre..][..cw], &x[down..][..cw]);
    let (yu, yc, yd) = (&y[up..][..cw], &y[centre..][..cw], &y[down..][..cw]);
    let (zu, zc, zd) = (&z[up..][..cw], &z[centre..][..cw], &z[down..][..cw]);
    let (u, c, d) = ([xu, yu, zu], [xc, yc, zc], [xd, yd, zd]);
    // `L` pixels from column `i` on.
    fn at<const L: usize>(row: [&[f64]; 3], i: usize) -> Points<L> {
        row.map(|a| lanes(|k| a[i + k]))
    }
    // The first and last columns difference with the centre; a one-column cell has no
    // horizontal difference at all (so no normals).
    let last = cw - 1;
    for i in [0, last] {
        let (l, r) = (i.saturating_sub(1), (i + 1).min(last));
        add_normals::<1>(bins, at(c, i), [at(c, r), at(c, l)], [at(d, i), at(u, i)], histograms);
        if last == 0 {
            return;
        }
    }
    // The interior two columns at a time.
    let mut i = 1;
    while i + 1 < last {
        add_normals::<2>(bins, at(c, i), [at(c, i + 1), at(c, i - 1)], [at(d, i), at(u, i)], histograms);
        i += 2;
    }
    if i < last {
        add_normals::<1>(bins, at(c, i), [at(c, i + 1), at(c, i - 1)], [at(d, i), at(u, i)], histograms);
    }
}

/// Adds the normals of row `base .. base + cw` of a cell's padded grid (`stride` wide), with
/// validity tests: a missing neighbour is replaced by the centre, which makes the difference
/// one-sided, or zero (then the normal is degenerate) if both are missing.
#[inline(always)]
fn histogram_row(
    bins: (&AngleBins, f64),
    [x, y, z]: [&[f64]; 3],
    valid: &[u8],
    [base, cw, stride]: [usize; 3],
    histograms: &mut Histograms,
) {
    for k in base..base + cw {
        if valid[k] == 0 {
            continue;
        }
        let at = |j: usize| {
            let j = if valid[j] != 0 { j } else { k };
            [[x[j]], [y[j]], [z[j]]]
        };
        add_normals::<1>(bins, at(k), [at(k + 1), at(k - 1)], [at(k + stride), at(k - stride)], histograms);
    }
}
