//! The window search and the box histograms of the tracker (see the module doc).

use std::collections::BTreeSet;

use crate::image::RgbImage;
use crate::CoreError;

/// An inclusive pixel rectangle: columns `u0..=u1`, rows `v0..=v1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelBox {
    /// First column.
    pub u0: usize,
    /// First row.
    pub v0: usize,
    /// Last column (inclusive).
    pub u1: usize,
    /// Last row (inclusive).
    pub v1: usize,
}

impl PixelBox {
    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> usize {
        self.u1 - self.u0 + 1
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> usize {
        self.v1 - self.v0 + 1
    }

    fn check(&self, name: &str, image: &RgbImage<'_>) -> Result<(), CoreError> {
        if self.u1 < self.u0 || self.v1 < self.v0 || self.u1 >= image.width || self.v1 >= image.height {
            return Err(CoreError::invalid(
                name,
                format!("({}, {}, {}, {})", self.u0, self.v0, self.u1, self.v1),
                format!("must be a non-empty box inside the {} x {} image", image.width, image.height),
            ));
        }
        Ok(())
    }
}

/// What [`search_window`] searches.
#[derive(Clone, Copy, Debug)]
pub struct WindowSearch<'a> {
    /// The pixels searched (image coordinates).
    pub window: PixelBox,
    /// Box sizes `(width, height)` of the coarse pass, in the order ties are broken.
    pub sizes: &'a [(usize, usize)],
    /// The coarse pass's step between top-left corners (pixels, at least 1).
    pub stride: usize,
    /// The fine pass's scales of the coarse best's width and height (each pair of them), over
    /// every corner within a stride of the coarse best's.
    pub fine_scales: &'a [f64],
}

/// The best box of a [`search_window`] and its score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// The box (image coordinates).
    pub bounds: PixelBox,
    /// Mean likelihood inside the box minus the mean in its ring.
    pub score: f64,
}

/// The colour histograms of [`box_histograms`]: counts per bin.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoxHistograms {
    /// The box's pixels.
    pub inside: Vec<u64>,
    /// The ring's pixels: the box widened by `ring_px` on each side (clipped to the image),
    /// the box left out.
    pub ring: Vec<u64>,
}

/// The colour bin of one RGB pixel with `bins_per_channel = 1 << (8 - shift)` levels per
/// channel.
#[must_use]
#[inline]
pub fn colour_bin(pixel: [u8; 3], shift: u32, bins_per_channel: usize) -> usize {
    let [r, g, b] = pixel.map(|c| usize::from(c >> shift));
    (r * bins_per_channel + g) * bins_per_channel + b
}

fn shift_of(bins_per_channel: usize) -> Result<u32, CoreError> {
    if !(2..=64).contains(&bins_per_channel) || !bins_per_channel.is_power_of_two() {
        return Err(CoreError::invalid("bins_per_channel", bins_per_channel, "must be a power of two in [2, 64]"));
    }
    Ok(8 - bins_per_channel.trailing_zeros())
}

/// A summed-area table with a zero first row and column, `(h + 1) x (w + 1)`, f64.
struct Integral {
    width: usize,
    height: usize,
    sums: Vec<f64>,
}

impl Integral {
    /// The likelihood `lut[bin]` of every pixel of `window`, summed down each column first and
    /// then along each row (numpy's `cumsum(axis=0)` then `cumsum(axis=1)`: the same additions).
    fn of_window(image: &RgbImage<'_>, lut: &[f32], shift: u32, n: usize, window: PixelBox) -> Self {
        let (width, height) = (window.width(), window.height());
        let stride = width + 1;
        let mut sums = vec![0.0_f64; (height + 1) * stride];
        for y in 0..height {
            let row = (window.v0 + y) * image.width + window.u0;
            for x in 0..width {
                let p = (row + x) * 3;
                let px = [image.data[p], image.data[p + 1], image.data[p + 2]];
                let above = sums[y * stride + x + 1];
                sums[(y + 1) * stride + x + 1] = above + f64::from(lut[colour_bin(px, shift, n)]);
            }
        }
        for y in 1..=height {
            let row = &mut sums[y * stride..(y + 1) * stride];
            for x in 2..=width {
                row[x] += row[x - 1];
            }
        }
        Integral { width, height, sums }
    }

    #[inline]
    fn at(&self, y: usize, x: usize) -> f64 {
        self.sums[y * (self.width + 1) + x]
    }

