//! Patch features of seed 003 (Kim et al., section III-F): a 13-D vector per image patch, a
//! 5-bin height histogram and an 8-bin histogram of the arg-max Laws-mask response, for the
//! on-line clusterer of [`crate::cluster`].
//!
//! # Input
//!
//! An `H x W` image (the paper's is 192 x 256) given as row-major slices, row 0 at the top:
//! per-pixel 3-D points `(x, y, z)` in metres in the robot or world frame (z up), a validity
//! mask (`true` where the stereo-like sensor returned a point) and a grey-level image (any
//! finite values; the camera gives `[0, 1]`). The height of a pixel is its `z`, or the value of
//! the optional `heights` slice (e.g. height above the local ground plane). Points and heights of
//! invalid pixels are ignored and may be NaN.
//!
//! # Patch grid
//!
//! Patches are `p x p` pixels ([`PatchConfig::patch_size`], 12): `rows = H / p` and
//! `cols = W / p` (integer division), centred in the image, i.e. offset by
//! `row_offset = (H − rows p) / 2` and `col_offset = (W − cols p) / 2` pixels. At 192 x 256 that
//! is a 16 x 21 grid = **336 patches**, the paper's count, covering rows 0..192 and columns
//! 2..254 (256 = 21 · 12 + 4: two columns are left out on each side). Patch `(i, j)` covers
//! rows `row_offset + i p ..+ p` and columns `col_offset + j p ..+ p`; its index is `i cols + j`.
//!
//! # Per patch
//!
//! * **Kept** iff strictly more than [`PatchConfig::min_valid_fraction`] (0.5) of its pixels are
//!   valid ("only from image patches with more than 50 % stereo returns").
//! * **Height histogram `f_H`** (indices 0..5) of the valid pixels' heights with the four
//!   increasing edges `e` = [`PatchConfig::height_edges_m`], default 0.05, 0.15, 0.30, 0.60 m:
//!   bin `k` = the number of edges `≤ h`, i.e. `(−inf, 0.05)` (ground and noise), `[0.05, 0.15)`
//!   (small bumps), `[0.15, 0.30)` (log height), `[0.30, 0.60)` (knee-high vegetation),
//!   `[0.60, inf)` (tall grass, trunks). Counts divided by the number of valid pixels: sums to 1.
//! * **Texture histogram `f_T`** (indices 5..13) of the arg-max Laws mask of every pixel of the
//!   patch (all `p²` of them: the grey image has no dropouts), counts divided by `p²`: sums to 1.
//! * **Centre** `(x, y)`: the mean `x` and `y` of the valid pixels' points, for assigning the
//!   patch to a cell of the local map.
//!
//! # Laws masks (Laws 1980, "texture energy")
//!
//! Laws' 1-D kernels are `L5 = [1, 4, 6, 4, 1]` (level), `E5 = [−1, −2, 0, 2, 1]` (edge),
//! `S5 = [−1, 0, 2, 0, −1]` (spot), `W5 = [−1, 2, 0, −2, 1]` (wave) and
//! `R5 = [1, −4, 6, −4, 1]` (ripple); the 5 x 5 mask `AB` is the outer product `A^T B`
//! (`A` down the rows, `B` along the columns). The paper's eight masks are not named; afford
//! uses the eight zero-sum masks that pair the level kernel with each structure kernel in both
//! orientations, in this bin order ([`LAWS_MASK_NAMES`]):
//! `L5E5, E5L5, L5S5, S5L5, L5W5, W5L5, L5R5, R5L5` — each responds to one kind of 1-D
//! structure (edge, spot, wave, ripple) running vertically (`L5X`: smoothed down the rows,
//! structure across the columns) or horizontally (`XL5`), which separates upright grass blades
//! and trunks from lying logs and flat ground. Each mask is scaled to unit Frobenius norm
//! (divided by `|A| |B|`) so that all eight have the same gain on white noise and the arg max
//! picks the dominant structure, not the largest kernel.
//!
//! Following Laws' scheme, the grey image is convolved with each mask (true convolution, as
//! `scipy.ndimage.convolve`; the masks are separable and the kernel computes them as a vertical
//! then a horizontal 5-tap pass) over the **whole image**, with the border handled by
//! half-sample symmetric reflection (`scipy.ndimage`'s `mode="reflect"`: `d c b a | a b c d`),
//! so a patch's response does not depend on where the grid cuts it. The texture energy of a mask
//! at a pixel is the absolute response `|I ⊗ LM_i|` (Laws' energy with a one-pixel window: the
//! paper takes the arg max per pixel and the patch histogram does the averaging), and the
//! pixel's appearance value is `p_j = argmax_i |I ⊗ LM_i|` (ties: the lower index, so a
//! perfectly uniform region falls in bin 0).

