//! Canny edges as `skimage.feature.canny` computes them, step for step and operation for
//! operation (so the edge maps are equal, not just close), and the edge-orientation histogram.
//!
//! 1. **Smoothing**: `scipy.ndimage.gaussian_filter(image, sigma, mode, cval, truncate=4)`:
//!    a 1-D kernel `exp(-x^2 / (2 sigma^2))` over `x` in `[-r, r]`, `r = int(4 sigma + 0.5)`,
//!    divided by its (numpy pairwise) sum, correlated along rows (axis 0) then columns (axis 1),
//!    each output `x0 w0 + sum_{k = r..1} (x_{-k} + x_k) w_k` in that order. In `constant` mode
//!    the result is divided by the same filter (same `cval`) applied to an image of ones plus
//!    `f64::EPSILON`
//!    (scikit-image's "bleed-over" correction).
//! 2. **Gradients**: `scipy.ndimage.sobel` (reflect mode) along axis 0 (`isobel`, +down) and
//!    axis 1 (`jsobel`, +right); magnitude `sqrt(i^2 + j^2)`.
//! 3. **Non-maximum suppression** with bilinear interpolation between the two neighbours across
//!    the gradient, keeping magnitudes `>= low_threshold` (rounded to f32, as scikit-image's Cython
//!    signature does), never on the one-pixel image border.
//! 4. **Hysteresis**: 8-connected components of the survivors that hold at least one magnitude
//!    `>= high_threshold`.

use std::f64::consts::PI;

use crate::error::{finite, CoreError};

/// How a filter sees past the image border (scipy.ndimage's modes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BoundaryMode {
    /// `d c b a | a b c d | d c b a` (half-sample symmetric).
    Reflect,
    /// `k k k k | a b c d | k k k k` with `k = cval`.
    Constant,
    /// `a a a a | a b c d | d d d d`.
    Nearest,
    /// `d c b | a b c d | c b a` (whole-sample symmetric).
    Mirror,
    /// `a b c d | a b c d | a b c d`.
    Wrap,
}

impl BoundaryMode {
    /// Every mode, with scipy's name.
    pub const ALL: [(BoundaryMode, &'static str); 5] = [
        (BoundaryMode::Reflect, "reflect"),
        (BoundaryMode::Constant, "constant"),
        (BoundaryMode::Nearest, "nearest"),
        (BoundaryMode::Mirror, "mirror"),
        (BoundaryMode::Wrap, "wrap"),
    ];

    /// scipy's name of the mode.
    #[must_use]
    pub fn name(self) -> &'static str {
        BoundaryMode::ALL.iter().find(|(m, _)| *m == self).map_or("reflect", |(_, n)| n)
    }

    /// The mode of scipy's name.
    ///
    /// # Errors
    /// `mode` names no mode of [`BoundaryMode::ALL`].
    pub fn from_name(mode: &str) -> Result<Self, CoreError> {
        BoundaryMode::ALL.iter().find(|(_, n)| *n == mode).map(|(m, _)| *m).ok_or_else(|| {
            let names: Vec<&str> = BoundaryMode::ALL.iter().map(|(_, n)| *n).collect();
            CoreError::invalid("mode", format!("{mode:?}"), format!("must be one of {names:?}"))
        })
    }

    /// The in-line index that index `i` (possibly outside `[0, n)`) reads, or `None` for the
    /// constant value.
    fn source(self, i: isize, n: usize) -> Option<usize> {
        let n = n as isize;
        if (0..n).contains(&i) {
            return Some(i as usize);
        }
        let j = match self {
            BoundaryMode::Constant => return None,
            BoundaryMode::Nearest => i.clamp(0, n - 1),
            BoundaryMode::Wrap => i.rem_euclid(n),
            BoundaryMode::Reflect => {
                let k = i.rem_euclid(2 * n);
                if k < n {
                    k
                } else {
                    2 * n - 1 - k
                }
            }
            BoundaryMode::Mirror => {
                if n == 1 {
                    0
                } else {
                    let k = i.rem_euclid(2 * n - 2);
                    if k < n {
                        k
                    } else {
                        2 * n - 2 - k
                    }
                }
            }
        };
        Some(j as usize)
    }
}

/// The largest Gaussian radius (`int(truncate * sigma + 0.5)`) accepted.
pub const MAX_GAUSSIAN_RADIUS: usize = 10_000;

/// numpy's pairwise sum (`np.add.reduce` on a contiguous float64 array), so a kernel
/// normalised by it has scipy's bits.
fn pairwise_sum(a: &[f64]) -> f64 {
    let n = a.len();
    if n < 8 {
        let mut s = 0.0;
        for &x in a {
            s += x;
        }
        s
    } else if n <= 128 {
        let mut r = [0.0; 8];
        r.copy_from_slice(&a[..8]);
        let mut i = 8;
        while i < n - n % 8 {
            for j in 0..8 {
                r[j] += a[i + j];
            }
            i += 8;
        }
        let mut s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        while i < n {
            s += a[i];
            i += 1;
        }
        s
    } else {
        let mut half = n / 2;
        half -= half % 8;
        pairwise_sum(&a[..half]) + pairwise_sum(&a[half..])
    }
}

