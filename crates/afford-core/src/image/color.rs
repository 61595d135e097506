//! RGB to HSV and to grey, as scikit-image's `rgb2hsv` and `rgb2gray` define them, and the HSV
//! colour histogram of seed 002's 2D descriptor.

use crate::error::CoreError;

/// scikit-image's `img_as_float` scale for 8-bit channels: `x * (1 / 255)` (a multiply, as
/// `np.multiply(image, 1.0 / imax)`, so the bits match).
const U8_SCALE: f64 = 1.0 / 255.0;

/// The luma weights of `skimage.color.rgb2gray` (ITU-R BT.709): 0.2125 R + 0.7154 G + 0.0721 B.
pub const GRAY_WEIGHTS: [f64; 3] = [0.2125, 0.7154, 0.0721];

/// `(h, s, v)` of one pixel with channels in [0, 1], each in [0, 1]; hue is a fraction of the
/// turn (0 red, 1/3 green, 2/3 blue), 0 for greys (`s == 0`).
///
/// Ties between maximal channels resolve as scikit-image's (blue over green over red).
#[inline]
#[must_use]
pub fn hsv_pixel(r: f64, g: f64, b: f64) -> [f64; 3] {
    let v = r.max(g).max(b);
    let delta = v - r.min(g).min(b);
    if delta == 0.0 {
        return [0.0, 0.0, v];
    }
    let s = delta / v;
    // scikit-image assigns red, then green, then blue: the last maximal channel wins.
    let h6 = if b == v {
        4.0 + (r - g) / delta
    } else if g == v {
        2.0 + (b - r) / delta
    } else {
        (g - b) / delta
    };
    // numpy's `% 1.0`: h6 / 6 lies in [-1/6, 5/6], where fmod is the identity, so the floored
    // modulo only lifts negatives by one (without fmod's libm call, the hot spot otherwise).
    let h = h6 / 6.0;
    [if h < 0.0 { h + 1.0 } else { h }, s, v]
}

/// Grey of one pixel: `(0.2125 r + 0.7154 g) + 0.0721 b`, left to right.
#[inline]
#[must_use]
pub fn gray_pixel(r: f64, g: f64, b: f64) -> f64 {
    r * GRAY_WEIGHTS[0] + g * GRAY_WEIGHTS[1] + b * GRAY_WEIGHTS[2]
}

/// An 8-bit channel as scikit-image's float: `x * (1 / 255)`.
#[inline]
#[must_use]
pub fn u8_to_unit(x: u8) -> f64 {
    f64::from(x) * U8_SCALE
}

fn check_rgb_len(name: &str, len: usize) -> Result<usize, CoreError> {
    if len == 0 {
        return Err(CoreError::invalid(name, "an empty array", "must hold at least one pixel"));
    }
    if !len.is_multiple_of(3) {
        return Err(CoreError::Shape {
            name: name.into(),
            got: format!("{len} values"),
            expected: "a multiple of 3 (interleaved r, g, b)".into(),
        });
    }
    Ok(len / 3)
}

/// Checks float RGB channels: finite and in [0, 1] (scikit-image's float image range).
fn check_unit_channels(name: &str, rgb: &[f64]) -> Result<(), CoreError> {
    if let Some((i, &x)) = rgb.iter().enumerate().find(|(_, x)| !(0.0..=1.0).contains(*x)) {
        return Err(CoreError::invalid(
            format!("{name}[{}, {}]", i / 3, i % 3),
            x,
            "must be finite and in [0, 1] (float channels)",
        ));
    }
    Ok(())
}

/// HSV of interleaved float RGB pixels (channels in [0, 1]): interleaved `(h, s, v)`, equal to
/// `skimage.color.rgb2hsv` on float64 input.
///
/// # Errors
/// An empty input, a length not divisible by 3, or a channel outside [0, 1] (NaN included).
pub fn rgb_to_hsv(rgb: &[f64]) -> Result<Vec<f64>, CoreError> {
    check_rgb_len("rgb", rgb.len())?;
    check_unit_channels("rgb", rgb)?;
    Ok(rgb.chunks_exact(3).flat_map(|p| hsv_pixel(p[0], p[1], p[2])).collect())
}

/// HSV of interleaved 8-bit RGB pixels, equal to `skimage.color.rgb2hsv` on uint8 input.
///
/// # Errors
/// An empty input or a length not divisible by 3.
pub fn rgb8_to_hsv(rgb: &[u8]) -> Result<Vec<f64>, CoreError> {
    check_rgb_len("rgb", rgb.len())?;
    Ok(rgb.chunks_exact(3).flat_map(|p| hsv_pixel(u8_to_unit(p[0]), u8_to_unit(p[1]), u8_to_unit(p[2]))).collect())
}

/// Grey of interleaved float RGB pixels (channels in [0, 1]), as `skimage.color.rgb2gray`.
///
/// scikit-image multiplies by the weights through a BLAS matrix product, whose rounding
/// depends on the BLAS build; this sums left to right, so the two agree to about 1e-16.
///
/// # Errors
/// As [`rgb_to_hsv`].
pub fn rgb_to_gray(rgb: &[f64]) -> Result<Vec<f64>, CoreError> {
    check_rgb_len("rgb", rgb.len())?;
    check_unit_channels("rgb", rgb)?;
    Ok(rgb.chunks_exact(3).map(|p| gray_pixel(p[0], p[1], p[2])).collect())
}