use crate::cluster::N_DIMS;
use crate::error::CoreError;

/// The eight masks in bin order.
pub const LAWS_MASK_NAMES: [&str; 8] = ["L5E5", "E5L5", "L5S5", "S5L5", "L5W5", "W5L5", "L5R5", "R5L5"];

const L5: [f32; 5] = [1.0, 4.0, 6.0, 4.0, 1.0];
const E5: [f32; 5] = [-1.0, -2.0, 0.0, 2.0, 1.0];
const S5: [f32; 5] = [-1.0, 0.0, 2.0, 0.0, -1.0];
const W5: [f32; 5] = [-1.0, 2.0, 0.0, -2.0, 1.0];
const R5: [f32; 5] = [1.0, -4.0, 6.0, -4.0, 1.0];

/// `(vertical, horizontal)` 1-D kernels of each mask in bin order.
const MASK_FACTORS: [([f32; 5], [f32; 5]); 8] =
    [(L5, E5), (E5, L5), (L5, S5), (S5, L5), (L5, W5), (W5, L5), (L5, R5), (R5, L5)];

fn norm(v: &[f32; 5]) -> f32 {
    v.iter().map(|a| a * a).sum::<f32>().sqrt()
}

/// The eight 5 x 5 masks in bin order, `mask[i][r][c] = A[r] B[c] / (|A| |B|)`.
pub fn laws_masks() -> [[[f32; 5]; 5]; 8] {
    let mut out = [[[0.0; 5]; 5]; 8];
    for (m, (a, b)) in out.iter_mut().zip(MASK_FACTORS) {
        let scale = 1.0 / (norm(&a) * norm(&b));
        for r in 0..5 {
            for c in 0..5 {
                m[r][c] = a[r] * b[c] * scale;
            }
        }
    }
    out
}

/// Index of `i + offset` reflected into `0..n` (scipy's "reflect": `-1 -> 0`, `n -> n - 1`);
/// needs `n >= 2`.
#[inline]
fn reflect(i: isize, n: usize) -> usize {
    let n = n as isize;
    let period = 2 * n;
    let mut j = i.rem_euclid(period);
    if j >= n {
        j = period - 1 - j;
    }
    j as usize
}

/// 1-D convolution (kernel flipped, centre tap 2) along rows (`vertical`) or columns:
/// `out[i] = Σ_t k[t] in[i + 2 − t]`, summed in tap order. Only the two pixels next to each
/// border need the reflection; everything else is straight slices the compiler vectorises.
fn pass(src: &[f32], h: usize, w: usize, k: &[f32; 5], vertical: bool) -> Vec<f32> {
    let mut out = vec![0.0f32; h * w];
    if vertical {
        for (r, dst) in out.chunks_exact_mut(w).enumerate() {
            for (t, &kt) in k.iter().enumerate() {
                let row = reflect(r as isize + 2 - t as isize, h);
                for (d, &v) in dst.iter_mut().zip(&src[row * w..(row + 1) * w]) {
                    *d += kt * v;
                }
            }
        }
    } else {
        for (row, dst) in src.chunks_exact(w).zip(out.chunks_exact_mut(w)) {
            let tap = |c: usize, t: usize| row[reflect(c as isize + 2 - t as isize, w)];
            for (c, d) in dst.iter_mut().enumerate() {
                let mut acc = 0.0f32;
                if c >= 2 && c + 2 < w {
                    for (t, &kt) in k.iter().enumerate() {
                        acc += kt * row[c + 2 - t];
                    }
                } else {
                    for (t, &kt) in k.iter().enumerate() {
                        acc += kt * tap(c, t);
                    }
                }
                *d = acc;
            }
        }
    }
    out
}