/// The half kernel `w[0..=r]` of scipy's `_gaussian_kernel1d(sigma, 0, r)`, `r = int(truncate *
/// sigma + 0.5)` (the kernel is symmetric: `w[k]` weighs offsets `-k` and `+k`).
///
/// # Errors
/// `sigma` or `truncate` negative or not finite, or a radius above [`MAX_GAUSSIAN_RADIUS`].
pub fn gaussian_kernel(sigma: f64, truncate: f64) -> Result<Vec<f64>, CoreError> {
    finite("sigma", sigma)?;
    finite("truncate", truncate)?;
    if sigma < 0.0 {
        return Err(CoreError::invalid("sigma", sigma, "must be >= 0 (pixels)"));
    }
    if truncate < 0.0 {
        return Err(CoreError::invalid("truncate", truncate, "must be >= 0 (standard deviations)"));
    }
    let radius = truncate * sigma + 0.5;
    if radius > MAX_GAUSSIAN_RADIUS as f64 {
        return Err(CoreError::invalid(
            "sigma",
            sigma,
            format!("gives a kernel radius int(truncate * sigma + 0.5) above {MAX_GAUSSIAN_RADIUS}"),
        ));
    }
    if sigma <= 1e-15 {
        // scipy never builds this kernel (it skips the axis); the identity keeps it finite.
        return Ok(vec![1.0]);
    }
    let r = radius as isize;
    let scale = -0.5 / (sigma * sigma);
    let full: Vec<f64> = (-r..=r).map(|x| (scale * (x * x) as f64).exp()).collect();
    let sum = pairwise_sum(&full);
    Ok(full[r as usize..].iter().map(|&p| p / sum).collect())
}

/// A row-major float image.
#[derive(Clone, Copy, Debug)]
pub struct GrayImage<'a> {
    /// Rows.
    pub height: usize,
    /// Columns.
    pub width: usize,
    /// Row-major values.
    pub data: &'a [f64],
}

impl GrayImage<'_> {
    /// Checks the image is non-empty, matches its size and holds finite values.
    ///
    /// # Errors
    /// A zero size, a length other than `height * width`, or a NaN or infinite value.
    pub fn validate(&self, name: &str) -> Result<(), CoreError> {
        let (h, w) = (self.height, self.width);
        if h == 0 || w == 0 {
            return Err(CoreError::invalid(name, format!("{h} x {w}"), "must have at least one pixel"));
        }
        if self.data.len() != h * w {
            return Err(CoreError::Shape {
                name: name.into(),
                got: format!("{} values", self.data.len()),
                expected: format!("{h} x {w} = {}", h * w),
            });
        }
        if let Some(i) = self.data.iter().position(|x| !x.is_finite()) {
            return Err(CoreError::invalid(format!("{name}[{}, {}]", i / w, i % w), self.data[i], "must be finite"));
        }
        Ok(())
    }
}

/// Symmetric correlation along axis 0 (down the columns): `out[r][c] = x[r][c] w0 + sum_{k =
/// r..1} (x[r-k][c] + x[r+k][c]) w_k`.
fn correlate_axis0(x: &[f64], h: usize, w: usize, half: &[f64], mode: BoundaryMode, cval: f64) -> Vec<f64> {
    let mut out = vec![0.0; h * w];
    correlate_axis0_into(x, h, w, half, mode, cval, &mut Vec::new(), &mut out);
    out
}

/// [`correlate_axis0`] into `out` (`h * w`, every value overwritten); `cval_row` is scratch.
#[allow(clippy::too_many_arguments)] // the filter's parameters plus its two buffers
fn correlate_axis0_into(
    x: &[f64],
    h: usize,
    w: usize,
    half: &[f64],
    mode: BoundaryMode,
    cval: f64,
    cval_row: &mut Vec<f64>,
    out: &mut [f64],
) {
    cval_row.clear();
    cval_row.resize(w, cval);
    let cval_row: &[f64] = cval_row;
    let row = |r: isize| -> &[f64] {
        match mode.source(r, h) {
            Some(s) => &x[s * w..(s + 1) * w],
            None => cval_row,
        }
    };
    for r in 0..h {
        let acc = &mut out[r * w..(r + 1) * w];
        for (a, &v) in acc.iter_mut().zip(&x[r * w..(r + 1) * w]) {
            *a = v * half[0];
        }
        for k in (1..half.len()).rev() {
            let (up, down) = (row(r as isize - k as isize), row((r + k) as isize));
            let wk = half[k];
            for ((a, &u), &d) in acc.iter_mut().zip(up).zip(down) {
                *a += (u + d) * wk;
            }
        }
    }
}

/// A line extended by `pad` values on each side by `mode`.
fn extend_line(line: &[f64], pad: usize, mode: BoundaryMode, cval: f64, buf: &mut Vec<f64>) {
    let n = line.len();
    let outside = |i: isize| mode.source(i, n).map_or(cval, |s| line[s]);
    buf.clear();
    buf.extend((-(pad as isize)..0).map(outside));
    buf.extend_from_slice(line); // every mode reads the line itself inside it
    buf.extend((n as isize..(n + pad) as isize).map(outside));
}