/// Grey of interleaved 8-bit RGB pixels, as `skimage.color.rgb2gray` on uint8 input.
///
/// # Errors
/// An empty input or a length not divisible by 3.
pub fn rgb8_to_gray(rgb: &[u8]) -> Result<Vec<f64>, CoreError> {
    check_rgb_len("rgb", rgb.len())?;
    Ok(rgb.chunks_exact(3).map(|p| gray_pixel(u8_to_unit(p[0]), u8_to_unit(p[1]), u8_to_unit(p[2]))).collect())
}

/// Bins of the HSV colour histogram: one marginal histogram per channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HsvBins {
    /// Bins of hue over [0, 1) (a full turn).
    pub hue: usize,
    /// Bins of saturation over [0, 1].
    pub saturation: usize,
    /// Bins of value over [0, 1].
    pub value: usize,
}

/// The largest number of bins of one histogram channel.
pub const MAX_BINS: usize = 4096;

impl Default for HsvBins {
    /// 64 hue, 32 saturation and 32 value bins: the 128 colour values of the 256-D descriptor.
    fn default() -> Self {
        HsvBins { hue: 64, saturation: 32, value: 32 }
    }
}

impl HsvBins {
    /// The histogram's length, `hue + saturation + value`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.hue + self.saturation + self.value
    }

    /// Whether every channel has no bin (never true for a validated value).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Checks each count is in `[1, MAX_BINS]`.
    ///
    /// # Errors
    /// `hue_bins`, `saturation_bins` or `value_bins` out of range.
    pub fn validate(&self) -> Result<(), CoreError> {
        for (name, n) in [("hue_bins", self.hue), ("saturation_bins", self.saturation), ("value_bins", self.value)] {
            check_bins(name, n)?;
        }
        Ok(())
    }
}

/// Checks a bin count is in `[1, MAX_BINS]`.
pub(crate) fn check_bins(name: &str, n: usize) -> Result<usize, CoreError> {
    if (1..=MAX_BINS).contains(&n) {
        Ok(n)
    } else {
        Err(CoreError::invalid(name, n, format!("must be in [1, {MAX_BINS}]")))
    }
}

/// The bin of `x` in [0, 1] among `n` equal bins: `min(floor(x * n), n - 1)` (so 1.0 falls in
/// the last bin).
#[inline]
pub(crate) fn unit_bin(x: f64, n: usize) -> usize {
    // x is in [0, 1] here, so the product is a small non-negative number.
    ((x * n as f64) as usize).min(n - 1)
}

/// The HSV colour histogram of interleaved `(h, s, v)` pixels: hue, saturation and value
/// histograms concatenated, each a frequency (it sums to 1 over its channel's bins).
///
/// # Errors
/// Bad bin counts, or `hsv` empty or not a multiple of 3.
pub fn hsv_histogram(hsv: &[f64], bins: &HsvBins) -> Result<Vec<f64>, CoreError> {
    bins.validate()?;
    let n = check_rgb_len("hsv", hsv.len())?;
    let mut counts = vec![0u32; bins.len()];
    let (s0, v0) = (bins.hue, bins.hue + bins.saturation);
    for p in hsv.chunks_exact(3) {
        counts[unit_bin(p[0], bins.hue)] += 1;
        counts[s0 + unit_bin(p[1], bins.saturation)] += 1;
        counts[v0 + unit_bin(p[2], bins.value)] += 1;
    }
    let scale = 1.0 / n as f64;
    Ok(counts.into_iter().map(|c| f64::from(c) * scale).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hsv_of_primaries_and_greys() {
        // Wikipedia's HSL and HSV table (the reference skimage cites).
        let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        assert!(close(hsv_pixel(1.0, 0.0, 0.0), [0.0, 1.0, 1.0]));
        assert!(close(hsv_pixel(0.0, 1.0, 0.0), [1.0 / 3.0, 1.0, 1.0]));
        assert!(close(hsv_pixel(0.0, 0.0, 1.0), [2.0 / 3.0, 1.0, 1.0]));
        assert!(close(hsv_pixel(1.0, 1.0, 0.0), [1.0 / 6.0, 1.0, 1.0]));
        assert!(close(hsv_pixel(1.0, 0.0, 1.0), [5.0 / 6.0, 1.0, 1.0]));
        assert!(close(hsv_pixel(0.5, 0.5, 0.5), [0.0, 0.0, 0.5]));
        // #BFBF3F: hue 60 deg, s 0.667, v 0.75 (Wikipedia's table).
        let p = hsv_pixel(0.75, 0.75, 0.25);
        assert!((p[0] - 1.0 / 6.0).abs() < 1e-12 && (p[1] - 2.0 / 3.0).abs() < 1e-12 && p[2] == 0.75);
    }

    #[test]
    fn histogram_sums_to_one_per_channel_and_rejects_bad_bins() {
        let rgb: Vec<u8> = (0..300u32).map(|i| (i * 37 % 256) as u8).collect();
        let hsv = rgb8_to_hsv(&rgb).expect("valid");
        let bins = HsvBins { hue: 7, saturation: 3, value: 5 };
        let h = hsv_histogram(&hsv, &bins).expect("valid");
        for range in [0..7, 7..10, 10..15] {
            let s: f64 = h[range].iter().sum();
            assert!((s - 1.0).abs() < 1e-12);
        }
        assert!(hsv_histogram(&hsv, &HsvBins { hue: 0, ..bins }).is_err());
        assert!(rgb8_to_hsv(&[]).is_err());
        assert!(rgb_to_hsv(&[0.1, f64::NAN, 0.2]).is_err());
        assert!(rgb_to_gray(&[0.1, 1.5, 0.2]).is_err());
    }
}
