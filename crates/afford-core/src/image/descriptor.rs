//! Seed 002's 2D global descriptor of an RGB crop (section 4.1.1; D1 = 256 of section 4.2).
//!
//! With the defaults the 256 values are, in order:
//!
//! | indices   | part | definition |
//! |-----------|------|------------|
//! | 0..64     | hue histogram        | 64 bins over [0, 1), frequencies (sum 1) |
//! | 64..96    | saturation histogram | 32 bins over [0, 1], frequencies (sum 1) |
//! | 96..128   | value histogram      | 32 bins over [0, 1], frequencies (sum 1) |
//! | 128..224  | GLCM properties      | 6 properties x 4 distances (1, 2, 4, 8 px) x 4 angles (0, 45, 90, 135 deg), property-major |
//! | 224..256  | edge orientations    | 32 bins over [0, pi), frequencies over the Canny edge pixels (all 0 without edges) |
//!
//! HSV is `skimage.color.rgb2hsv`; the GLCM is `graycomatrix(q, distances, angles, levels=32,
//! symmetric=True, normed=True)` of `q = min(floor(rgb2gray * 32), 31)`, its properties
//! `graycoprops` in the order contrast, dissimilarity, homogeneity, energy, correlation, ASM;
//! the edges are `skimage.feature.canny(rgb2gray, sigma=1, low 0.1, high 0.2)`. The GLCM
//! properties keep their own scales (contrast up to 31^2): seed 002 normalises each column by its
//! maximum over the learning set (eq. 4.1), which belongs to the recogniser, not to one crop.

use crate::error::CoreError;
use crate::image::canny::edge_orientation_histogram;
use crate::image::canny::{canny_into, orientation_histogram, CannyConfig, CannyScratch, GrayImage};
use crate::image::color::{gray_pixel, hsv_pixel, u8_to_unit, unit_bin, HsvBins};
use crate::image::glcm::{check_glcm_args, count_into, properties_from_counts, GlcmProperty, LevelImage};

/// An 8-bit RGB image: `data[(r * width + c) * 3 + k]`, channel `k` in r, g, b order.
#[derive(Clone, Copy, Debug)]
pub struct RgbImage<'a> {
    /// Rows.
    pub height: usize,
    /// Columns.
    pub width: usize,
    /// Interleaved row-major channels.
    pub data: &'a [u8],
}

impl RgbImage<'_> {
    /// Checks the image is non-empty and matches its size.
    ///
    /// # Errors
    /// A zero size or a length other than `height * width * 3`.
    pub fn validate(&self, name: &str) -> Result<(), CoreError> {
        let (h, w) = (self.height, self.width);
        if h == 0 || w == 0 {
            return Err(CoreError::invalid(name, format!("{h} x {w}"), "must have at least one pixel"));
        }
        if self.data.len() != h * w * 3 {
            return Err(CoreError::Shape {
                name: name.into(),
                got: format!("{} values", self.data.len()),
                expected: format!("{h} x {w} x 3 = {}", h * w * 3),
            });
        }
        Ok(())
    }
}

/// Grey levels `min(floor(gray * levels), levels - 1)` of a grey image in [0, 1].
///
/// # Errors
/// `levels` outside `[1, 65536]`, or a value outside [0, 1] (NaN included).
pub fn quantize_gray(gray: &[f64], levels: usize) -> Result<Vec<u16>, CoreError> {
    if !(1..=crate::image::glcm::MAX_LEVELS).contains(&levels) {
        return Err(CoreError::invalid("levels", levels, "must be in [1, 65536]"));
    }
    if let Some(&x) = gray.iter().find(|x| !(0.0..=1.0).contains(*x)) {
        return Err(CoreError::invalid("gray", x, "values must be in [0, 1]"));
    }
    // unit_bin is below levels <= 65536, so the cast to u16 keeps it.
    Ok(gray.iter().map(|&g| unit_bin(g, levels) as u16).collect())
}

/// The settings of [`descriptor_2d`]; the default is the 256-D layout of the module doc.
#[derive(Clone, Debug, PartialEq)]
pub struct Descriptor2dConfig {
    /// Bins of the three HSV histograms.
    pub hsv_bins: HsvBins,
    /// Grey levels of the co-occurrence matrices (32).
    pub glcm_levels: usize,
    /// Pair distances, pixels (1, 2, 4, 8).
    pub glcm_distances: Vec<f64>,
    /// Pair angles, radians (0, pi/4, pi/2, 3 pi/4).
    pub glcm_angles_rad: Vec<f64>,
    /// Canny's settings (scikit-image's defaults).
    pub canny: CannyConfig,
    /// Bins of the edge-orientation histogram over [0, pi) (32).
    pub edge_bins: usize,
}

