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
//! # Laws masks
//!
//! The texture bins are the arg-max Laws masks of [`super::laws`] (its module docs give the
//! masks, their order and the border rule).

use super::laws::{argmax, check_grey, responses};
// The Laws API was first published from this module; kept for its users.
pub use super::laws::{laws_argmax, laws_masks, laws_responses, LAWS_MASK_NAMES};
use crate::error::CoreError;

/// Side of a square patch in pixels, the paper's 12 (the default [`PatchConfig::patch_size`]).
pub const PATCH_PX: usize = 12;

/// Bins of the height histogram `f_H`: feature indices `0..5`.
pub const N_HEIGHT_BINS: usize = 5;
/// Bins of the Laws-texture histogram `f_T` (one per Laws mask): feature indices `5..13`.
pub const N_TEXTURE_BINS: usize = 8;
/// Dimensions of a patch feature: 13. The one definition; the clusterer re-exports it.
pub const N_DIMS: usize = N_HEIGHT_BINS + N_TEXTURE_BINS;

/// Parameters of the patch features (defaults: the paper's where it gives them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchConfig {
    /// Side of a square patch in pixels (the paper: 12).
    pub patch_size: usize,
    /// A patch is kept iff its fraction of valid pixels is strictly above this (the paper: 0.5).
    pub min_valid_fraction: f32,
    /// The four increasing inner edges of the 5 height bins, metres.
    pub height_edges_m: [f32; N_HEIGHT_BINS - 1],
}

impl Default for PatchConfig {
    fn default() -> Self {
        PatchConfig { patch_size: PATCH_PX, min_valid_fraction: 0.5, height_edges_m: [0.05, 0.15, 0.30, 0.60] }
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
    /// The centred grid of `p x p` patches on an `h x w` image; `p` must be at least 1 (see
    /// [`PatchGrid::try_new`]).
    pub fn new(h: usize, w: usize, p: usize) -> Self {
        let p = p.max(1);
        let (rows, cols) = (h / p, w / p);
        PatchGrid { rows, cols, row_offset: (h - rows * p) / 2, col_offset: (w - cols * p) / 2, patch_size: p }
    }
}

impl PatchGrid {
    /// [`PatchGrid::new`] for a caller's sizes: `patch_size` must be in `[1, 4096]`.
    pub fn try_new(height: usize, width: usize, patch_size: usize) -> Result<Self, CoreError> {
        if patch_size == 0 || patch_size > 4096 {
            return Err(CoreError::invalid("patch_size", patch_size, "must be in [1, 4096]"));
        }
        Ok(PatchGrid::new(height, width, patch_size))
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
            let mut height_counts = [0u32; N_HEIGHT_BINS];
            let mut texture_counts = [0u32; N_TEXTURE_BINS];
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
                f[N_HEIGHT_BINS + b] = count as f32 / area;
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
    use crate::features::laws::tests::image;

    #[test]
    fn a_zero_patch_size_is_refused_by_name() {
        let err = PatchGrid::try_new(192, 256, 0).expect_err("zero");
        assert!(err.to_string().starts_with("invalid patch_size = 0"), "{err}");
        assert_eq!(PatchGrid::try_new(192, 256, PATCH_PX).expect("valid"), PatchGrid::new(192, 256, 12));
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