fn check_grey(grey: &[f32], h: usize, w: usize) -> Result<(), CoreError> {
    if h < 2 || w < 2 {
        return Err(CoreError::invalid("grey", format!("{h} x {w}"), "must be at least 2 x 2 pixels"));
    }
    if grey.len() != h * w {
        return Err(CoreError::Shape {
            name: "grey".into(),
            got: format!("({},)", grey.len()),
            expected: format!("({h} * {w},)"),
        });
    }
    if let Some(i) = grey.iter().position(|v| !v.is_finite()) {
        return Err(CoreError::invalid(format!("grey[{}, {}]", i / w, i % w), grey[i], "must be finite"));
    }
    Ok(())
}

/// The signed responses `I ⊗ LM_i` of the eight (unit-norm) masks over an `h x w` row-major grey
/// image: eight planes of `h * w` values, in bin order, with reflected borders.
pub fn laws_responses(grey: &[f32], h: usize, w: usize) -> Result<Vec<Vec<f32>>, CoreError> {
    check_grey(grey, h, w)?;
    Ok(responses(grey, h, w))
}

fn responses(grey: &[f32], h: usize, w: usize) -> Vec<Vec<f32>> {
    let level = pass(grey, h, w, &L5, true);
    let mut vertical: Vec<([f32; 5], Vec<f32>)> = vec![(L5, level)];
    MASK_FACTORS
        .iter()
        .map(|(a, b)| {
            let index = match vertical.iter().position(|(k, _)| k == a) {
                Some(i) => i,
                None => {
                    vertical.push((*a, pass(grey, h, w, a, true)));
                    vertical.len() - 1
                }
            };
            let scale = 1.0 / (norm(a) * norm(b));
            let mut plane = pass(&vertical[index].1, h, w, b, false);
            plane.iter_mut().for_each(|v| *v *= scale);
            plane
        })
        .collect()
}

/// Per pixel, the bin (0..8) of the mask with the largest absolute response (ties: lower).
pub fn laws_argmax(grey: &[f32], h: usize, w: usize) -> Result<Vec<u8>, CoreError> {
    check_grey(grey, h, w)?;
    Ok(argmax(&responses(grey, h, w), h * w))
}

fn argmax(planes: &[Vec<f32>], n: usize) -> Vec<u8> {
    (0..n)
        .map(|p| {
            let mut best = 0u8;
            let mut best_v = planes[0][p].abs();
            for (i, plane) in planes.iter().enumerate().skip(1) {
                let v = plane[p].abs();
                if v > best_v {
                    best_v = v;
                    best = i as u8;
                }
            }
            best
        })
        .collect()
}

/// Parameters of the patch features (defaults: the paper's where it gives them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchConfig {
    /// Side of a square patch in pixels (the paper: 12).
    pub patch_size: usize,
    /// A patch is kept iff its fraction of valid pixels is strictly above this (the paper: 0.5).
    pub min_valid_fraction: f32,
    /// The four increasing inner edges of the 5 height bins, metres.
    pub height_edges_m: [f32; 4],
}

impl Default for PatchConfig {
    fn default() -> Self {
        PatchConfig { patch_size: 12, min_valid_fraction: 0.5, height_edges_m: [0.05, 0.15, 0.30, 0.60] }
    }
}

impl PatchConfig {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), CoreError> {
        if self.patch_size == 0 || self.patch_size > 4096 {
            return Err(CoreError::invalid("patch_size", self.patch_size, "must be in [1, 4096]"));
        }
        if !(0.0..1.0).contains(&self.min_valid_fraction) {
            return Err(CoreError::invalid("min_valid_fraction", self.min_valid_fraction, "must be in [0, 1)"));
        }
        let e = self.height_edges_m;
        if !e.iter().all(|v| v.is_finite()) || !e.windows(2).all(|p| p[0] < p[1]) {
            return Err(CoreError::invalid(
                "height_edges_m",
                format!("{e:?}"),
                "must be 4 finite, strictly increasing values",
            ));
        }
        Ok(())
    }
}

