//! Seed 003's per-frame perception (Kim et al. III-C to III-F, IV-C) in one call: what the
//! robot does with each 0.5 s camera frame before it plans.
//!
//! [`Perception::frame`] takes one frame (world-frame range points rendered from the *true*
//! pose, validity, grey levels, height above the ground, optionally the truth classes for
//! evaluation tags) and the robot's *localized* pose, and
//!
//! 1. re-registers the range points through the localized pose ([`reregister`]: the camera sits
//!    at the true pose, the robot only knows the localized one, so its maps inherit the GPS/IMU
//!    error);
//! 2. computes the 13-D patch features ([`crate::features::patches`]) of the re-registered frame
//!    (or takes them from the caller, for test fakes) and the pixel-to-patch map;
//! 3. pushes a local map (the features in the 6 m x 6 m square ahead of the localized pose, 10 cm
//!    cells) into the queue of the last `queue_size` (N = 50) frames;
//! 4. folds the frame's heights above the ground into the elevation grid (per cell the maximum
//!    ever seen);
//! 5. with a classifier, predicts every patch once and takes equation 1's vote per world cell
//!    over the distinct patches whose pixels (every other pixel each way) hit the cell, into the
//!    prediction grid.
//!
//! [`Perception::label`] gives the queued features whose local-map cells hold experience points
//! (each feature at most once), and [`Perception::mark_blocked`] fills the experience grid. The
//! cost maps, A* and the labelling rules stay with the caller.
//!
//! # Exactness
//!
//! Every step does the arithmetic the former numpy code did, in the same precision and order
//! (float32 re-registration `(lx + c dx) − s dy`, float64 cell indices `floor((p − o) / cell)`),
//! so the maps, features and labels are bit-identical to it. Results do not depend on the
//! number of threads (predictions are per feature; everything else is sequential).
//!
//! World grids are row `iy` (y) then column `ix` (x), flat index `iy nx + ix`, cell `(ix, iy)`
//! covering `origin + [ix, ix + 1) cell_m`.

use std::collections::VecDeque;

use crate::cluster::{vote_cells, FeaturePrediction, OnlineClusterer, N_DIMS};
use crate::error::CoreError;
use crate::features::patches::{patch_features, PatchConfig, PatchGrid, PatchImage};

/// Prediction-grid code of a cell no frame has voted for.
pub const NOT_PREDICTED: i8 = -2;
/// Truth tag of a feature without truth (no truth classes given).
pub const NO_TAG: i64 = -1;

/// A world-frame grid: `origin_m` of cell (0, 0)'s corner, square cells of `cell_m`, `nx` x `ny`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldGrid {
    /// `(x, y)` of the corner of cell (0, 0), metres.
    pub origin_m: [f64; 2],
    /// Cell side, metres.
    pub cell_m: f64,
    /// Columns (x).
    pub nx: usize,
    /// Rows (y).
    pub ny: usize,
}

impl WorldGrid {
    /// Checks the fields, naming the first bad one.
    pub fn validate(&self) -> Result<(), CoreError> {
        if !self.origin_m.iter().all(|v| v.is_finite()) {
            return Err(CoreError::invalid("origin_m", format!("{:?}", self.origin_m), "must be finite"));
        }
        if !(self.cell_m.is_finite() && self.cell_m > 0.0) {
            return Err(CoreError::invalid("cell_m", self.cell_m, "must be finite and > 0"));
        }
        if self.nx == 0 || self.ny == 0 || self.nx.saturating_mul(self.ny) > 100_000_000 {
            return Err(CoreError::invalid(
                "shape",
                format!("({}, {})", self.ny, self.nx),
                "must be (ny, nx), both >= 1, at most 1e8 cells",
            ));
        }
        Ok(())
    }

    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.nx * self.ny
    }

    /// Flat index of the cell holding `(x, y)`; `None` outside the grid or for a NaN point.
    #[inline]
    pub fn flat_of(&self, x: f64, y: f64) -> Option<usize> {
        let fx = ((x - self.origin_m[0]) / self.cell_m).floor();
        let fy = ((y - self.origin_m[1]) / self.cell_m).floor();
        if !(fx >= 0.0 && fy >= 0.0 && fx < self.nx as f64 && fy < self.ny as f64) {
            return None;
        }
        Some(fy as usize * self.nx + fx as usize)
    }
}