/// Symmetric correlation along axis 1 (along the rows), same order of operations.
fn correlate_axis1(x: &[f64], h: usize, w: usize, half: &[f64], mode: BoundaryMode, cval: f64) -> Vec<f64> {
    let mut out = vec![0.0; h * w];
    correlate_axis1_into(x, h, w, half, mode, cval, &mut Vec::new(), &mut out);
    out
}

/// [`correlate_axis1`] into `out` (`h * w`, every value overwritten); `buf` is scratch.
#[allow(clippy::too_many_arguments)] // the filter's parameters plus its two buffers
fn correlate_axis1_into(
    x: &[f64],
    h: usize,
    w: usize,
    half: &[f64],
    mode: BoundaryMode,
    cval: f64,
    buf: &mut Vec<f64>,
    out: &mut [f64],
) {
    let pad = half.len() - 1;
    for r in 0..h {
        extend_line(&x[r * w..(r + 1) * w], pad, mode, cval, buf);
        let acc = &mut out[r * w..(r + 1) * w];
        for (a, &v) in acc.iter_mut().zip(&buf[pad..pad + w]) {
            *a = v * half[0];
        }
        for k in (1..half.len()).rev() {
            let wk = half[k];
            let (left, right) = (&buf[pad - k..pad - k + w], &buf[pad + k..pad + k + w]);
            for ((a, &l), &rr) in acc.iter_mut().zip(left).zip(right) {
                *a += (l + rr) * wk;
            }
        }
    }
}

/// `scipy.ndimage.gaussian_filter(image, sigma, mode=mode, cval=cval, truncate=truncate)` on
/// a float64 image (sigma <= 1e-15 copies, as scipy skips such axes).
///
/// # Errors
/// A bad image (see [`GrayImage::validate`]), or bad `sigma`, `truncate` or `cval`.
pub fn gaussian_filter(
    image: &GrayImage<'_>,
    sigma: f64,
    mode: BoundaryMode,
    cval: f64,
    truncate: f64,
) -> Result<Vec<f64>, CoreError> {
    image.validate("image")?;
    finite("cval", cval)?;
    let half = gaussian_kernel(sigma, truncate)?;
    Ok(gaussian_with(image, &half, sigma, mode, cval))
}

fn gaussian_with(image: &GrayImage<'_>, half: &[f64], sigma: f64, mode: BoundaryMode, cval: f64) -> Vec<f64> {
    let (h, w) = (image.height, image.width);
    if sigma <= 1e-15 {
        return image.data.to_vec();
    }
    let vertical = correlate_axis0(image.data, h, w, half, mode, cval);
    correlate_axis1(&vertical, h, w, half, mode, cval)
}

/// The constant-mode Gaussian of an image of ones (with the image's `cval`, as scikit-image
/// passes it to both), plus `f64::EPSILON`, computed once
/// per distinct row: after the vertical pass every row is constant, and equal rows filter to
/// equal rows, so only the rows near the top and bottom borders need their own pass.
fn bleed_over(h: usize, w: usize, half: &[f64], sigma: f64, cval: f64) -> Vec<f64> {
    if sigma <= 1e-15 {
        return vec![1.0 + f64::EPSILON; h * w];
    }
    let ones = vec![1.0; h];
    let column = correlate_axis0(&ones, h, 1, half, BoundaryMode::Constant, cval);
    let mut out = vec![0.0; h * w];
    let mut done: Option<(u64, usize)> = None;
    for r in 0..h {
        match done {
            Some((bits, src)) if bits == column[r].to_bits() => {
                out.copy_within(src * w..(src + 1) * w, r * w);
            }
            _ => {
                let line = vec![column[r]; w];
                let row = correlate_axis1(&line, 1, w, half, BoundaryMode::Constant, cval);
                for (o, v) in out[r * w..(r + 1) * w].iter_mut().zip(row) {
                    *o = v + f64::EPSILON;
                }
                done = Some((column[r].to_bits(), r));
            }
        }
    }
    out
}

/// `dst[c] = f(src[c - 1], src[c], src[c + 1])` with reflect mode's neighbours at the ends
/// (`src[-1] = src[0]`, `src[w] = src[w - 1]`).
fn along_row(src: &[f64], dst: &mut [f64], f: impl Fn(f64, f64, f64) -> f64) {
    let w = src.len();
    for (c, d) in dst.iter_mut().enumerate() {
        *d = f(src[c.saturating_sub(1)], src[c], src[(c + 1).min(w - 1)]);
    }
}