impl Default for Descriptor2dConfig {
    fn default() -> Self {
        use std::f64::consts::FRAC_PI_4;
        Descriptor2dConfig {
            hsv_bins: HsvBins::default(),
            glcm_levels: 32,
            glcm_distances: vec![1.0, 2.0, 4.0, 8.0],
            glcm_angles_rad: vec![0.0, FRAC_PI_4, 2.0 * FRAC_PI_4, 3.0 * FRAC_PI_4],
            canny: CannyConfig::default(),
            edge_bins: 32,
        }
    }
}

/// The descriptor length of the default configuration (seed 002's D1).
pub const DESCRIPTOR_2D_DIM: usize = 256;

impl Descriptor2dConfig {
    /// Number of GLCM property values: 6 properties x distances x angles.
    #[must_use]
    pub fn n_glcm(&self) -> usize {
        GlcmProperty::ALL.len() * self.glcm_distances.len() * self.glcm_angles_rad.len()
    }

    /// The descriptor's length: HSV bins + GLCM values + edge bins.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.hsv_bins.len() + self.n_glcm() + self.edge_bins
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// The offending setting, named as the Python keyword.
    pub fn validate(&self) -> Result<(), CoreError> {
        self.hsv_bins.validate()?;
        if !(2..=256).contains(&self.glcm_levels) {
            return Err(CoreError::invalid("glcm_levels", self.glcm_levels, "must be in [2, 256]"));
        }
        check_glcm_args(&self.glcm_distances, &self.glcm_angles_rad, self.glcm_levels)
            .map_err(|e| rename(e, &[("distances", "glcm_distances"), ("angles", "glcm_angles_rad")]))?;
        self.canny.validate()?;
        crate::image::color::check_bins("edge_bins", self.edge_bins)?;
        Ok(())
    }

    /// The name of every value, e.g. `hue_b00`, `glcm_contrast_d1_a45`, `edge_b31`.
    #[must_use]
    pub fn names(&self) -> Vec<String> {
        let b = &self.hsv_bins;
        let mut names = Vec::with_capacity(self.dim());
        names.extend((0..b.hue).map(|i| format!("hue_b{i:02}")));
        names.extend((0..b.saturation).map(|i| format!("saturation_b{i:02}")));
        names.extend((0..b.value).map(|i| format!("value_b{i:02}")));
        for p in GlcmProperty::ALL {
            for d in &self.glcm_distances {
                for a in &self.glcm_angles_rad {
                    names.push(format!("glcm_{}_d{d}_a{:.0}", p.name(), a.to_degrees()));
                }
            }
        }
        names.extend((0..self.edge_bins).map(|i| format!("edge_b{i:02}")));
        names
    }
}

/// Renames the parameter of an InvalidParameter error whose name starts with one of `from`.
fn rename(e: CoreError, pairs: &[(&str, &str)]) -> CoreError {
    match e {
        CoreError::InvalidParameter { name, value, reason } => {
            let name = pairs
                .iter()
                .find(|(from, _)| name.starts_with(from))
                .map_or(name.clone(), |(from, to)| format!("{to}{}", &name[from.len()..]));
            CoreError::InvalidParameter { name, value, reason }
        }
        other => other,
    }
}

/// Seed 002's 2D descriptor of an RGB crop: HSV histograms, GLCM properties and the Canny
/// edge-orientation histogram, `config.dim()` values (256 by default) laid out as the module doc.
///
/// After one pass over the pixels (HSV bins, grey, GLCM level), the GLCM counts and the Canny
/// edges run side by side on rayon's pool (integer counts and per-pixel float operations in a
/// fixed order: the values are the same for any thread count).
///
/// # Errors
/// An empty or mis-sized image, or a bad configuration.
pub fn descriptor_2d(rgb: &RgbImage<'_>, config: &Descriptor2dConfig) -> Result<Vec<f64>, CoreError> {
    rgb.validate("rgb")?;
    config.validate()?;
    // The buffers leave the cell while in use: inside rayon's join this thread may run another
    // crop's descriptor, which then finds an empty cell and allocates its own.
    let mut scratch = SCRATCH.with(std::cell::RefCell::take);
    let out = descriptor_into(rgb, config, &mut scratch);
    if rgb.height * rgb.width <= KEEP_SCRATCH_PIXELS {
        SCRATCH.with(|cell| cell.replace(scratch)); // a huge crop's buffers are not kept
    }
    out
}