/// Parameters of [`Perception`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceptionConfig {
    /// N, the local maps kept for labelling (the paper: 50).
    pub queue_size: usize,
    /// Side of the square local map ahead of the robot, metres (6).
    pub local_side_m: f64,
    /// Cell of the local map, metres (the world grid's, 0.1).
    pub local_cell_m: f64,
    /// Vote with every `vote_stride`-th pixel each way (2: a 2 x 2 block of pixels spans a few
    /// centimetres on the ground, well inside a 10 cm cell, so the cells a patch votes for are
    /// the same and the vote costs a quarter).
    pub vote_stride: usize,
    /// The patch features.
    pub patch: PatchConfig,
}

impl Default for PerceptionConfig {
    fn default() -> Self {
        PerceptionConfig {
            queue_size: 50,
            local_side_m: 6.0,
            local_cell_m: 0.1,
            vote_stride: 2,
            patch: PatchConfig::default(),
        }
    }
}

impl PerceptionConfig {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), CoreError> {
        if self.queue_size == 0 {
            return Err(CoreError::invalid("queue_size", self.queue_size, "must be >= 1"));
        }
        for (name, v) in [("local_side_m", self.local_side_m), ("local_cell_m", self.local_cell_m)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(CoreError::invalid(name, v, "must be finite and > 0"));
            }
        }
        let ratio = self.local_side_m / self.local_cell_m;
        if (ratio - ratio.round()).abs() > 1e-6 || ratio.round() > 65_535.0 {
            return Err(CoreError::invalid(
                "local_side_m",
                self.local_side_m,
                format!("must be a whole number (at most 65535) of local_cell_m = {}", self.local_cell_m),
            ));
        }
        if self.vote_stride == 0 {
            return Err(CoreError::invalid("vote_stride", self.vote_stride, "must be >= 1"));
        }
        self.patch.validate()
    }

    fn n_side(&self) -> usize {
        (self.local_side_m / self.local_cell_m).round() as usize
    }
}

/// One camera frame: row-major slices of `height * width` pixels, world frame, rendered from
/// the true pose.
#[derive(Debug, Clone, Copy)]
pub struct FrameInput<'a> {
    /// Rows.
    pub height: usize,
    /// Columns.
    pub width: usize,
    /// `(x, y, z)` per pixel, metres (NaN where not valid).
    pub points_m: &'a [[f32; 3]],
    /// `true` where the pixel has a range return.
    pub valid: &'a [bool],
    /// Grey level per pixel.
    pub grey: &'a [f32],
    /// Height of the point above the ground, metres (the height histogram's input).
    pub height_above_ground_m: &'a [f32],
    /// Camera truth class per pixel (evaluation tags only), if any.
    pub truth_class: Option<&'a [u8]>,
}

/// Patch features computed by the caller (test fakes): per kept patch its features, world
/// centre and row-major index in the `PatchGrid::new(h, w, patch_size)` grid.
#[derive(Debug, Clone, Copy)]
pub struct GivenFeatures<'a> {
    /// 13 values a patch.
    pub features: &'a [[f32; N_DIMS]],
    /// World `(x, y)` centre of each patch, metres.
    pub centres_xy_m: &'a [[f64; 2]],
    /// Row-major patch index of each patch.
    pub patch_index: &'a [i64],
}

/// What one frame gave.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameOutput {
    /// The patch grid of the frame.
    pub grid: PatchGrid,
    /// The kept patches' features.
    pub features: Vec<[f32; N_DIMS]>,
    /// Their row-major patch indices.
    pub patch_index: Vec<i64>,
    /// Their majority truth class (evaluation), [`NO_TAG`] without truth classes.
    pub tags: Vec<i64>,
    /// Per kept patch the classifier's code (1, 0, -1), when a classifier was given.
    pub predictions: Option<Vec<i8>>,
    /// Features that went into the new local map (their centre is in its square).
    pub n_local: usize,
    /// World cells the frame voted for.
    pub n_voted: usize,
}