/// scipy's `sobel(x, axis=0)` (reflect mode): `[-1, 0, 1]` down the columns, then `[1, 2, 1]`
/// along the rows; and `sobel(x, axis=1)`: the transpose roles.
fn sobel(x: &[f64], h: usize, w: usize) -> (Vec<f64>, Vec<f64>) {
    // Reflect mode at distance 1 repeats the edge row.
    let row = |r: usize| r * w..(r + 1) * w;
    let up = |r: usize| r.saturating_sub(1);
    let down = |r: usize| (r + 1).min(h - 1);
    // Difference kernels: scipy computes x*0 + (x[-1] - x[+1]) * -1, which is x[+1] - x[-1]
    // exactly (up to the sign of a zero, which nothing downstream sees).
    let mut di = vec![0.0; h * w];
    let mut dj = vec![0.0; h * w];
    for r in 0..h {
        let (a, b) = (&x[row(up(r))], &x[row(down(r))]);
        for ((d, &u), &v) in di[row(r)].iter_mut().zip(a).zip(b) {
            *d = v - u;
        }
        along_row(&x[row(r)], &mut dj[row(r)], |l, _, rr| rr - l);
    }
    // Smoothing kernels: x*2 + (x[-1] + x[+1]) * 1, across the difference direction.
    let mut isobel = vec![0.0; h * w];
    let mut jsobel = vec![0.0; h * w];
    for r in 0..h {
        along_row(&di[row(r)], &mut isobel[row(r)], |l, m, rr| m * 2.0 + (l + rr));
        let (a, m, b) = (&dj[row(up(r))], &dj[row(r)], &dj[row(down(r))]);
        for (((d, &u), &mm), &v) in jsobel[row(r)].iter_mut().zip(a).zip(m).zip(b) {
            *d = mm * 2.0 + (u + v);
        }
    }
    (isobel, jsobel)
}

/// The settings of [`canny`]; defaults are scikit-image's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CannyConfig {
    /// Standard deviation of the Gaussian smoothing, pixels (scikit-image: 1.0).
    pub sigma: f64,
    /// Hysteresis low threshold on the gradient magnitude, in image units (0.1).
    pub low_threshold: f64,
    /// Hysteresis high threshold (0.2).
    pub high_threshold: f64,
    /// Border mode of the smoothing (scikit-image: constant).
    pub mode: BoundaryMode,
    /// The constant of [`BoundaryMode::Constant`] (0.0).
    pub cval: f64,
}

impl Default for CannyConfig {
    fn default() -> Self {
        CannyConfig { sigma: 1.0, low_threshold: 0.1, high_threshold: 0.2, mode: BoundaryMode::Constant, cval: 0.0 }
    }
}

impl CannyConfig {
    /// Checks thresholds (finite, >= 0, low <= high), sigma and cval.
    ///
    /// # Errors
    /// The offending parameter, named.
    pub fn validate(&self) -> Result<(), CoreError> {
        finite("sigma", self.sigma)?;
        if self.sigma < 0.0 {
            return Err(CoreError::invalid("sigma", self.sigma, "must be >= 0 (pixels)"));
        }
        for (name, t) in [("low_threshold", self.low_threshold), ("high_threshold", self.high_threshold)] {
            finite(name, t)?;
            if t < 0.0 {
                return Err(CoreError::invalid(name, t, "must be >= 0 (a gradient magnitude)"));
            }
        }
        if self.high_threshold < self.low_threshold {
            return Err(CoreError::invalid(
                "high_threshold",
                self.high_threshold,
                format!("must be >= low_threshold = {}", self.low_threshold),
            ));
        }
        finite("cval", self.cval)?;
        Ok(())
    }
}

/// Canny's result: the edge map and the Sobel gradients it was found on.
#[derive(Clone, Debug, PartialEq)]
pub struct CannyEdges {
    /// Rows.
    pub height: usize,
    /// Columns.
    pub width: usize,
    /// Row-major edge map.
    pub edges: Vec<bool>,
    /// Gradient along axis 0 (rows, positive downwards) of the smoothed image.
    pub isobel: Vec<f64>,
    /// Gradient along axis 1 (columns, positive rightwards).
    pub jsobel: Vec<f64>,
}

/// Canny edges of a float image, equal to `skimage.feature.canny(image, sigma, low_threshold,
/// high_threshold, mode=mode, cval=cval)` on float64 input (thresholds in image units).
///
/// # Errors
/// A bad image or configuration, named.
pub fn canny(image: &GrayImage<'_>, config: &CannyConfig) -> Result<CannyEdges, CoreError> {
    image.validate("image")?;
    config.validate()?;
    let mut s = CannyScratch::default();
    canny_into(image, config, &mut s)?;
    Ok(CannyEdges { height: image.height, width: image.width, edges: s.edges, isobel: s.isobel, jsobel: s.jsobel })
}

/// The buffers of [`canny`]'s passes, one image's worth each, kept between calls so that a
/// thread describing crop after crop allocates (and page-faults) nothing after its first.
#[derive(Debug, Default)]
pub(crate) struct CannyScratch {
    /// The vertical Gaussian pass, then the Sobel column differences.
    vertical: Vec<f64>,
    smoothed: Vec<f64>,
    /// Gradient along axis 0 (rows), as [`CannyEdges::isobel`].
    pub(crate) isobel: Vec<f64>,
    /// Gradient along axis 1 (columns), as [`CannyEdges::jsobel`].
    pub(crate) jsobel: Vec<f64>,
    magnitude: Vec<f64>,
    /// Non-maximum suppression's verdict: 0 dropped, 1 kept, 2 kept and `>= high_threshold`.
    marks: Vec<u8>,
    /// The edge map, as [`CannyEdges::edges`].
    pub(crate) edges: Vec<bool>,
    line: Vec<f64>,
    row: Vec<f64>,
    bleed: Vec<f64>,
    stack: Vec<usize>,
}