/// One image for [`patch_features`]: row-major slices of `height * width` pixels.
#[derive(Debug, Clone, Copy)]
pub struct PatchImage<'a> {
    /// Rows (192 for the paper's camera).
    pub height: usize,
    /// Columns (256).
    pub width: usize,
    /// `(x, y, z)` per pixel, metres.
    pub points: &'a [[f32; 3]],
    /// `true` where the pixel has a range return.
    pub valid: &'a [bool],
    /// Grey level per pixel.
    pub grey: &'a [f32],
    /// Height per pixel (metres) to histogram instead of `z`.
    pub heights: Option<&'a [f32]>,
}

/// The patch grid of an image (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PatchGrid {
    /// Patch rows, `H / p`.
    pub rows: usize,
    /// Patch columns, `W / p`.
    pub cols: usize,
    /// First pixel row of patch row 0.
    pub row_offset: usize,
    /// First pixel column of patch column 0.
    pub col_offset: usize,
    /// `p`.
    pub patch_size: usize,
}

impl PatchGrid {
    /// The centred grid of `p x p` patches on an `h x w` image.
    pub fn new(h: usize, w: usize, p: usize) -> Self {
        let (rows, cols) = (h / p, w / p);
        PatchGrid { rows, cols, row_offset: (h - rows * p) / 2, col_offset: (w - cols * p) / 2, patch_size: p }
    }
}

/// The features of the kept patches of one image, in row-major patch order.
#[derive(Debug, Clone, PartialEq)]
pub struct PatchFeatures {
    /// The grid (all patches, kept or not).
    pub grid: PatchGrid,
    /// 13 values per kept patch: `f_H` (5) then `f_T` (8).
    pub features: Vec<[f32; N_DIMS]>,
    /// Mean `(x, y)` of each kept patch's valid points, metres.
    pub centers_xy: Vec<[f32; 2]>,
    /// Patch row of each kept patch.
    pub patch_rows: Vec<u32>,
    /// Patch column of each kept patch.
    pub patch_cols: Vec<u32>,
    /// Fraction of valid pixels of each kept patch.
    pub valid_fraction: Vec<f32>,
}