/// A frame's patch grid, kept features, their world centres and patch indices.
type FramePatches = (PatchGrid, Vec<[f32; N_DIMS]>, Vec<[f64; 2]>, Vec<i64>);

/// One frame's features in the square ahead of its localized pose.
#[derive(Debug, Clone, PartialEq)]
struct LocalMap {
    pose: [f64; 3],
    features: Vec<[f32; N_DIMS]>,
    cells: Vec<u32>,
    tags: Vec<i64>,
    used: Vec<bool>,
}

/// The local-map cell of world point `(x, y)` for a map at `pose`: forward index `i`, lateral
/// `j` (y left, the square centred on the heading), flat `i n_side + j`.
#[inline]
fn local_cell(
    pose: &[f64; 3],
    cos_sin: (f64, f64),
    side_m: f64,
    cell_m: f64,
    n_side: usize,
    x: f64,
    y: f64,
) -> Option<usize> {
    let (c, s) = cos_sin;
    let (dx, dy) = (x - pose[0], y - pose[1]);
    let forward = c * dx + s * dy;
    let lateral = -s * dx + c * dy;
    let i = (forward / cell_m).floor();
    let j = ((lateral + side_m / 2.0) / cell_m).floor();
    let n = n_side as f64;
    if !(i >= 0.0 && j >= 0.0 && i < n && j < n) {
        return None;
    }
    Some(i as usize * n_side + j as usize)
}

/// The frame's points re-expressed through the localized pose: rotated by
/// `localized_yaw − true_yaw` about the true position and moved to the localized one, in float32
/// as `x' = (lx + c dx) − s dy`, `y' = (ly + s dx) + c dy` with `dx = x − tx`, `dy = y − ty`
/// (z unchanged; NaN stays NaN). float32 is enough: 24 m of world is resolved to micrometres.
pub fn reregister(points_m: &[[f32; 3]], true_pose6: &[f64; 6], localized: &[f64; 3]) -> Vec<[f32; 3]> {
    let dyaw = localized[2] - true_pose6[3];
    let (c, s) = (dyaw.cos() as f32, dyaw.sin() as f32);
    let (tx, ty) = (true_pose6[0] as f32, true_pose6[1] as f32);
    let (lx, ly) = (localized[0] as f32, localized[1] as f32);
    points_m
        .iter()
        .map(|p| {
            let (dx, dy) = (p[0] - tx, p[1] - ty);
            [(lx + c * dx) - s * dy, (ly + s * dx) + c * dy, p[2]]
        })
        .collect()
}

/// Per pixel of an `h x w` frame, the row of its patch among `patch_index` (-1: none).
pub fn pixel_patch_rows(grid: &PatchGrid, h: usize, w: usize, patch_index: &[i64]) -> Result<Vec<i32>, CoreError> {
    let n_patches = grid.rows * grid.cols;
    let mut row_of_patch = vec![-1i32; n_patches];
    for (k, &index) in patch_index.iter().enumerate() {
        match usize::try_from(index).ok().filter(|&i| i < n_patches) {
            Some(i) => row_of_patch[i] = k as i32,
            None => {
                return Err(CoreError::invalid(
                    format!("patch_index[{k}]"),
                    index,
                    format!("must be in [0, {n_patches}) (the {} x {} patch grid)", grid.rows, grid.cols),
                ))
            }
        }
    }
    let p = grid.patch_size;
    let mut out = vec![-1i32; h * w];
    for r in grid.row_offset..grid.row_offset + grid.rows * p {
        let i = (r - grid.row_offset) / p;
        let row = &mut out[r * w..(r + 1) * w];
        for (c, dst) in row.iter_mut().enumerate().skip(grid.col_offset).take(grid.cols * p) {
            *dst = row_of_patch[i * grid.cols + (c - grid.col_offset) / p];
        }
    }
    Ok(out)
}