/// `v` with length `n`; its values are stale unless it was resized (callers overwrite all).
fn sized<T: Copy + Default>(v: &mut Vec<T>, n: usize) -> &mut [T] {
    if v.len() != n {
        v.clear();
        v.resize(n, T::default());
    }
    v
}

/// [`canny`] of a checked image and configuration into `s` (`s.edges`, `s.isobel`,
/// `s.jsobel`), every step the same operations in the same order as the reference pipeline
/// (so the same bits), on reused buffers: the bleed-over correction is divided in row by row
/// (no image of ones), the Sobel row differences live in one row, NMS writes one byte a pixel.
pub(crate) fn canny_into(image: &GrayImage<'_>, config: &CannyConfig, s: &mut CannyScratch) -> Result<(), CoreError> {
    let (h, w) = (image.height, image.width);
    let n = h * w;
    let half = gaussian_kernel(config.sigma, 4.0)?;
    let constant = config.mode == BoundaryMode::Constant;
    sized(&mut s.smoothed, n);
    if config.sigma <= 1e-15 {
        // scipy skips the axes; the bleed-over image is then 1 + eps everywhere.
        s.smoothed.copy_from_slice(image.data);
        if constant {
            s.smoothed.iter_mut().for_each(|v| *v /= 1.0 + f64::EPSILON);
        }
    } else {
        sized(&mut s.vertical, n);
        correlate_axis0_into(image.data, h, w, &half, config.mode, config.cval, &mut s.row, &mut s.vertical);
        correlate_axis1_into(&s.vertical, h, w, &half, config.mode, config.cval, &mut s.line, &mut s.smoothed);
        if constant {
            divide_bleed_over(&mut s.smoothed, h, w, &half, config.cval, &mut s.bleed, &mut s.line);
        }
    }
    sobel_into(
        &s.smoothed,
        h,
        w,
        &mut s.row,
        sized(&mut s.vertical, n),
        sized(&mut s.isobel, n),
        sized(&mut s.jsobel, n),
    );
    for ((m, &i), &j) in sized(&mut s.magnitude, n).iter_mut().zip(&s.isobel).zip(&s.jsobel) {
        *m = (i * i + j * j).sqrt();
    }
    // scikit-image passes low_threshold through a C float.
    let mut low = f64::from(config.low_threshold as f32);
    if low == 0.0 {
        low = f64::from(1e-14f32);
    }
    s.marks.clear();
    s.marks.resize(n, 0);
    nms_into(&s.isobel, &s.jsobel, &s.magnitude, h, w, low, config.high_threshold, &mut s.marks);
    s.edges.clear();
    s.edges.resize(n, false);
    hysteresis_into(&s.marks, h, w, &mut s.edges, &mut s.stack);
    Ok(())
}

/// Divides each row of the constant-mode smoothed image by the constant-mode Gaussian of an
/// image of ones (same `cval`) plus `f64::EPSILON`: after the vertical pass of the ones every
/// row is constant, so a row's correction is computed only when its constant changes (the
/// rows near the top and bottom borders), from a one-column vertical pass.
#[allow(clippy::too_many_arguments)] // the image, the filter and two reused buffers
fn divide_bleed_over(
    smoothed: &mut [f64],
    h: usize,
    w: usize,
    half: &[f64],
    cval: f64,
    bleed: &mut Vec<f64>,
    line: &mut Vec<f64>,
) {
    let column = correlate_axis0(&vec![1.0; h], h, 1, half, BoundaryMode::Constant, cval);
    let mut ones_row = vec![0.0; w];
    let mut current: Option<u64> = None;
    let bleed = sized(bleed, w);
    for r in 0..h {
        if current != Some(column[r].to_bits()) {
            ones_row.fill(column[r]);
            correlate_axis1_into(&ones_row, 1, w, half, BoundaryMode::Constant, cval, line, bleed);
            bleed.iter_mut().for_each(|b| *b += f64::EPSILON);
            current = Some(column[r].to_bits());
        }
        for (v, &b) in smoothed[r * w..(r + 1) * w].iter_mut().zip(bleed.iter()) {
            *v /= b;
        }
    }
}