/// The 13-D features of every kept patch of `image` (see the module docs).
pub fn patch_features(image: &PatchImage<'_>, config: &PatchConfig) -> Result<PatchFeatures, CoreError> {
    config.validate()?;
    let (h, w, p) = (image.height, image.width, config.patch_size);
    if h < p || w < p {
        return Err(CoreError::invalid(
            "image",
            format!("{h} x {w}"),
            format!("must be at least patch_size = {p} pixels on each side"),
        ));
    }
    let n = h * w;
    let shape = |name: &str, len: usize, per: &str| {
        if len == n {
            Ok(())
        } else {
            Err(CoreError::Shape {
                name: name.into(),
                got: format!("{len} pixels"),
                expected: format!("{h} x {w}{per}"),
            })
        }
    };
    shape("points", image.points.len(), " x 3")?;
    shape("valid", image.valid.len(), "")?;
    shape("grey", image.grey.len(), "")?;
    if let Some(heights) = image.heights {
        shape("heights", heights.len(), "")?;
    }
    check_grey(image.grey, h, w)?;
    for (i, (pt, &ok)) in image.points.iter().zip(image.valid).enumerate() {
        if !ok {
            continue;
        }
        if let Some(k) = pt.iter().position(|v| !v.is_finite()) {
            return Err(CoreError::invalid(
                format!("points[{}, {}, {k}]", i / w, i % w),
                pt[k],
                "must be finite where valid",
            ));
        }
        if let Some(heights) = image.heights {
            if !heights[i].is_finite() {
                return Err(CoreError::invalid(
                    format!("heights[{}, {}]", i / w, i % w),
                    heights[i],
                    "must be finite where valid",
                ));
            }
        }
    }

    let grid = PatchGrid::new(h, w, p);
    let bins = argmax(&responses(image.grey, h, w), n);
    let edges = config.height_edges_m;
    let area = (p * p) as f32;
    let mut out = PatchFeatures {
        grid,
        features: Vec::new(),
        centers_xy: Vec::new(),
        patch_rows: Vec::new(),
        patch_cols: Vec::new(),
        valid_fraction: Vec::new(),
    };
    for i in 0..grid.rows {
        for j in 0..grid.cols {
            let (r0, c0) = (grid.row_offset + i * p, grid.col_offset + j * p);
            let mut height_counts = [0u32; 5];
            let mut texture_counts = [0u32; 8];
            let (mut n_valid, mut sx, mut sy) = (0u32, 0.0f64, 0.0f64);
            for r in r0..r0 + p {
                for c in c0..c0 + p {
                    let k = r * w + c;
                    texture_counts[bins[k] as usize] += 1;
                    if image.valid[k] {
                        let z = image.heights.map_or(image.points[k][2], |hs| hs[k]);
                        height_counts[edges.iter().filter(|&&e| e <= z).count()] += 1;
                        n_valid += 1;
                        sx += f64::from(image.points[k][0]);
                        sy += f64::from(image.points[k][1]);
                    }
                }
            }
            let fraction = n_valid as f32 / area;
            if fraction <= config.min_valid_fraction || n_valid == 0 {
                continue;
            }
            let mut f = [0.0f32; N_DIMS];
            for (b, &count) in height_counts.iter().enumerate() {
                f[b] = count as f32 / n_valid as f32;
            }
            for (b, &count) in texture_counts.iter().enumerate() {
                f[5 + b] = count as f32 / area;
            }
            out.features.push(f);
            out.centers_xy.push([(sx / f64::from(n_valid)) as f32, (sy / f64::from(n_valid)) as f32]);
            out.patch_rows.push(i as u32);
            out.patch_cols.push(j as u32);
            out.valid_fraction.push(fraction);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic grey image with some structure.
    fn image(h: usize, w: usize) -> Vec<f32> {
        (0..h * w)
            .map(|i| {
                let (r, c) = ((i / w) as f32, (i % w) as f32);
                let mut s = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                s ^= s >> 29;
                0.5 + 0.3 * (0.7 * c).sin() * (0.2 * r).cos() + 0.2 * ((s % 1000) as f32 / 1000.0 - 0.5)
            })
            .collect()
    }

    /// The 2-D convolution written out, with the same reflection.
    fn naive(grey: &[f32], h: usize, w: usize, mask: &[[f32; 5]; 5]) -> Vec<f64> {
        let mut out = vec![0.0; h * w];
        for r in 0..h {
            for c in 0..w {
                let mut acc = 0.0f64;
                for (a, row) in mask.iter().enumerate() {
                    for (b, &m) in row.iter().enumerate() {
                        let rr = reflect(r as isize + 2 - a as isize, h);
                        let cc = reflect(c as isize + 2 - b as isize, w);
                        acc += f64::from(m) * f64::from(grey[rr * w + cc]);
                    }
                }
                out[r * w + c] = acc;
            }
        }
        out
    }

    #[test]
    fn reflection_is_scipy_reflect() {
        let got: Vec<usize> = (-3..8).map(|i| reflect(i, 5)).collect();
        assert_eq!(got, vec![2, 1, 0, 0, 1, 2, 3, 4, 4, 3, 2]);
    }

    #[test]
    fn masks_are_unit_norm_zero_sum_outer_products() {
        let masks = laws_masks();
        for (m, name) in masks.iter().zip(LAWS_MASK_NAMES) {
            let sum: f32 = m.iter().flatten().sum();
            let sq: f32 = m.iter().flatten().map(|v| v * v).sum();
            assert!(sum.abs() < 1e-6, "{name} sums to {sum}");
            assert!((sq - 1.0).abs() < 1e-5, "{name}: {sq}");
        }
        // L5E5: rows weighted by L5, columns by E5.
        let l5e5 = masks[0];
        let s = 1.0 / (70f32.sqrt() * 10f32.sqrt());
        assert!((l5e5[2][4] - 6.0 * s).abs() < 1e-7 && (l5e5[0][0] + 1.0 * s).abs() < 1e-7);
        assert_eq!(masks[1][4][2], l5e5[2][4], "E5L5 is the transpose");
    }

    #[test]
    fn separable_responses_equal_the_naive_2d_convolution() {
        let (h, w) = (23, 31);
        let grey = image(h, w);
        let planes = laws_responses(&grey, h, w).expect("valid");
        for (i, mask) in laws_masks().iter().enumerate() {
            let reference = naive(&grey, h, w, mask);
            for (k, (&got, &want)) in planes[i].iter().zip(&reference).enumerate() {
                assert!((f64::from(got) - want).abs() < 2e-5, "{} pixel {k}: {got} vs {want}", LAWS_MASK_NAMES[i]);
            }
        }
    }

    #[test]
    fn stripes_pick_the_matching_orientation() {
        let (h, w) = (24, 24);
        // Vertical stripes of period 4 (varying along the columns): a vertical-structure mask.
        let vertical: Vec<f32> = (0..h * w).map(|i| if (i % w) % 4 < 2 { 1.0 } else { 0.0 }).collect();
        let bins = laws_argmax(&vertical, h, w).expect("valid");
        let centre = bins[12 * w + 12] as usize;
        assert!(LAWS_MASK_NAMES[centre].starts_with("L5"), "{}", LAWS_MASK_NAMES[centre]);
        // The transpose picks the transposed mask.
        let horizontal: Vec<f32> = (0..h * w).map(|i| if (i / w) % 4 < 2 { 1.0 } else { 0.0 }).collect();
        let t = laws_argmax(&horizontal, h, w).expect("valid")[12 * w + 12] as usize;
        assert_eq!(t, centre ^ 1, "{} vs {}", LAWS_MASK_NAMES[t], LAWS_MASK_NAMES[centre]);
        // A uniform image: every response is 0, the tie goes to bin 0.
        assert!(laws_argmax(&vec![0.3; h * w], h, w).expect("valid").iter().all(|&b| b == 0));
    }

    struct Owned {
        points: Vec<[f32; 3]>,
        valid: Vec<bool>,
        grey: Vec<f32>,
    }

    fn camera(h: usize, w: usize) -> Owned {
        let points = (0..h * w)
            .map(|i| [(i / w) as f32 * 0.1, (i % w) as f32 * 0.01, ((i % w) as f32) * 0.01 + 0.001])
            .collect();
        Owned { points, valid: vec![true; h * w], grey: image(h, w) }
    }

    #[test]
    fn the_paper_image_gives_336_patches_on_a_centred_16_by_21_grid() {
        let cam = camera(192, 256);
        let input = PatchImage {
            height: 192,
            width: 256,
            points: &cam.points,
            valid: &cam.valid,
            grey: &cam.grey,
            heights: None,
        };
        let out = patch_features(&input, &PatchConfig::default()).expect("valid");
        assert_eq!(out.grid, PatchGrid { rows: 16, cols: 21, row_offset: 0, col_offset: 2, patch_size: 12 });
        assert_eq!(out.features.len(), 336);
        for f in &out.features {
            let hs: f32 = f[..5].iter().sum();
            let ts: f32 = f[5..].iter().sum();
            assert!((hs - 1.0).abs() < 1e-6 && (ts - 1.0).abs() < 1e-6);
        }
        // Patch (0, 0) covers columns 2..14: z = 0.01 c + 0.001: columns 2-4 in bin 0, 5-13 in bin 1.
        let f = out.features[0];
        assert!((f[0] - 3.0 / 12.0).abs() < 1e-6 && (f[1] - 9.0 / 12.0).abs() < 1e-6, "{f:?}");
        // Its centre: mean x of rows 0..12, mean y of columns 2..14.
        assert!(
            (out.centers_xy[0][0] - 0.55).abs() < 1e-5 && (out.centers_xy[0][1] - 0.075).abs() < 1e-5,
            "{:?}",
            out.centers_xy[0]
        );
        assert_eq!((out.patch_rows[22], out.patch_cols[22]), (1, 1));
    }

    #[test]
    fn texture_histogram_counts_the_argmax_of_each_patch_pixel() {
        let (h, w) = (24, 36);
        let cam = camera(h, w);
        let input =
            PatchImage { height: h, width: w, points: &cam.points, valid: &cam.valid, grey: &cam.grey, heights: None };
        let out = patch_features(&input, &PatchConfig::default()).expect("valid");
        let bins = laws_argmax(&cam.grey, h, w).expect("valid");
        let (pi, pj) = (out.patch_rows[4] as usize, out.patch_cols[4] as usize);
        let mut counts = [0u32; 8];
        for r in pi * 12..pi * 12 + 12 {
            for c in pj * 12..pj * 12 + 12 {
                counts[bins[r * w + c] as usize] += 1;
            }
        }
        for (b, &count) in counts.iter().enumerate() {
            assert_eq!(out.features[4][5 + b], count as f32 / 144.0);
        }
    }

    #[test]
    fn patches_need_more_than_half_valid_pixels_and_heights_can_be_given() {
        let (h, w) = (12, 24);
        let mut cam = camera(h, w);
        // Patch 0: exactly half valid (dropped); patch 1: 73 of 144 valid (kept).
        for r in 0..h {
            for c in 0..w {
                let k = r * w + c;
                cam.valid[k] = if c < 12 { c < 6 } else { c < 18 || (r == 0 && c == 18) };
                if !cam.valid[k] {
                    cam.points[k] = [f32::NAN; 3];
                }
            }
        }
        let heights = vec![0.7f32; h * w];
        let input = PatchImage {
            height: h,
            width: w,
            points: &cam.points,
            valid: &cam.valid,
            grey: &cam.grey,
            heights: Some(&heights),
        };
        let out = patch_features(&input, &PatchConfig::default()).expect("valid");
        assert_eq!(out.patch_cols, vec![1]);
        assert!((out.valid_fraction[0] - 73.0 / 144.0).abs() < 1e-7);
        assert_eq!(out.features[0][..5], [0.0, 0.0, 0.0, 0.0, 1.0]);
        let lenient = PatchConfig { min_valid_fraction: 0.49, ..PatchConfig::default() };
        assert_eq!(patch_features(&input, &lenient).expect("valid").features.len(), 2);
    }

    #[test]
    fn bad_input_names_the_argument() {
        let (h, w) = (12, 12);
        let mut cam = camera(h, w);
        let good =
            PatchImage { height: h, width: w, points: &cam.points, valid: &cam.valid, grey: &cam.grey, heights: None };
        let short = PatchImage { valid: &cam.valid[1..], ..good };
        assert!(
            matches!(patch_features(&short, &PatchConfig::default()), Err(CoreError::Shape { ref name, .. }) if name == "valid")
        );
        let small = PatchImage { height: 6, width: 24, ..good };
        assert!(patch_features(&small, &PatchConfig::default()).expect_err("too small").to_string().contains("image"));
        for (config, name) in [
            (PatchConfig { patch_size: 0, ..PatchConfig::default() }, "patch_size"),
            (PatchConfig { min_valid_fraction: 1.0, ..PatchConfig::default() }, "min_valid_fraction"),
            (PatchConfig { height_edges_m: [0.1, 0.1, 0.2, 0.3], ..PatchConfig::default() }, "height_edges_m"),
        ] {
            assert!(patch_features(&good, &config)
                .expect_err(name)
                .to_string()
                .starts_with(&format!("invalid {name}")));
        }
        cam.points[13][2] = f32::NAN;
        cam.grey[5] = f32::INFINITY;
        let bad =
            PatchImage { height: h, width: w, points: &cam.points, valid: &cam.valid, grey: &cam.grey, heights: None };
        assert!(patch_features(&bad, &PatchConfig::default()).expect_err("inf").to_string().contains("grey[0, 5]"));
        cam.grey[5] = 0.5;
        let bad =
            PatchImage { height: h, width: w, points: &cam.points, valid: &cam.valid, grey: &cam.grey, heights: None };
        assert!(patch_features(&bad, &PatchConfig::default())
            .expect_err("nan")
            .to_string()
            .contains("points[1, 1, 2]"));
    }
}