/// Majority truth class per feature row over all the pixels of its patch (ties: the lower
/// class); evaluation only.
fn patch_truth(truth: &[u8], pixel_rows: &[i32], n: usize) -> Vec<i64> {
    let mut counts = vec![[0u32; 256]; n];
    for (&t, &row) in truth.iter().zip(pixel_rows) {
        if row >= 0 {
            counts[row as usize][t as usize] += 1;
        }
    }
    counts
        .iter()
        .map(|c| {
            let (mut best, mut best_n) = (NO_TAG, 0u32);
            for (class, &k) in c.iter().enumerate() {
                if k > best_n {
                    best_n = k;
                    best = class as i64;
                }
            }
            best
        })
        .collect()
}

/// The per-frame perception state of one navigation run (see the module docs).
#[derive(Debug, Clone)]
pub struct Perception {
    config: PerceptionConfig,
    grid: WorldGrid,
    queue: VecDeque<LocalMap>,
    frames: u64,
    elevation_m: Vec<f32>,
    prediction: Vec<i8>,
    blocked: Vec<bool>,
}

impl Perception {
    /// Empty maps over `grid`.
    pub fn new(grid: WorldGrid, config: PerceptionConfig) -> Result<Self, CoreError> {
        grid.validate()?;
        config.validate()?;
        let n = grid.n_cells();
        Ok(Perception {
            config,
            grid,
            queue: VecDeque::with_capacity(config.queue_size),
            frames: 0,
            elevation_m: vec![f32::NAN; n],
            prediction: vec![NOT_PREDICTED; n],
            blocked: vec![false; n],
        })
    }

    /// The parameters.
    pub fn config(&self) -> &PerceptionConfig {
        &self.config
    }

    /// The world grid.
    pub fn grid(&self) -> &WorldGrid {
        &self.grid
    }

    /// Per cell the largest height above the ground ever observed (NaN: never observed).
    pub fn elevation_m(&self) -> &[f32] {
        &self.elevation_m
    }

    /// Per cell the latest vote: 1, 0, -1 (unknown), [`NOT_PREDICTED`].
    pub fn prediction(&self) -> &[i8] {
        &self.prediction
    }

    /// Cells the robot found non-traversable itself.
    pub fn blocked(&self) -> &[bool] {
        &self.blocked
    }

    /// Frames pushed so far.
    pub fn frames_pushed(&self) -> u64 {
        self.frames
    }

    /// Local maps in the queue.
    pub fn queue_len(&self) -> usize {
        self.queue.len()
    }

    /// Queued features still waiting for a label.
    pub fn n_unlabelled(&self) -> usize {
        self.queue.iter().map(|m| m.used.iter().filter(|u| !**u).count()).sum()
    }