/// scipy's `sobel(x, axis=0)` and `sobel(x, axis=1)` (reflect mode) into `isobel` and
/// `jsobel`, as the reference `sobel`: the column differences of a row are used by that row
/// only (one row of scratch, `di`), the row differences by three rows (`dj`, a whole image).
fn sobel_into(
    x: &[f64],
    h: usize,
    w: usize,
    di: &mut Vec<f64>,
    dj: &mut [f64],
    isobel: &mut [f64],
    jsobel: &mut [f64],
) {
    let row = |r: usize| r * w..(r + 1) * w;
    let up = |r: usize| r.saturating_sub(1);
    let down = |r: usize| (r + 1).min(h - 1);
    for r in 0..h {
        along_row(&x[row(r)], &mut dj[row(r)], |l, _, rr| rr - l);
    }
    sized(di, w);
    for r in 0..h {
        // Difference kernels: x[+1] - x[-1] (see the reference `sobel`).
        let (a, b) = (&x[row(up(r))], &x[row(down(r))]);
        for ((d, &u), &v) in di.iter_mut().zip(a).zip(b) {
            *d = v - u;
        }
        along_row(di, &mut isobel[row(r)], |l, m, rr| m * 2.0 + (l + rr));
        let (a, m, b) = (&dj[row(up(r))], &dj[row(r)], &dj[row(down(r))]);
        for (((d, &u), &mm), &v) in jsobel[row(r)].iter_mut().zip(a).zip(m).zip(b) {
            *d = mm * 2.0 + (u + v);
        }
    }
}

/// Non-maximum suppression as the reference `non_maximum_suppression`, writing `marks`
/// (zeroed by the caller): 1 where a magnitude `>= low` is kept, 2 where it is also `>= high`.
#[allow(clippy::too_many_arguments)] // gradients, magnitude, size, thresholds and the output
fn nms_into(isobel: &[f64], jsobel: &[f64], mag: &[f64], h: usize, w: usize, low: f64, high: f64, marks: &mut [u8]) {
    if h < 3 || w < 3 {
        return;
    }
    for x in 1..h - 1 {
        let (above, here, below) = (&mag[(x - 1) * w..x * w], &mag[x * w..(x + 1) * w], &mag[(x + 1) * w..(x + 2) * w]);
        let (gis, gjs) = (&isobel[x * w..(x + 1) * w], &jsobel[x * w..(x + 1) * w]);
        let out = &mut marks[x * w..(x + 1) * w];
        for y in 1..w - 1 {
            let m = here[y];
            // Most pixels are below the low threshold: skipping them is the cheap branch.
            if m < low {
                continue;
            }
            // The reference's four cases as selects: an edge's gradient direction is a coin
            // toss between them, and a mispredicted branch costs more than a select.
            let (gi, gj) = (gis[y], gjs[y]);
            let same_sign = (gi <= 0.0) == (gj <= 0.0);
            let (ai, aj) = (gi.abs(), gj.abs());
            // Interpolating between the row above / below (reference cases 1 and 4) or the
            // columns left / right (2 and 3); a tie goes to 2 with equal signs, else to 4.
            let across_rows = if same_sign { ai > aj } else { ai >= aj };
            let wgt = if across_rows { aj / ai } else { ai / aj };
            let (n12, n22) = if same_sign { (below[y + 1], above[y - 1]) } else { (above[y + 1], below[y - 1]) };
            let (n11, n21) = if across_rows {
                if same_sign {
                    (below[y], above[y])
                } else {
                    (above[y], below[y])
                }
            } else {
                (here[y + 1], here[y - 1])
            };
            let keep = n12 * wgt + n11 * (1.0 - wgt) <= m && n22 * wgt + n21 * (1.0 - wgt) <= m;
            out[y] = u8::from(keep) * (1 + u8::from(m >= high));
        }
    }
}

/// Hysteresis on NMS marks: the 8-connected components of kept pixels that hold a strong
/// one, as the reference `hysteresis` (`edges` all false on entry).
fn hysteresis_into(marks: &[u8], h: usize, w: usize, edges: &mut [bool], stack: &mut Vec<usize>) {
    stack.clear();
    for (i, &m) in marks.iter().enumerate() {
        if m == 2 && !edges[i] {
            edges[i] = true;
            stack.push(i);
            while let Some(p) = stack.pop() {
                let (r, c) = (p / w, p % w);
                for nr in r.saturating_sub(1)..(r + 2).min(h) {
                    for nc in c.saturating_sub(1)..(c + 2).min(w) {
                        let q = nr * w + nc;
                        if marks[q] != 0 && !edges[q] {
                            edges[q] = true;
                            stack.push(q);
                        }
                    }
                }
            }
        }
    }
}

/// [`canny`] as first written (a fresh buffer per pass, a whole bleed-over image), kept as the
/// oracle of the equality test and the bench's baseline.
///
/// # Errors
/// As [`canny`].
#[doc(hidden)]
pub fn canny_reference(image: &GrayImage<'_>, config: &CannyConfig) -> Result<CannyEdges, CoreError> {
    image.validate("image")?;
    config.validate()?;
    let (h, w) = (image.height, image.width);
    let half = gaussian_kernel(config.sigma, 4.0)?;
    let mut smoothed = gaussian_with(image, &half, config.sigma, config.mode, config.cval);
    if config.mode == BoundaryMode::Constant {
        for (s, b) in smoothed.iter_mut().zip(bleed_over(h, w, &half, config.sigma, config.cval)) {
            *s /= b;
        }
    }
    let (isobel, jsobel) = sobel(&smoothed, h, w);
    let magnitude: Vec<f64> = isobel.iter().zip(&jsobel).map(|(i, j)| (i * i + j * j).sqrt()).collect();
    let mut low = f64::from(config.low_threshold as f32);
    if low == 0.0 {
        low = f64::from(1e-14f32);
    }
    let kept = non_maximum_suppression(&isobel, &jsobel, &magnitude, h, w, low);
    let edges = hysteresis(&kept, h, w, config.high_threshold);
    Ok(CannyEdges { height: h, width: w, edges, isobel, jsobel })
}