    /// Sum over columns `x0..x1`, rows `y0..y1` (half-open).
    #[inline]
    fn rect(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> f64 {
        self.at(y1, x1) - self.at(y0, x1) - self.at(y1, x0) + self.at(y0, x0)
    }

    /// The inside-minus-ring score of the `w x h` box at top-left `(x, y)`; the ring is half
    /// the box's size (at least 2 px) around it, clipped to the window.
    #[inline]
    fn score(&self, x: usize, y: usize, w: usize, h: usize) -> f64 {
        let inside = self.rect(x, y, x + w, y + h);
        let (px, py) = ((w / 2).max(2), (h / 2).max(2));
        let (ox0, ox1) = (x.saturating_sub(px), (x + w + px).min(self.width));
        let (oy0, oy1) = (y.saturating_sub(py), (y + h + py).min(self.height));
        let outer = self.rect(ox0, oy0, ox1, oy1);
        let ring_area = (ox1 - ox0) * (oy1 - oy0) - w * h;
        let ring = if ring_area > 0 { (outer - inside) / ring_area as f64 } else { 0.0 };
        inside / (w * h) as f64 - ring
    }

    /// The best `(x, y, w, h, score)` over `sizes` and corners on a `stride` grid (or every
    /// corner within `around = (x, y, r)`'s +-r); ties go to the first in (size, y, x) order.
    fn best(
        &self,
        sizes: &[(usize, usize)],
        stride: usize,
        around: Option<(usize, usize, usize)>,
    ) -> Option<(usize, usize, usize, usize, f64)> {
        let mut best: Option<(usize, usize, usize, usize, f64)> = None;
        for &(w, h) in sizes {
            if w > self.width || h > self.height || w == 0 || h == 0 {
                continue;
            }
            let (xs, ys): (Vec<usize>, Vec<usize>) = match around {
                None => {
                    ((0..=self.width - w).step_by(stride).collect(), (0..=self.height - h).step_by(stride).collect())
                }
                Some((cx, cy, r)) => {
                    let xs = cx.saturating_sub(r)..=(self.width - w).min(cx + r);
                    let ys = cy.saturating_sub(r)..=(self.height - h).min(cy + r);
                    (xs.collect(), ys.collect())
                }
            };
            for &y in &ys {
                for &x in &xs {
                    let s = self.score(x, y, w, h);
                    if best.is_none_or(|b| s > b.4) {
                        best = Some((x, y, w, h, s));
                    }
                }
            }
        }
        best
    }
}

/// `round(value)` (ties to even, as Python's) clamped to `[3, limit]`, `limit` winning.
fn scaled_size(value: f64, limit: usize) -> usize {
    let rounded = value.round_ties_even().max(0.0) as usize;
    limit.min(rounded.max(3))
}

/// The tracker's search of one window: each pixel's colour likelihood `lut[bin]` (`lut` has
/// `bins_per_channel^3` entries), its summed-area table, then the box with the highest
/// inside-minus-ring score, first over `search.sizes` on a `search.stride` grid, then at every
/// corner within a stride of that best and at every pair of `search.fine_scales` of its width
/// and height. `None` when no size fits the window.
///
/// # Errors
/// A bad image, `bins_per_channel` not a power of two in [2, 64], a `lut` of the wrong length,
/// a window not inside the image, a zero stride, a non-finite or negative scale.
pub fn search_window(
    image: &RgbImage<'_>,
    lut: &[f32],
    bins_per_channel: usize,
    search: &WindowSearch<'_>,
) -> Result<Option<Candidate>, CoreError> {
    image.validate("rgb")?;
    let shift = shift_of(bins_per_channel)?;
    let bins = bins_per_channel.pow(3);
    if lut.len() != bins {
        return Err(CoreError::Shape {
            name: "lut".into(),
            got: format!("({},)", lut.len()),
            expected: format!("({bins},)"),
        });
    }
    search.window.check("window", image)?;
    if search.stride == 0 {
        return Err(CoreError::invalid("stride", 0, "must be at least 1"));
    }
    if let Some(&s) = search.fine_scales.iter().find(|s| !s.is_finite() || **s < 0.0) {
        return Err(CoreError::invalid("fine_scales", s, "must be finite and non-negative"));
    }
    let integral = Integral::of_window(image, lut, shift, bins_per_channel, search.window);
    let Some(coarse) = integral.best(search.sizes, search.stride, None) else {
        return Ok(None);
    };
    let (bx, by, bw, bh, _) = coarse;
    let fine_sizes: BTreeSet<(usize, usize)> = search
        .fine_scales
        .iter()
        .flat_map(|&sx| {
            search.fine_scales.iter().map(move |&sy| {
                (scaled_size(bw as f64 * sx, integral.width), scaled_size(bh as f64 * sy, integral.height))
            })
        })
        .collect();
    let fine_sizes: Vec<(usize, usize)> = fine_sizes.into_iter().collect();
    let (x, y, w, h, score) = integral.best(&fine_sizes, 1, Some((bx, by, search.stride))).unwrap_or(coarse);
    let (u0, v0) = (search.window.u0 + x, search.window.v0 + y);
    Ok(Some(Candidate { bounds: PixelBox { u0, v0, u1: u0 + w - 1, v1: v0 + h - 1 }, score }))
}

/// The colour histograms of `bounds` and of its ring (`bounds` widened by `ring_px = (px, py)`
/// on each side, clipped to the image, `bounds` left out).
///
/// # Errors
/// A bad image, `bins_per_channel` not a power of two in [2, 64], `bounds` not inside the image.
pub fn box_histograms(
    image: &RgbImage<'_>,
    bounds: PixelBox,
    ring_px: (usize, usize),
    bins_per_channel: usize,
) -> Result<BoxHistograms, CoreError> {
    image.validate("rgb")?;
    let shift = shift_of(bins_per_channel)?;
    bounds.check("box_px", image)?;
    let bins = bins_per_channel.pow(3);
    let mut inside = vec![0_u64; bins];
    let mut ring = vec![0_u64; bins];
    let (u0, u1) = (bounds.u0.saturating_sub(ring_px.0), (bounds.u1 + ring_px.0).min(image.width - 1));
    let (v0, v1) = (bounds.v0.saturating_sub(ring_px.1), (bounds.v1 + ring_px.1).min(image.height - 1));
    for v in v0..=v1 {
        let within_rows = (bounds.v0..=bounds.v1).contains(&v);
        for u in u0..=u1 {
            let p = (v * image.width + u) * 3;
            let bin = colour_bin([image.data[p], image.data[p + 1], image.data[p + 2]], shift, bins_per_channel);
            if within_rows && (bounds.u0..=bounds.u1).contains(&u) {
                inside[bin] += 1;
            } else {
                ring[bin] += 1;
            }
        }
    }
    Ok(BoxHistograms { inside, ring })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `w x h` image: black, with a red `(u0, v0, u1, v1)` rectangle.
    fn picture(w: usize, h: usize, red: PixelBox) -> Vec<u8> {
        let mut data = vec![0_u8; w * h * 3];
        for v in red.v0..=red.v1 {
            for u in red.u0..=red.u1 {
                data[(v * w + u) * 3] = 255;
            }
        }
        data
    }

    /// Red is the object: likelihood 1; every other colour 0.
    fn red_lut(n: usize) -> Vec<f32> {
        let mut lut = vec![0.0_f32; n * n * n];
        lut[colour_bin([255, 0, 0], shift_of(n).expect("valid n"), n)] = 1.0;
        lut
    }

    /// The brute-force score of a box: its pixels' mean likelihood minus the ring's, counting
    /// pixels one by one (no summed-area table).
    fn brute_score(lik: &[f64], width: usize, height: usize, x: usize, y: usize, w: usize, h: usize) -> f64 {
        let (px, py) = ((w / 2).max(2), (h / 2).max(2));
        let (ox0, ox1) = (x.saturating_sub(px), (x + w + px).min(width));
        let (oy0, oy1) = (y.saturating_sub(py), (y + h + py).min(height));
        let (mut inside, mut ring, mut n_ring) = (0.0, 0.0, 0_usize);
        for yy in oy0..oy1 {
            for xx in ox0..ox1 {
                if (x..x + w).contains(&xx) && (y..y + h).contains(&yy) {
                    inside += lik[yy * width + xx];
                } else {
                    ring += lik[yy * width + xx];
                    n_ring += 1;
                }
            }
        }
        inside / (w * h) as f64 - if n_ring > 0 { ring / n_ring as f64 } else { 0.0 }
    }

    #[test]
    fn finds_the_red_rectangle_exactly() -> Result<(), CoreError> {
        let (w, h) = (80, 60);
        let red = PixelBox { u0: 31, v0: 17, u1: 50, v1: 41 };
        let data = picture(w, h, red);
        let image = RgbImage { width: w, height: h, data: &data };
        // Start from a box of the wrong size and place: the coarse pass at stride 4 and three
        // sizes, then the fine pass, must land on the rectangle itself.
        let sizes = [(18, 23), (20, 25)];
        let search = WindowSearch {
            window: PixelBox { u0: 0, v0: 0, u1: w - 1, v1: h - 1 },
            sizes: &sizes,
            stride: 4,
            fine_scales: &[0.9, 1.0, 1.1],
        };
        let found = search_window(&image, &red_lut(8), 8, &search)?.expect("a size fits");
        assert_eq!(found.bounds, red);
        assert_eq!(found.score, 1.0);
        Ok(())
    }

    #[test]
    fn scores_equal_a_brute_force_count() {
        // A textured likelihood: the summed-area table's score of every box equals the pixel
        // by pixel sums (within rounding of a different summation order).
        let (w, h) = (37, 29);
        let data: Vec<u8> = (0..w * h * 3).map(|i| ((i * 7919) % 251) as u8).collect();
        let image = RgbImage { width: w, height: h, data: &data };
        let n = 4;
        let lut: Vec<f32> = (0..n * n * n).map(|i| ((i * 37) % 64) as f32 / 63.0).collect();
        let window = PixelBox { u0: 0, v0: 0, u1: w - 1, v1: h - 1 };
        let integral = Integral::of_window(&image, &lut, shift_of(n).expect("valid n"), n, window);
        let lik: Vec<f64> = (0..w * h)
            .map(|i| f64::from(lut[colour_bin([data[i * 3], data[i * 3 + 1], data[i * 3 + 2]], 6, n)]))
            .collect();
        for (bw, bh) in [(3, 3), (5, 8), (12, 7), (37, 29)] {
            for y in 0..=h - bh {
                for x in 0..=w - bw {
                    let fast = integral.score(x, y, bw, bh);
                    let slow = brute_score(&lik, w, h, x, y, bw, bh);
                    assert!((fast - slow).abs() < 1e-9, "box {x},{y},{bw},{bh}: {fast} vs {slow}");
                }
            }
        }
    }

    #[test]
    fn histograms_count_box_and_ring() -> Result<(), CoreError> {
        let (w, h) = (20, 10);
        let red = PixelBox { u0: 5, v0: 3, u1: 9, v1: 6 };
        let data = picture(w, h, red);
        let image = RgbImage { width: w, height: h, data: &data };
        let hist = box_histograms(&image, red, (3, 10), 8)?;
        let red_bin = colour_bin([255, 0, 0], 5, 8);
        assert_eq!(hist.inside[red_bin], 20);
        assert_eq!(hist.inside.iter().sum::<u64>(), 20);
        // Columns 2..=12, every row (clipped): 110 pixels, 20 of them the box's, none red.
        assert_eq!(hist.ring.iter().sum::<u64>(), 90);
        assert_eq!(hist.ring[0], 90);
        Ok(())
    }

    #[test]
    fn bad_inputs_are_refused() {
        let data = vec![0_u8; 10 * 10 * 3];
        let image = RgbImage { width: 10, height: 10, data: &data };
        let sizes = [(3, 3)];
        let ok = WindowSearch {
            window: PixelBox { u0: 0, v0: 0, u1: 9, v1: 9 },
            sizes: &sizes,
            stride: 1,
            fine_scales: &[1.0],
        };
        assert!(search_window(&image, &red_lut(8), 6, &ok).is_err());
        assert!(search_window(&image, &red_lut(4), 8, &ok).is_err());
        let outside = WindowSearch { window: PixelBox { u0: 0, v0: 0, u1: 10, v1: 9 }, ..ok };
        assert!(search_window(&image, &red_lut(8), 8, &outside).is_err());
        let zero = WindowSearch { stride: 0, ..ok };
        assert!(search_window(&image, &red_lut(8), 8, &zero).is_err());
        assert!(box_histograms(&image, PixelBox { u0: 4, v0: 4, u1: 3, v1: 5 }, (1, 1), 8).is_err());
        let big = [(11, 3)];
        let none = WindowSearch { sizes: &big, ..ok };
        assert_eq!(search_window(&image, &red_lut(8), 8, &none), Ok(None));
    }
}