    /// Perceives one frame (steps 1-5 of the module docs). `classifier`: vote with it (a fitted
    /// one; `None`: no prediction). `given`: the caller's patch features of the re-registered
    /// frame instead of [`patch_features`]. On an error nothing is changed.
    pub fn frame(
        &mut self,
        input: &FrameInput<'_>,
        true_pose6: &[f64; 6],
        localized: &[f64; 3],
        classifier: Option<&OnlineClusterer>,
        given: Option<&GivenFeatures<'_>>,
    ) -> Result<FrameOutput, CoreError> {
        let (h, w) = (input.height, input.width);
        let n_px = h * w;
        for (name, len) in [
            ("points_m", input.points_m.len()),
            ("valid", input.valid.len()),
            ("grey", input.grey.len()),
            ("height_above_ground_m", input.height_above_ground_m.len()),
            ("truth_class", input.truth_class.map_or(n_px, <[u8]>::len)),
        ] {
            if len != n_px {
                return Err(CoreError::Shape {
                    name: name.into(),
                    got: format!("{len} pixels"),
                    expected: format!("{h} x {w}"),
                });
            }
        }
        if let Some(i) = true_pose6.iter().position(|v| !v.is_finite()) {
            return Err(CoreError::invalid(format!("true_pose[{i}]"), true_pose6[i], "must be finite"));
        }
        if let Some(i) = localized.iter().position(|v| !v.is_finite()) {
            return Err(CoreError::invalid(format!("localized_pose[{i}]"), localized[i], "must be finite"));
        }

        // 1-2. Re-registration, patch features, pixel-to-patch map.
        let points = reregister(input.points_m, true_pose6, localized);
        let (grid, features, centres, patch_index): FramePatches = match given {
            None => {
                let image = PatchImage {
                    height: h,
                    width: w,
                    points: &points,
                    valid: input.valid,
                    grey: input.grey,
                    heights: Some(input.height_above_ground_m),
                };
                let out = patch_features(&image, &self.config.patch)?;
                let cols = out.grid.cols as i64;
                let index = out
                    .patch_rows
                    .iter()
                    .zip(&out.patch_cols)
                    .map(|(&r, &c)| i64::from(r) * cols + i64::from(c))
                    .collect();
                let centres = out.centers_xy.iter().map(|c| [f64::from(c[0]), f64::from(c[1])]).collect();
                (out.grid, out.features, centres, index)
            }
            Some(g) => {
                let n = g.features.len();
                if g.centres_xy_m.len() != n || g.patch_index.len() != n {
                    return Err(CoreError::Shape {
                        name: "given features".into(),
                        got: format!(
                            "{} features, {} centres, {} indices",
                            n,
                            g.centres_xy_m.len(),
                            g.patch_index.len()
                        ),
                        expected: "as many centres and indices as features".into(),
                    });
                }
                let p = self.config.patch.patch_size;
                if h < p || w < p {
                    return Err(CoreError::invalid(
                        "image",
                        format!("{h} x {w}"),
                        format!("must be at least patch_size = {p} pixels on each side"),
                    ));
                }
                (PatchGrid::new(h, w, p), g.features.to_vec(), g.centres_xy_m.to_vec(), g.patch_index.to_vec())
            }
        };
        let pixel_rows = pixel_patch_rows(&grid, h, w, &patch_index)?;
        let n = features.len();
        let tags = match input.truth_class {
            Some(truth) if n > 0 => patch_truth(truth, &pixel_rows, n),
            _ => vec![NO_TAG; n],
        };
        let predictions: Option<Vec<FeaturePrediction>> = match classifier {
            Some(model) if n > 0 => Some(model.predict(features.as_flattened())?),
            _ => None,
        };

        // Nothing fails from here on: the state changes.
        // 3. The local map.
        let n_side = self.config.n_side();
        let (side_m, cell_m) = (self.config.local_side_m, self.config.local_cell_m);
        let cos_sin = (localized[2].cos(), localized[2].sin());
        let mut local =
            LocalMap { pose: *localized, features: Vec::new(), cells: Vec::new(), tags: Vec::new(), used: Vec::new() };
        for ((f, c), &t) in features.iter().zip(&centres).zip(&tags) {
            if let Some(cell) = local_cell(localized, cos_sin, side_m, cell_m, n_side, c[0], c[1]) {
                local.features.push(*f);
                local.cells.push(cell as u32);
                local.tags.push(t);
                local.used.push(false);
            }
        }
        let n_local = local.features.len();
        if self.queue.len() == self.config.queue_size {
            self.queue.pop_front();
        }
        self.queue.push_back(local);
        self.frames += 1;

        // 4. The elevation grid; the cells are kept for the vote.
        let cells: Vec<Option<usize>> =
            points.iter().map(|p| self.grid.flat_of(f64::from(p[0]), f64::from(p[1]))).collect();
        for ((cell, &ok), &height) in cells.iter().zip(input.valid).zip(input.height_above_ground_m) {
            if let (Some(cell), true, true) = (cell, ok, height.is_finite()) {
                let e = &mut self.elevation_m[*cell];
                // fmax: NaN (never observed) gives way to any height.
                if e.is_nan() || height > *e {
                    *e = height;
                }
            }
        }

        // 5. The vote: distinct (cell, patch) pairs of every stride-th pixel each way.
        let mut n_voted = 0;
        if let Some(pred) = &predictions {
            let stride = self.config.vote_stride;
            let mut pairs: Vec<u64> = Vec::new();
            for r in (0..h).step_by(stride) {
                for c in (0..w).step_by(stride) {
                    let k = r * w + c;
                    if let (true, Some(cell), Ok(row)) = (input.valid[k], cells[k], usize::try_from(pixel_rows[k])) {
                        pairs.push(cell as u64 * n as u64 + row as u64);
                    }
                }
            }
            pairs.sort_unstable();
            pairs.dedup();
            let mut voted_cells: Vec<usize> = Vec::new();
            let mut pair_cell: Vec<i64> = Vec::with_capacity(pairs.len());
            let mut pair_pred: Vec<FeaturePrediction> = Vec::with_capacity(pairs.len());
            for &pair in &pairs {
                let cell = (pair / n as u64) as usize;
                if voted_cells.last() != Some(&cell) {
                    voted_cells.push(cell);
                }
                pair_cell.push(voted_cells.len() as i64 - 1);
                pair_pred.push(pred[(pair % n as u64) as usize]);
            }
            let threshold = classifier.map_or(0.5, |m| m.config().vote_threshold);
            let votes = vote_cells(&pair_pred, &pair_cell, voted_cells.len(), threshold);
            for (&cell, vote) in voted_cells.iter().zip(&votes) {
                self.prediction[cell] = vote.label.code();
            }
            n_voted = voted_cells.len();
        }

        Ok(FrameOutput {
            grid,
            features,
            patch_index,
            tags,
            predictions: predictions.map(|p| p.iter().map(|f| f.label.code()).collect()),
            n_local,
            n_voted,
        })
    }