/// Magnitudes that are local maxima across the gradient and `>= low`; 0 elsewhere and on the
/// border.
fn non_maximum_suppression(isobel: &[f64], jsobel: &[f64], mag: &[f64], h: usize, w: usize, low: f64) -> Vec<f64> {
    let mut out = vec![0.0; h * w];
    if h < 3 || w < 3 {
        return out;
    }
    let at = |r: usize, c: usize| mag[r * w + c];
    for x in 1..h - 1 {
        for y in 1..w - 1 {
            let m = at(x, y);
            // Magnitudes of a validated (finite) image are finite: no NaN to keep out.
            if m < low {
                continue;
            }
            let (gi, gj) = (isobel[x * w + y], jsobel[x * w + y]);
            let (down, left) = (gi <= 0.0, gj <= 0.0);
            let (up, right) = (!down, !left);
            let same_sign = (up && right) || (down && left);
            let (ai, aj) = (gi.abs(), gj.abs());
            // The two neighbour pairs straddling the gradient direction, and the weight of the
            // diagonal one (scikit-image's case analysis).
            let (wgt, n11, n12, n21, n22) = if same_sign {
                if ai > aj {
                    (aj / ai, at(x + 1, y), at(x + 1, y + 1), at(x - 1, y), at(x - 1, y - 1))
                } else {
                    (ai / aj, at(x, y + 1), at(x + 1, y + 1), at(x, y - 1), at(x - 1, y - 1))
                }
            } else if ai < aj {
                (ai / aj, at(x, y + 1), at(x - 1, y + 1), at(x, y - 1), at(x + 1, y - 1))
            } else {
                (aj / ai, at(x - 1, y), at(x - 1, y + 1), at(x + 1, y), at(x + 1, y - 1))
            };
            if n12 * wgt + n11 * (1.0 - wgt) <= m && n22 * wgt + n21 * (1.0 - wgt) <= m {
                out[x * w + y] = m;
            }
        }
    }
    out
}

/// Pixels of 8-connected components of `kept > 0` that hold a value `>= high`.
fn hysteresis(kept: &[f64], h: usize, w: usize, high: f64) -> Vec<bool> {
    let mut edges = vec![false; h * w];
    let mut stack: Vec<usize> = Vec::new();
    for (i, &m) in kept.iter().enumerate() {
        if m > 0.0 && m >= high && !edges[i] {
            edges[i] = true;
            stack.push(i);
            while let Some(p) = stack.pop() {
                let (r, c) = (p / w, p % w);
                for nr in r.saturating_sub(1)..(r + 2).min(h) {
                    for nc in c.saturating_sub(1)..(c + 2).min(w) {
                        let q = nr * w + nc;
                        if kept[q] > 0.0 && !edges[q] {
                            edges[q] = true;
                            stack.push(q);
                        }
                    }
                }
            }
        }
    }
    edges
}

/// The histogram of edge orientations: at each edge pixel the gradient angle
/// `atan2(isobel, jsobel)` (radians, image axes: x right, y down) folded into `[0, pi)` (an edge
/// and its opposite polarity are one orientation), in `bins` equal bins
/// `min(floor(theta / pi * bins), bins - 1)`, as frequencies over the edge pixels (all zero
/// when there is no edge).
///
/// # Errors
/// `bins` outside `[1, 4096]`.
pub fn edge_orientation_histogram(edges: &CannyEdges, bins: usize) -> Result<Vec<f64>, CoreError> {
    crate::image::color::check_bins("edge_bins", bins)?;
    Ok(orientation_histogram(&edges.edges, &edges.isobel, &edges.jsobel, bins))
}