/// The reused buffers of one thread's descriptors: grey, GLCM levels and counts, Canny's.
#[derive(Debug, Default)]
struct Scratch {
    gray: Vec<f64>,
    levels: Vec<u16>,
    counts: Vec<u32>,
    canny: CannyScratch,
}

/// Crops above this many pixels leave no buffers behind (about 90 MB for 2 M pixels).
const KEEP_SCRATCH_PIXELS: usize = 1 << 21;

thread_local! {
    /// Each thread's buffers, taken out of the cell while a descriptor uses them.
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// The tables of the pixel pass for one configuration: the grey's three weighted channel
/// terms, the value bin of each maximal channel, and the reciprocals that turn the hue and
/// saturation bins into exact integer floors (see [`PixelTables::bins`]).
struct PixelTables {
    /// `u8_to_unit(x) * GRAY_WEIGHTS[k]` for channel `k`: [`gray_pixel`]'s products.
    gray: [[f64; 256]; 3],
    /// `bin(u8_to_unit(x), value bins)`.
    value: [u16; 256],
    /// `1 / x` and `1 / (6 x)` (0 for x = 0, never used).
    inv: [f64; 256],
    inv6: [f64; 256],
    /// Hue and saturation bins; the float path's `n` and `last` for the fallback.
    n_hue: i32,
    n_sat: i32,
    nf: [f64; 4],
    last: [i32; 4],
}

impl PixelTables {
    fn new(bins: HsvBins, n_levels: usize) -> Self {
        use crate::image::color::GRAY_WEIGHTS;
        let nf = [bins.hue, bins.saturation, bins.value, n_levels].map(|b| b as f64);
        let last = [bins.hue, bins.saturation, bins.value, n_levels].map(|b| b as i32 - 1);
        let x = |i: usize| u8_to_unit(i as u8);
        let recip = |d: f64| if d == 0.0 { 0.0 } else { 1.0 / d };
        PixelTables {
            gray: std::array::from_fn(|k| std::array::from_fn(|i| x(i) * GRAY_WEIGHTS[k])),
            // Bins are below MAX_BINS = 4096, so u16 keeps them.
            value: std::array::from_fn(|i| bin(x(i), nf[2], last[2]) as u16),
            inv: std::array::from_fn(|i| recip(i as f64)),
            inv6: std::array::from_fn(|i| recip(6.0 * i as f64)),
            n_hue: last[0] + 1,
            n_sat: last[1] + 1,
            nf,
            last,
        }
    }

    /// The HSV bins of one 8-bit pixel, equal to [`hsv_bins`]' (tested on every 8-bit
    /// colour). Hue and saturation are rationals of the 8-bit channels, `h = (offset d + hi -
    /// lo) / (6 d)` (plus 1 where negative) and `s = d / max` with `d = max - min`; a rational
    /// that is not an integer after scaling by the bin count lies at least `1 / (6 d)` from
    /// the next integer, far beyond the float path's rounding, so both floor it alike. Only
    /// where the scaled rational is an integer (a bin edge, where rounding decides) does the
    /// pixel take the float path itself.
    #[inline]
    fn bins(&self, r8: u8, g8: u8, b8: u8) -> [u16; 3] {
        let max8 = r8.max(g8).max(b8);
        let min8 = r8.min(g8).min(b8);
        let d = i32::from(max8 - min8);
        let value = self.value[usize::from(max8)];
        if d == 0 {
            return [0, 0, value]; // a grey: hue and saturation 0, as hsv_pixel
        }
        // scikit-image's order: the last maximal channel wins (blue over green over red).
        let (hi, lo, offset) = if b8 == max8 {
            (r8, g8, 4)
        } else if g8 == max8 {
            (b8, r8, 2)
        } else {
            (g8, b8, 0)
        };
        let num = offset * d + i32::from(hi) - i32::from(lo);
        let num = if num < 0 { num + 6 * d } else { num };
        let floor = |x: i32, den: i32, inv: f64| -> (i32, bool) {
            // x * inv is within 1e-9 of x / den (x < 2^23): one correction step makes it exact.
            let mut q = (f64::from(x) * inv) as i32;
            let mut rem = x - q * den;
            if rem < 0 {
                q -= 1;
                rem += den;
            } else if rem >= den {
                q += 1;
                rem -= den;
            }
            (q, rem == 0)
        };
        let (hq, h_edge) = floor(self.n_hue * num, 6 * d, self.inv6[d as usize]);
        let (sq, s_edge) = floor(self.n_sat * d, i32::from(max8), self.inv[usize::from(max8)]);
        if h_edge || s_edge {
            let [h, s, v] = hsv_bins(r8, g8, b8, &self.nf, &self.last);
            return [h as u16, s as u16, v as u16];
        }
        [hq.min(self.n_hue - 1) as u16, sq.min(self.n_sat - 1) as u16, value]
    }

    /// [`gray_pixel`] of one 8-bit pixel: the same products, added left to right.
    #[inline]
    fn gray(&self, r8: u8, g8: u8, b8: u8) -> f64 {
        self.gray[0][usize::from(r8)] + self.gray[1][usize::from(g8)] + self.gray[2][usize::from(b8)]
    }
}

/// [`descriptor_2d`] of a checked crop and configuration on `s`'s buffers. One pass over the
/// pixels gives the HSV bins, the grey and the GLCM level (from [`PixelTables`]); then the GLCM
/// properties (from the integer counts) and Canny (on reused buffers) run in a rayon join.
fn descriptor_into(rgb: &RgbImage<'_>, config: &Descriptor2dConfig, s: &mut Scratch) -> Result<Vec<f64>, CoreError> {
    let (h, w) = (rgb.height, rgb.width);
    let n = h * w;
    let bins = config.hsv_bins;
    let mut counts = vec![0u32; bins.len()];
    let (hue, rest) = counts.split_at_mut(bins.hue);
    let (sat, val) = rest.split_at_mut(bins.saturation);
    let n_levels = config.glcm_levels;
    s.gray.resize(n, 0.0);
    s.levels.resize(n, 0);
    let (gray, levels) = (&mut s.gray[..n], &mut s.levels[..n]);
    let tables = PixelTables::new(bins, n_levels);
    let (level_n, level_last) = (tables.nf[3], tables.last[3]);
    // Bins of a block of pixels first, counted after: the arithmetic then has no store to
    // wait on (a flat region hits one count again and again), and the counting no division.
    const BLOCK: usize = 256;
    let mut block_bins = [[0u16; 3]; BLOCK];
    let pixels = rgb.data.chunks(3 * BLOCK).zip(gray.chunks_mut(BLOCK)).zip(levels.chunks_mut(BLOCK));
    for ((px, g_block), l_block) in pixels {
        let m = g_block.len();
        for (((p, bins_out), g_out), l_out) in px.chunks_exact(3).zip(block_bins.iter_mut()).zip(g_block).zip(l_block) {
            *bins_out = tables.bins(p[0], p[1], p[2]);
            let gray = tables.gray(p[0], p[1], p[2]);
            *g_out = gray;
            // 8-bit grey is in [0, 1] (the weights sum to 1), so this is quantize_gray's level
            // (below n_levels <= 256).
            *l_out = bin(gray, level_n, level_last) as u16;
        }
        for [hb, sb, vb] in &block_bins[..m] {
            hue[usize::from(*hb)] += 1;
            sat[usize::from(*sb)] += 1;
            val[usize::from(*vb)] += 1;
        }
    }
    let mut out = Vec::with_capacity(config.dim());
    let scale = 1.0 / n as f64;
    out.extend(counts.into_iter().map(|c| f64::from(c) * scale));

    let Scratch { gray, levels, counts, canny } = s;
    let level_image = LevelImage { height: h, width: w, levels };
    let (distances, angles) = (&config.glcm_distances, &config.glcm_angles_rad);
    let mut glcm = vec![0.0; config.n_glcm()];
    let (_, edges) = rayon::join(
        || {
            count_into(&level_image, distances, angles, n_levels, true, counts);
            properties_from_counts(counts, n_levels, &GlcmProperty::ALL, &mut glcm);
        },
        || -> Result<Vec<f64>, CoreError> {
            canny_into(&GrayImage { height: h, width: w, data: gray }, &config.canny, canny)?;
            Ok(orientation_histogram(&canny.edges, &canny.isobel, &canny.jsobel, config.edge_bins))
        },
    );
    out.extend(glcm);
    out.extend(edges?);
    Ok(out)
}

/// `min(floor(x * n), n - 1)` for `x` in [0, 1] and `n <= 4096`: [`unit_bin`] through an
/// `i32` conversion (one instruction; `usize`'s needs a fix-up sequence).
#[inline]
fn bin(x: f64, n: f64, last: i32) -> usize {
    ((x * n) as i32).min(last) as usize
}

/// The hue, saturation and value bins of one 8-bit pixel, equal to
/// `unit_bin(hsv_pixel(..)[k], bins[k])` (tested on every 8-bit colour): the same arithmetic
/// without branches (a noisy crop's maximal channel is a coin toss, and a mispredicted branch
/// costs more than computing all three cases), the maximal channel found on the integers
/// (the scale to [0, 1] is strictly increasing, so the comparisons agree).
#[inline]
fn hsv_bins(r8: u8, g8: u8, b8: u8, n: &[f64; 4], last: &[i32; 4]) -> [usize; 3] {
    let (r, g, b) = (u8_to_unit(r8), u8_to_unit(g8), u8_to_unit(b8));
    let max8 = r8.max(g8).max(b8);
    let v = u8_to_unit(max8);
    let delta = v - u8_to_unit(r8.min(g8).min(b8));
    // scikit-image's order: the last maximal channel wins (blue over green over red).
    let (blue, green) = (b8 == max8, g8 == max8);
    let num = if blue {
        r - g
    } else if green {
        b - r
    } else {
        g - b
    };
    let offset = if blue {
        4.0
    } else if green {
        2.0
    } else {
        0.0
    };
    // Red adds 0.0 where hsv_pixel adds nothing: only the sign of a zero differs, and both
    // zeros fall in bin 0. A grey (delta 0) divides 0 by 0 here and is replaced below.
    let h = (offset + num / delta) / 6.0;
    let h = if h < 0.0 { h + 1.0 } else { h };
    let sat = delta / v;
    let (h, sat) = if delta == 0.0 { (0.0, 0.0) } else { (h, sat) };
    [bin(h, n[0], last[0]), bin(sat, n[1], last[1]), bin(v, n[2], last[2])]
}

/// [`descriptor_2d`] as first written (separate passes, normalised float GLCMs, the reference
/// Canny), kept as the oracle of the equality test and the bench's baseline.
///
/// # Errors
/// As [`descriptor_2d`].
#[doc(hidden)]
pub fn descriptor_2d_reference(rgb: &RgbImage<'_>, config: &Descriptor2dConfig) -> Result<Vec<f64>, CoreError> {
    use crate::image::canny::canny_reference;
    use crate::image::glcm::{glcm_properties, graycomatrix};
    rgb.validate("rgb")?;
    config.validate()?;
    let (h, w) = (rgb.height, rgb.width);
    let n = h * w;
    let bins = config.hsv_bins;
    let mut counts = vec![0u32; bins.len()];
    let mut gray = Vec::with_capacity(n);
    let (s0, v0) = (bins.hue, bins.hue + bins.saturation);
    for p in rgb.data.chunks_exact(3) {
        let (r, g, b) = (u8_to_unit(p[0]), u8_to_unit(p[1]), u8_to_unit(p[2]));
        let [hh, ss, vv] = hsv_pixel(r, g, b);
        counts[unit_bin(hh, bins.hue)] += 1;
        counts[s0 + unit_bin(ss, bins.saturation)] += 1;
        counts[v0 + unit_bin(vv, bins.value)] += 1;
        gray.push(gray_pixel(r, g, b));
    }
    let mut out = Vec::with_capacity(config.dim());
    let scale = 1.0 / n as f64;
    out.extend(counts.into_iter().map(|c| f64::from(c) * scale));
    let levels = quantize_gray(&gray, config.glcm_levels)?;
    let glcm = graycomatrix(
        &LevelImage { height: h, width: w, levels: &levels },
        &config.glcm_distances,
        &config.glcm_angles_rad,
        config.glcm_levels,
        true,
    )?;
    out.extend(glcm_properties(&glcm.normalized(), glcm.levels, &GlcmProperty::ALL)?);
    let edges = canny_reference(&GrayImage { height: h, width: w, data: &gray }, &config.canny)?;
    out.extend(edge_orientation_histogram(&edges, config.edge_bins)?);
    Ok(out)
}

/// [`descriptor_2d`] of many crops on rayon's pool, in input order (`(crops, dim)` values;
/// each crop is computed alone, so the result is the same for any thread count).
///
/// # Errors
/// The first crop (by index) that fails, renamed `crops[i]`, or a bad configuration.
pub fn descriptors_2d(crops: &[RgbImage<'_>], config: &Descriptor2dConfig) -> Result<Vec<Vec<f64>>, CoreError> {
    use rayon::prelude::*;
    config.validate()?;
    crops
        .par_iter()
        .enumerate()
        .map(|(i, crop)| descriptor_2d(crop, config).map_err(|e| rename(e, &[("rgb", &format!("crops[{i}]"))])))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_layout_is_256_and_named() {
        let c = Descriptor2dConfig::default();
        assert_eq!(c.dim(), DESCRIPTOR_2D_DIM);
        let names = c.names();
        assert_eq!(names.len(), 256);
        assert_eq!(names[0], "hue_b00");
        assert_eq!(names[128], "glcm_contrast_d1_a0");
        assert_eq!(names[129], "glcm_contrast_d1_a45");
        assert_eq!(names[223], "glcm_ASM_d8_a135");
        assert_eq!(names[255], "edge_b31");
    }

    #[test]
    fn a_uniform_crop_has_one_colour_bin_no_texture_and_no_edges() {
        let data: Vec<u8> = std::iter::repeat_n([200u8, 30, 30], 50 * 40).flatten().collect();
        let d = descriptor_2d(&RgbImage { height: 50, width: 40, data: &data }, &Descriptor2dConfig::default())
            .expect("valid");
        assert_eq!(d.len(), 256);
        // Pure-ish red: hue 0 -> bin 0; s = 170/200 = 0.85 -> bin 27; v = 200/255 -> bin 25.
        assert_eq!(d[0], 1.0);
        assert_eq!(d[64 + 27], 1.0);
        assert_eq!(d[96 + 25], 1.0);
        // One grey level: contrast and dissimilarity 0, homogeneity, energy, correlation, ASM 1.
        for (k, want) in [0.0, 0.0, 1.0, 1.0, 1.0, 1.0].into_iter().enumerate() {
            assert!(d[128 + 16 * k..128 + 16 * (k + 1)].iter().all(|&x| (x - want).abs() < 1e-12), "property {k}");
        }
        assert!(d[224..].iter().all(|&x| x == 0.0));
    }

    #[test]
    fn bad_inputs_are_named() {
        let data = [0u8; 12];
        let img = RgbImage { height: 2, width: 2, data: &data };
        let bad = |c: Descriptor2dConfig| descriptor_2d(&img, &c).expect_err("invalid").to_string();
        let d = Descriptor2dConfig::default();
        assert!(bad(Descriptor2dConfig { edge_bins: 0, ..d.clone() }).contains("edge_bins"));
        assert!(bad(Descriptor2dConfig { glcm_levels: 1, ..d.clone() }).contains("glcm_levels"));
        assert!(bad(Descriptor2dConfig { glcm_distances: vec![-1.0], ..d.clone() }).contains("glcm_distances[0]"));
        assert!(bad(Descriptor2dConfig { glcm_angles_rad: vec![], ..d.clone() }).contains("glcm_angles_rad"));
        let empty = RgbImage { height: 0, width: 2, data: &[] };
        assert!(descriptor_2d(&empty, &d).expect_err("empty").to_string().contains("rgb"));
        let short = RgbImage { height: 2, width: 2, data: &data[..11] };
        assert!(descriptor_2d(&short, &d).is_err());
        let batch = descriptors_2d(&[img, empty], &d).expect_err("empty crop").to_string();
        assert!(batch.contains("crops[1]"), "{batch}");
    }

    #[test]
    fn the_fused_descriptor_equals_the_reference() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let c = Descriptor2dConfig::default();
        let small = Descriptor2dConfig {
            hsv_bins: HsvBins { hue: 7, saturation: 3, value: 5 },
            glcm_levels: 8,
            glcm_distances: vec![1.0, 30.0],
            edge_bins: 5,
            ..c.clone()
        };
        // Sizes up and down on one thread's scratch; noisy and blocky crops.
        for (k, (h, w)) in [(1, 1), (2, 3), (60, 45), (8, 90), (120, 100), (3, 3), (60, 45)].into_iter().enumerate() {
            let block: Vec<[u8; 3]> = (0..4).map(|_| [rng.random(), rng.random(), rng.random()]).collect();
            let data: Vec<u8> = (0..h * w)
                .flat_map(|i| {
                    let base = block[(i / w / 7 + i % w / 9) % 4];
                    base.map(|v| if k % 2 == 0 { rng.random() } else { v.saturating_add(rng.random_range(0..8)) })
                })
                .collect();
            let img = RgbImage { height: h, width: w, data: &data };
            for config in [&c, &small] {
                let fast = descriptor_2d(&img, config).expect("valid");
                let want = descriptor_2d_reference(&img, config).expect("valid");
                let glcm = config.hsv_bins.len()..config.hsv_bins.len() + config.n_glcm();
                for (i, (a, b)) in fast.iter().zip(&want).enumerate() {
                    if glcm.contains(&i) {
                        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{h} x {w} value {i}: {a} vs {b}");
                    } else {
                        assert_eq!(a.to_bits(), b.to_bits(), "{h} x {w} value {i}");
                    }
                }
            }
        }
    }

    #[test]
    fn branch_free_hsv_bins_equal_hsv_pixel_on_every_8_bit_colour() {
        for bins in [[64, 32, 32], [4096, 3, 255]] {
            let nf = [bins[0] as f64, bins[1] as f64, bins[2] as f64, 32.0];
            let last = [bins[0] as i32 - 1, bins[1] as i32 - 1, bins[2] as i32 - 1, 31];
            for rgb in 0..1u32 << 24 {
                let [r, g, b] = [(rgb >> 16) as u8, (rgb >> 8) as u8, rgb as u8];
                let want = hsv_pixel(u8_to_unit(r), u8_to_unit(g), u8_to_unit(b));
                let want = [0, 1, 2].map(|k| unit_bin(want[k], bins[k]));
                assert_eq!(hsv_bins(r, g, b, &nf, &last), want, "rgb {r} {g} {b}, bins {bins:?}");
            }
        }
    }

    #[test]
    fn table_bins_and_grey_equal_hsv_pixel_and_gray_pixel_on_every_8_bit_colour() {
        for bins in [[64, 32, 32], [4096, 3, 255], [7, 5, 1], [1, 4096, 64]] {
            let t = PixelTables::new(HsvBins { hue: bins[0], saturation: bins[1], value: bins[2] }, 32);
            for rgb in 0..1u32 << 24 {
                let [r, g, b] = [(rgb >> 16) as u8, (rgb >> 8) as u8, rgb as u8];
                let (rf, gf, bf) = (u8_to_unit(r), u8_to_unit(g), u8_to_unit(b));
                let want = hsv_pixel(rf, gf, bf);
                let want = [0, 1, 2].map(|k| unit_bin(want[k], bins[k]) as u16);
                assert_eq!(t.bins(r, g, b), want, "rgb {r} {g} {b}, bins {bins:?}");
                if bins[0] == 64 {
                    assert_eq!(t.gray(r, g, b).to_bits(), gray_pixel(rf, gf, bf).to_bits(), "rgb {r} {g} {b}");
                }
            }
        }
    }

    #[test]
    fn one_crop_is_bit_identical_on_one_and_two_threads() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let data: Vec<u8> = (0..70 * 90 * 3).map(|_| rng.random::<u8>()).collect();
        let img = RgbImage { height: 70, width: 90, data: &data };
        let c = Descriptor2dConfig::default();
        let run = |n: usize| {
            rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("a pool").install(|| descriptor_2d(&img, &c))
        };
        let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
        assert_eq!(bits(run(1).expect("valid")), bits(run(2).expect("valid")));
    }

    #[test]
    fn batches_are_bit_identical_on_one_and_two_threads() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let data: Vec<Vec<u8>> = (0..6).map(|k| (0..(20 + k) * 30 * 3).map(|_| rng.random::<u8>()).collect()).collect();
        let crops: Vec<RgbImage<'_>> =
            data.iter().enumerate().map(|(k, d)| RgbImage { height: 20 + k, width: 30, data: d }).collect();
        let c = Descriptor2dConfig::default();
        let run = |n: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .expect("a pool")
                .install(|| descriptors_2d(&crops, &c))
        };
        let (one, two) = (run(1).expect("valid"), run(2).expect("valid"));
        let bits = |v: &Vec<Vec<f64>>| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&one), bits(&two));
        assert_eq!(one[3], descriptor_2d(&crops[3], &c).expect("valid"));
    }
}