    /// Labels every unused feature of any queued map whose local-map cell holds one of the world
    /// `points_xy_m`, oldest map first and in feature order within a map; returns their features
    /// and truth tags and marks them used, so a feature is returned at most once.
    pub fn label(&mut self, points_xy_m: &[[f64; 2]]) -> Result<(Vec<[f32; N_DIMS]>, Vec<i64>), CoreError> {
        if let Some(i) = points_xy_m.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
            return Err(CoreError::invalid(
                format!("points_xy_m[{i}]"),
                format!("{:?}", points_xy_m[i]),
                "must be finite",
            ));
        }
        let n_side = self.config.n_side();
        let (side_m, cell_m) = (self.config.local_side_m, self.config.local_cell_m);
        let (mut out_x, mut out_t) = (Vec::new(), Vec::new());
        if points_xy_m.is_empty() {
            return Ok((out_x, out_t));
        }
        let mut in_block = vec![false; n_side * n_side];
        for local in self.queue.iter_mut().filter(|m| !m.features.is_empty()) {
            let cos_sin = (local.pose[2].cos(), local.pose[2].sin());
            let hit: Vec<usize> = points_xy_m
                .iter()
                .filter_map(|p| local_cell(&local.pose, cos_sin, side_m, cell_m, n_side, p[0], p[1]))
                .collect();
            if hit.is_empty() {
                continue;
            }
            hit.iter().for_each(|&c| in_block[c] = true);
            for (k, &cell) in local.cells.iter().enumerate() {
                if in_block[cell as usize] && !local.used[k] {
                    local.used[k] = true;
                    out_x.push(local.features[k]);
                    out_t.push(local.tags[k]);
                }
            }
            hit.iter().for_each(|&c| in_block[c] = false);
        }
        Ok((out_x, out_t))
    }

    /// Blocks the world cells holding `points_xy_m` in the experience grid; returns how many were
    /// new. Points outside the grid are ignored.
    pub fn mark_blocked(&mut self, points_xy_m: &[[f64; 2]]) -> usize {
        let mut new = 0;
        for p in points_xy_m {
            if let Some(cell) = self.grid.flat_of(p[0], p[1]) {
                new += usize::from(!self.blocked[cell]);
                self.blocked[cell] = true;
            }
        }
        new
    }
}

#[cfg(test)]
mod tests;
