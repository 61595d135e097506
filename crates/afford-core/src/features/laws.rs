//! Laws texture masks (Laws 1980, "texture energy") for the texture histogram of seed 003's
//! patch features ([`super::patches`]).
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

use super::patches::N_TEXTURE_BINS;
use crate::error::CoreError;

/// The eight masks in bin order.
pub const LAWS_MASK_NAMES: [&str; N_TEXTURE_BINS] = ["L5E5", "E5L5", "L5S5", "S5L5", "L5W5", "W5L5", "L5R5", "R5L5"];

/// Taps of Laws' 1-D kernels.
pub const TAPS: usize = 5;

const L5: [f32; TAPS] = [1.0, 4.0, 6.0, 4.0, 1.0];
const E5: [f32; TAPS] = [-1.0, -2.0, 0.0, 2.0, 1.0];
const S5: [f32; TAPS] = [-1.0, 0.0, 2.0, 0.0, -1.0];
const W5: [f32; TAPS] = [-1.0, 2.0, 0.0, -2.0, 1.0];
const R5: [f32; TAPS] = [1.0, -4.0, 6.0, -4.0, 1.0];

/// `(vertical, horizontal)` 1-D kernels of each mask in bin order.
const MASK_FACTORS: [([f32; TAPS], [f32; TAPS]); N_TEXTURE_BINS] =
    [(L5, E5), (E5, L5), (L5, S5), (S5, L5), (L5, W5), (W5, L5), (L5, R5), (R5, L5)];

fn norm(v: &[f32; TAPS]) -> f32 {
    v.iter().map(|a| a * a).sum::<f32>().sqrt()
}

/// The eight 5 x 5 masks in bin order, `mask[i][r][c] = A[r] B[c] / (|A| |B|)`.
pub fn laws_masks() -> [[[f32; TAPS]; TAPS]; N_TEXTURE_BINS] {
    let mut out = [[[0.0; TAPS]; TAPS]; N_TEXTURE_BINS];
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
fn pass(src: &[f32], h: usize, w: usize, k: &[f32; TAPS], vertical: bool) -> Vec<f32> {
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

pub(crate) fn check_grey(grey: &[f32], h: usize, w: usize) -> Result<(), CoreError> {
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

pub(crate) fn responses(grey: &[f32], h: usize, w: usize) -> Vec<Vec<f32>> {
    let level = pass(grey, h, w, &L5, true);
    let mut vertical: Vec<([f32; TAPS], Vec<f32>)> = vec![(L5, level)];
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

/// Per pixel, the bin (`0..N_TEXTURE_BINS`) of the mask with the largest absolute response (ties: lower).
pub fn laws_argmax(grey: &[f32], h: usize, w: usize) -> Result<Vec<u8>, CoreError> {
    check_grey(grey, h, w)?;
    Ok(argmax(&responses(grey, h, w), h * w))
}

pub(crate) fn argmax(planes: &[Vec<f32>], n: usize) -> Vec<u8> {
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

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A deterministic grey image with some structure.
    pub(crate) fn image(h: usize, w: usize) -> Vec<f32> {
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
    fn naive(grey: &[f32], h: usize, w: usize, mask: &[[f32; TAPS]; 5]) -> Vec<f64> {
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
}