/// [`edge_orientation_histogram`] of an edge map and its gradients (`bins` checked).
pub(crate) fn orientation_histogram(edges: &[bool], isobel: &[f64], jsobel: &[f64], bins: usize) -> Vec<f64> {
    let mut counts = vec![0u32; bins];
    let mut n = 0u32;
    for (i, _) in edges.iter().enumerate().filter(|(_, e)| **e) {
        let theta = isobel[i].atan2(jsobel[i]).rem_euclid(PI);
        let bin = ((theta / PI * bins as f64) as usize).min(bins - 1);
        counts[bin] += 1;
        n += 1;
    }
    let scale = if n == 0 { 0.0 } else { 1.0 / f64::from(n) };
    counts.into_iter().map(|c| f64::from(c) * scale).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_is_normalised_and_matches_the_closed_form() {
        let half = gaussian_kernel(1.0, 4.0).expect("valid");
        assert_eq!(half.len(), 5);
        let total = half[0] + 2.0 * half[1..].iter().sum::<f64>();
        assert!((total - 1.0).abs() < 1e-15);
        // w1 / w0 = exp(-1/2) for sigma 1.
        assert!((half[1] / half[0] - (-0.5f64).exp()).abs() < 1e-15);
        assert!(gaussian_kernel(-1.0, 4.0).is_err());
    }

    #[test]
    fn boundary_modes_as_scipy_draws_them() {
        // scipy's pictures for a line a b c d (indices 0..4), eight values each side.
        let pattern = |m: BoundaryMode| -> Vec<usize> { (-8..12).map(|i| m.source(i, 4).unwrap_or(99)).collect() };
        assert_eq!(pattern(BoundaryMode::Reflect), [0, 1, 2, 3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0, 1, 2, 3]);
        assert_eq!(pattern(BoundaryMode::Mirror), [2, 1, 0, 1, 2, 3, 2, 1, 0, 1, 2, 3, 2, 1, 0, 1, 2, 3, 2, 1]);
        assert_eq!(pattern(BoundaryMode::Wrap), [0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3]);
        assert_eq!(pattern(BoundaryMode::Nearest)[..9], [0, 0, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(pattern(BoundaryMode::Constant)[7..9], [99, 0]);
    }

    #[test]
    fn a_step_edge_is_one_vertical_line() {
        // A dark left half and a bright right half: the edge is the column pair at the step,
        // and NMS keeps the columns where the magnitude peaks (a brute-force check below).
        let (h, w) = (20, 20);
        let data: Vec<f64> = (0..h * w).map(|i| if i % w >= 10 { 1.0 } else { 0.0 }).collect();
        let img = GrayImage { height: h, width: w, data: &data };
        let e = canny(&img, &CannyConfig::default()).expect("valid");
        let cols: std::collections::BTreeSet<usize> = (0..h * w).filter(|&i| e.edges[i]).map(|i| i % w).collect();
        assert!(cols.iter().all(|c| *c == 9 || *c == 10), "{cols:?}");
        // Every interior row has an edge pixel; the border row never does.
        for r in 1..h - 1 {
            assert!((0..w).any(|c| e.edges[r * w + c]), "row {r}");
        }
        assert!((0..w).all(|c| !e.edges[c]));
        let hist = edge_orientation_histogram(&e, 8).expect("valid");
        // Gradient points right (+x): angle 0, bin 0, or just below pi (bin 7, the same
        // orientation) where rounding leaves a tiny negative vertical gradient.
        assert!((hist[0] + hist[7] - 1.0).abs() < 1e-12, "{hist:?}");
    }

    #[test]
    fn the_buffered_pipeline_has_the_reference_bits() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        // One scratch for every image, sizes changing up and down: stale buffers must not leak.
        let mut scratch = CannyScratch::default();
        let sizes = [(1, 1), (2, 3), (3, 3), (40, 33), (5, 60), (64, 64), (17, 2), (40, 33)];
        for (k, &(h, w)) in sizes.iter().enumerate() {
            let smooth = k % 2 == 0;
            let data: Vec<f64> = (0..h * w)
                .map(|i| {
                    if smooth {
                        ((i % w) as f64 / w as f64 + rng.random_range(0.0..0.05)).min(1.0)
                    } else {
                        rng.random::<f64>()
                    }
                })
                .collect();
            let img = GrayImage { height: h, width: w, data: &data };
            for (mode, _) in BoundaryMode::ALL {
                for sigma in [0.0, 1.0, 2.5] {
                    let c = CannyConfig { sigma, mode, cval: 0.25, low_threshold: 0.05, high_threshold: 0.1 };
                    let want = canny_reference(&img, &c).expect("valid");
                    canny_into(&img, &c, &mut scratch).expect("valid");
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(scratch.edges, want.edges, "{h} x {w} {mode:?} sigma {sigma}");
                    assert_eq!(bits(&scratch.isobel), bits(&want.isobel), "{h} x {w} {mode:?} sigma {sigma}");
                    assert_eq!(bits(&scratch.jsobel), bits(&want.jsobel), "{h} x {w} {mode:?} sigma {sigma}");
                    assert_eq!(canny(&img, &c).expect("valid"), want);
                }
            }
        }
    }

    #[test]
    fn bad_settings_are_named() {
        let data = [0.0; 9];
        let img = GrayImage { height: 3, width: 3, data: &data };
        let bad = |c: CannyConfig| canny(&img, &c).expect_err("invalid").to_string();
        let d = CannyConfig::default();
        assert!(bad(CannyConfig { sigma: f64::NAN, ..d }).contains("sigma"));
        assert!(bad(CannyConfig { low_threshold: 0.5, high_threshold: 0.2, ..d }).contains("high_threshold"));
        assert!(bad(CannyConfig { low_threshold: -0.1, ..d }).contains("low_threshold"));
        let empty = GrayImage { height: 0, width: 3, data: &[] };
        assert!(canny(&empty, &d).is_err());
        let nan = [f64::NAN; 9];
        assert!(canny(&GrayImage { height: 3, width: 3, data: &nan }, &d)
            .expect_err("nan")
            .to_string()
            .contains("image[0, 0]"));
    }
}
