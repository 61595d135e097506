//! The 35,100 traversability features of seed 000 (Ugur & Sahin, section 4.1).
//!
//! A range image is downscaled 2 x 2, turned into points and surface normals, and split into a
//! 30 x 30 grid of cells; each cell gives three distances and two 18-bin histograms of its
//! normals' angles: 30 * 30 * (3 + 2 * 18) = 35,100 `f32` values.
//!
//! # Definition
//!
//! An image of `H x W` pixels (the standard is 720 x 720) is processed as follows.
//!
//! 1. **Sizes.** `H` and `W` must be divisible by 60 (a 2 x 2 downscale, then 30 cells per
//!    side); otherwise [`CoreError::InvalidParameter`](crate::CoreError::InvalidParameter)
//!    names `"image"`. The downscaled image is `H/2 x W/2` (360 x 360) and a cell is
//!    `H/60 x W/60` downscaled pixels ([`CELL_PIXELS`] = 12 on each side at 720 x 720).
//! 2. **Downscale.** Downscaled pixel `(R, C)` merges the full-resolution pixels
//!    `(2R + i, 2C + j)`, `i, j` in `{0, 1}`. It is *valid* (has a surface) iff at least one of
//!    the four hit. Its range is the mean of the readings of the children that hit; if none
//!    hit, the mean of all four readings (misses read `max_range_m`, so such a pixel reads
//!    `max_range_m`). Where all four hit, which is almost everywhere, this is the paper's plain
//!    four-pixel mean. (Why not always the mean of all four: at a silhouette against empty
//!    space that would put a point between the object and `max_range_m`, where there is no
//!    surface, and give it a spurious normal; the mean of the hits stays on the surface seen.)
//!    Sums are in f64, column by column: `(top-left + bottom-left) + (top-right + bottom-right)`,
//!    a miss adding 0 to the sum of hits.
//! 3. **Points.** In the *scanner frame* (the robot frame translated to the scanner: x forward,
//!    y left, z up) downscaled pixel `(R, C)` is the point `p = range * d` with
//!    `d = (cos(pitch) cos(yaw), cos(pitch) sin(yaw), sin(pitch))`, where
//!    `pitch = pitch_top - (R + 1/2) * v_fov / (H/2)` and `yaw = h_fov/2 - (C + 1/2) * h_fov / (W/2)`:
//!    the direction of the centre of the 2 x 2 block (the
//!    [`ScannerConfig`](crate::scanner::ScannerConfig) formulas at half resolution).
//! 4. **Cells.** Cell `(r, c)`, `r, c` in `0..30`, holds downscaled rows
//!    `r * H/60 .. (r + 1) * H/60` and columns `c * W/60 .. (c + 1) * W/60`. Row 0 is the top of
//!    the image, column 0 its far left.
//! 5. **Normals.** Each valid pixel gets the normal `n = dh x dv`, where the horizontal
//!    difference is `dh = p(R, C+1) - p(R, C-1)` and the vertical one `dv = p(R+1, C) - p(R-1, C)`
//!    (central differences). A neighbour counts only if it is valid *and lies in the same cell*;
//!    where one of the two is missing the difference is one-sided with the centre pixel
//!    (`p(R, C+1) - p(R, C)` or `p(R, C) - p(R, C-1)`, likewise vertically), and where both are
//!    missing the pixel has no normal. Keeping neighbours inside the cell makes every cell's
//!    features depend on its own pixels only, so a scan restricted to some cells gives exactly
//!    the full scan's features for them. `n` is then oriented toward the scanner (negated if
//!    `n . p > 0`). There is no normal where the cross product is degenerate:
//!    `|n|^2 <= 1e-24 |dh|^2 |dv|^2`.
//! 6. **Angles.** In the scanner frame, the latitude `phi = asin(n_z / |n|)` is in
//!    `[-pi/2, pi/2]` and the longitude `theta = atan2(n_y, n_x)` in `[-pi, pi]`. Their bins are
//!    `min(17, floor((phi + pi/2) / (pi/18)))` (10 degrees each) and
//!    `min(17, floor((theta + pi) / (2 pi/18)))` (20 degrees each). So phi bin 17 is
//!    `[80, 90]` degrees (flat ground: normals point up), bin 9 `[0, 10)` and bin 8 `[-10, 0)`;
//!    theta bin 0 is `[-180, -160)`, bin 9 `[0, 20)` and bin 17 `[160, 180]`. A vertical
//!    surface has `phi = 0`, and one facing the scanner squarely from ahead (normal along `-x`)
//!    has `theta = +-180` degrees: both lie on a bin edge (8 | 9 and 17 | 0), where rounding and
//!    range noise decide the side (a box face seen straight on splits about half and half). The kernel bins without trigonometry, by comparisons with precomputed boundary
//!    values, which gives the same bins as the formulas except for normals within about 1e-15
//!    rad of a boundary.
//! 7. **Features of a cell**, [`FEATURES_PER_CELL`] = 39 values in this order:
//!    `dist_min`, `dist_max`, `dist_mean` (m) over the cell's downscaled ranges, all of them
//!    (misses included, reading `max_range_m`); then `phi_b00 .. phi_b17` and
//!    `theta_b00 .. theta_b17`, the number of normals in each bin divided by the number of
//!    pixels in the cell (144): frequencies, so a cell without normals gives zeros and a
//!    histogram sums to at most 1.
//!
//! # Computation
//!
//! Cells are computed independently on the current rayon pool (in chunks of at least one grid
//! row), each into its own block of the output, so the result is bit-identical whatever the
//! thread count. `benches/features.rs` times a 720 x 720 image on one thread and on all cores.
//!
//! # Layout
//!
//! Cell `k = row * 30 + col` occupies indices `k * 39 .. k * 39 + 39` (see [`feature_index`],
//! [`feature_info`], [`feature_name`]); names look like `r12c15_dist_min`, `r12c15_phi_b07`.
//!
//! # Example
//! ```
//! # use afford_core::prelude::*;
//! use afford_core::features::traversability::{feature_index, traversability_features, N_FEATURES};
//! let scene = Scene::new(vec![SceneObject::new(Shape::Sphere { radius: 0.3 }, 1.5, 0.0, 0.0)])?;
//! let scanner = Scanner::new(ScannerConfig { width: 120, height: 120, ..ScannerConfig::default() })?;
//! let image = scanner.scan(&scene, RobotPose::default(), &ScanOptions::default())?;
//! let features = traversability_features(&image, None)?;
//! assert_eq!(features.len(), N_FEATURES);
//! // The bottom-left cell sees flat ground: every normal's latitude is in phi bin 17.
//! let block = &features[feature_index(29, 0)..][..39];
//! let phi_b17 = block[3 + 17];
//! assert!(phi_b17 > 0.5 && block[3..20].iter().all(|&f| f == 0.0));
//! # Ok::<(), afford_core::CoreError>(())
//! ```

mod bins;
mod kernel;
mod layout;

pub use self::kernel::traversability_features;
pub use self::layout::{feature_index, feature_info, feature_name, FeatureGroup, FeatureInfo};

/// Rows of the feature grid.
pub const GRID_ROWS: usize = 30;
/// Columns of the feature grid.
pub const GRID_COLS: usize = 30;
/// Side of a cell in downscaled pixels on the standard 720 x 720 image (360 / 30).
pub const CELL_PIXELS: usize = 12;
/// Bins of each angle histogram.
pub const N_BINS: usize = 18;
/// Features of one cell: three distances, then the phi and the theta histograms.
pub const FEATURES_PER_CELL: usize = 3 + 2 * N_BINS;
/// Features of the whole grid.
pub const N_FEATURES: usize = GRID_ROWS * GRID_COLS * FEATURES_PER_CELL;

const _: () = assert!(FEATURES_PER_CELL == 39 && N_FEATURES == 35_100);
