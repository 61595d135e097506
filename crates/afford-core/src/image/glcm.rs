//! Grey-level co-occurrence matrices and their texture properties, as scikit-image's
//! `graycomatrix` and `graycoprops` define them.
//!
//! A pair is a pixel `(r, c)` and its neighbour `(r + dr, c + dc)` with
//! `dr = round(sin(angle) * distance)`, `dc = round(cos(angle) * distance)` (rows grow
//! downwards, so angle pi/2 pairs a pixel with the one *below* it; rounding half away from zero,
//! as scikit-image's Cython `round`). `P[i, j]` counts pairs whose first pixel is level `i` and
//! second level `j`; `symmetric` adds the transpose.

use crate::error::{finite, CoreError};

/// The largest `levels` accepted (the matrices hold `levels^2` counts each).
pub const MAX_LEVELS: usize = 65_536;
/// The largest number of counts of all matrices together (`levels^2 * distances * angles`).
pub const MAX_GLCM_ENTRIES: usize = 1 << 27;

/// A texture property of a normalised co-occurrence matrix `P` (scikit-image's definitions).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GlcmProperty {
    /// `sum P[i,j] (i-j)^2`.
    Contrast,
    /// `sum P[i,j] |i-j|`.
    Dissimilarity,
    /// `sum P[i,j] / (1 + (i-j)^2)`.
    Homogeneity,
    /// `sqrt(ASM)`.
    Energy,
    /// `sum P[i,j] (i-mu_i)(j-mu_j) / (sigma_i sigma_j)`; 1 where either sigma is below 1e-15.
    Correlation,
    /// The angular second moment `sum P[i,j]^2`.
    Asm,
}

impl GlcmProperty {
    /// Every property, in the order of the 2D descriptor.
    pub const ALL: [GlcmProperty; 6] = [
        GlcmProperty::Contrast,
        GlcmProperty::Dissimilarity,
        GlcmProperty::Homogeneity,
        GlcmProperty::Energy,
        GlcmProperty::Correlation,
        GlcmProperty::Asm,
    ];

    /// scikit-image's name of the property (`"contrast"`, ..., `"ASM"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            GlcmProperty::Contrast => "contrast",
            GlcmProperty::Dissimilarity => "dissimilarity",
            GlcmProperty::Homogeneity => "homogeneity",
            GlcmProperty::Energy => "energy",
            GlcmProperty::Correlation => "correlation",
            GlcmProperty::Asm => "ASM",
        }
    }

    /// The property of scikit-image's name.
    ///
    /// # Errors
    /// `prop` names no property of [`GlcmProperty::ALL`].
    pub fn from_name(prop: &str) -> Result<Self, CoreError> {
        GlcmProperty::ALL.into_iter().find(|p| p.name() == prop).ok_or_else(|| {
            let names: Vec<&str> = GlcmProperty::ALL.iter().map(|p| p.name()).collect();
            CoreError::invalid("prop", format!("{prop:?}"), format!("must be one of {names:?}"))
        })
    }
}

/// A grey-level image: `levels[r * width + c]` in `[0, n_levels)`.
#[derive(Clone, Copy, Debug)]
pub struct LevelImage<'a> {
    /// Rows.
    pub height: usize,
    /// Columns.
    pub width: usize,
    /// Row-major levels.
    pub levels: &'a [u16],
}

/// Co-occurrence counts of one image for every `(distance, angle)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Glcm {
    /// Grey levels (each matrix is `levels x levels`).
    pub levels: usize,
    /// Number of distances.
    pub n_distances: usize,
    /// Number of angles.
    pub n_angles: usize,
    /// Counts in `(distance, angle, i, j)` order: matrix `d * n_angles + a` starts at
    /// `(d * n_angles + a) * levels^2`. (scikit-image's array is `(i, j, d, a)`.)
    pub counts: Vec<u32>,
}

/// The row and column offset of a `(distance, angle)` pair.
#[must_use]
pub fn glcm_offset(distance: f64, angle_rad: f64) -> (isize, isize) {
    // scikit-image's Cython round: add or subtract one half, then truncate.
    let round = |x: f64| if x > 0.0 { (x + 0.5) as isize } else { (x - 0.5) as isize };
    (round(angle_rad.sin() * distance), round(angle_rad.cos() * distance))
}

/// Checks distances and angles (non-empty, finite, distances >= 0) and the matrix size.
pub(crate) fn check_glcm_args(distances: &[f64], angles_rad: &[f64], levels: usize) -> Result<(), CoreError> {
    if distances.is_empty() {
        return Err(CoreError::invalid("distances", "[]", "must hold at least one distance"));
    }
    if angles_rad.is_empty() {
        return Err(CoreError::invalid("angles", "[]", "must hold at least one angle"));
    }
    for (i, &d) in distances.iter().enumerate() {
        finite(&format!("distances[{i}]"), d)?;
        if d < 0.0 {
            return Err(CoreError::invalid(format!("distances[{i}]"), d, "must be >= 0 (pixels)"));
        }
    }
    for (i, &a) in angles_rad.iter().enumerate() {
        finite(&format!("angles[{i}]"), a)?;
    }
    if !(1..=MAX_LEVELS).contains(&levels) {
        return Err(CoreError::invalid("levels", levels, format!("must be in [1, {MAX_LEVELS}]")));
    }
    let entries = (levels * levels).saturating_mul(distances.len()).saturating_mul(angles_rad.len());
    if entries > MAX_GLCM_ENTRIES {
        return Err(CoreError::invalid(
            "levels",
            levels,
            format!("levels^2 * distances * angles = {entries} counts, more than {MAX_GLCM_ENTRIES}"),
        ));
    }
    Ok(())
}

/// The co-occurrence matrices of `image` for every `(distance, angle)`, equal to
/// `skimage.feature.graycomatrix(image, distances, angles, levels, symmetric)` (counts, not
/// normed; see [`Glcm::normalized`]).
///
/// # Errors
/// An empty image, a level `>= levels`, or bad distances, angles or levels.
pub fn graycomatrix(
    image: &LevelImage<'_>,
    distances: &[f64],
    angles_rad: &[f64],
    levels: usize,
    symmetric: bool,
) -> Result<Glcm, CoreError> {
    check_glcm_args(distances, angles_rad, levels)?;
    let (h, w) = (image.height, image.width);
    if h == 0 || w == 0 {
        return Err(CoreError::invalid("image", format!("{h} x {w}"), "must have at least one pixel"));
    }
    if image.levels.len() != h * w {
        return Err(CoreError::Shape {
            name: "image".into(),
            got: format!("{} values", image.levels.len()),
            expected: format!("{h} x {w} = {}", h * w),
        });
    }
    if let Some(&max) = image.levels.iter().max() {
        if usize::from(max) >= levels {
            return Err(CoreError::invalid(
                "image",
                format!("a level {max}"),
                format!("must be smaller than levels = {levels}"),
            ));
        }
    }
    let mut counts = Vec::new();
    count_into(image, distances, angles_rad, levels, symmetric, &mut counts);
    Ok(Glcm { levels, n_distances: distances.len(), n_angles: angles_rad.len(), counts })
}

/// The counts of [`graycomatrix`] (arguments already checked) into `counts` (a reused buffer,
/// resized here). Each distinct `(row, column)` offset is counted once (seed 002's distances 2
/// and 1 round to the same offset at 45 and 135 degrees) and copied to the matrices that share
/// it; the offsets run on rayon's pool, each into its own matrix with its own scratch, so the
/// counts are the same for any thread count.
pub(crate) fn count_into(
    image: &LevelImage<'_>,
    distances: &[f64],
    angles_rad: &[f64],
    levels: usize,
    symmetric: bool,
    counts: &mut Vec<u32>,
) {
    use rayon::prelude::*;
    let l2 = levels * levels;
    let offsets: Vec<(isize, isize)> =
        distances.iter().flat_map(|&d| angles_rad.iter().map(move |&a| glcm_offset(d, a))).collect();
    // The first matrix of each offset counts; the others copy it.
    let first: Vec<usize> = offsets.iter().map(|o| offsets.iter().position(|p| p == o).unwrap_or(0)).collect();
    counts.clear();
    counts.resize(l2 * offsets.len(), 0);
    counts.par_chunks_mut(l2).enumerate().filter(|(m, _)| first[*m] == *m).for_each_init(
        Vec::new,
        |tables, (m, out)| {
            count_pairs(image, offsets[m], levels, out, tables);
            if symmetric {
                symmetrize(out, levels);
            }
        },
    );
    for (m, &f) in first.iter().enumerate() {
        if f != m {
            counts.copy_within(f * l2..(f + 1) * l2, m * l2);
        }
    }
}

/// Sub-tables the counting loop rotates through when a matrix is small enough: consecutive
/// pixels of a smooth image hit the same count, and one table would make every increment wait
/// for the last (a store-to-load chain); four independent tables, summed after, do not.
const LANES: usize = 4;

/// Adds the pairs of one offset into `out` (`levels x levels`).
fn count_pairs(
    image: &LevelImage<'_>,
    (dr, dc): (isize, isize),
    levels: usize,
    out: &mut [u32],
    tables: &mut Vec<u32>,
) {
    let (h, w) = (image.height as isize, image.width as isize);
    let (r0, r1) = (0.max(-dr), h.min(h - dr));
    let (c0, c1) = (0.max(-dc), w.min(w - dc));
    if r0 >= r1 || c0 >= c1 {
        return;
    }
    let n = (c1 - c0) as usize;
    let l2 = levels * levels;
    let rows = (r0..r1).map(|r| {
        let first = (r * w + c0) as usize;
        let second = ((r + dr) * w + c0 + dc) as usize;
        (&image.levels[first..first + n], &image.levels[second..second + n])
    });
    if levels > 256 {
        for (a, b) in rows {
            for (&i, &j) in a.iter().zip(b) {
                out[usize::from(i) * levels + usize::from(j)] += 1;
            }
        }
        return;
    }
    tables.clear();
    tables.resize(LANES * l2, 0);
    for (a, b) in rows {
        let mut pairs = a.chunks_exact(LANES).zip(b.chunks_exact(LANES));
        for (qa, qb) in &mut pairs {
            for k in 0..LANES {
                tables[k * l2 + usize::from(qa[k]) * levels + usize::from(qb[k])] += 1;
            }
        }
        let done = n - n % LANES;
        for (&i, &j) in a[done..].iter().zip(&b[done..]) {
            tables[usize::from(i) * levels + usize::from(j)] += 1;
        }
    }
    for (k, o) in out.iter_mut().enumerate() {
        *o += (0..LANES).map(|t| tables[t * l2 + k]).sum::<u32>();
    }
}

/// `P + P^T` in place.
fn symmetrize(p: &mut [u32], levels: usize) {
    for i in 0..levels {
        p[i * levels + i] *= 2;
        for j in i + 1..levels {
            let s = p[i * levels + j] + p[j * levels + i];
            p[i * levels + j] = s;
            p[j * levels + i] = s;
        }
    }
}

impl Glcm {
    /// Each matrix divided by its sum (an empty matrix stays zero), as `normed=True`.
    #[must_use]
    pub fn normalized(&self) -> Vec<f64> {
        let l2 = self.levels * self.levels;
        let mut out = Vec::with_capacity(self.counts.len());
        for m in self.counts.chunks_exact(l2) {
            let sum: u64 = m.iter().map(|&c| u64::from(c)).sum();
            let sum = if sum == 0 { 1.0 } else { sum as f64 };
            out.extend(m.iter().map(|&c| f64::from(c) / sum));
        }
        out
    }

    /// The properties `props` of every matrix, in `(property, distance, angle)` order, as
    /// `graycoprops`.
    ///
    /// # Errors
    /// None for a matrix built by [`graycomatrix`]; the `Result` is [`glcm_properties`]'.
    pub fn properties(&self, props: &[GlcmProperty]) -> Result<Vec<f64>, CoreError> {
        let mut out = vec![0.0; props.len() * self.n_distances * self.n_angles];
        properties_from_counts(&self.counts, self.levels, props, &mut out);
        Ok(out)
    }
}

/// The properties `props` of count matrices (`levels x levels` each, one after another) into
/// `out`, in `(property, matrix)` order: [`glcm_properties`] of the normalised matrices, from
/// exact integer sums (each property is a sum over cells, so it needs the cell counts, not a
/// normalised float copy: `sum c (i-j)^2`, `sum c |i-j|`, the counts per `|i-j|`, `sum c^2`,
/// and the marginal moments), divided by the total once at the end. scikit-image sums the
/// normalised floats, so the two differ by rounding only (about 1e-16 relative), and the
/// correlation's variances and covariance are exact here where a float sum cancels.
pub(crate) fn properties_from_counts(counts: &[u32], levels: usize, props: &[GlcmProperty], out: &mut [f64]) {
    let l2 = levels * levels;
    let n_matrices = counts.len() / l2;
    let mut by_diff = vec![0u64; levels];
    let mut rows = vec![0u64; levels];
    let mut cols = vec![0u64; levels];
    for (k, m) in counts.chunks_exact(l2).enumerate() {
        by_diff.fill(0);
        rows.fill(0);
        cols.fill(0);
        let (mut sq, mut cross) = (0u128, 0u128);
        for (i, row) in m.chunks_exact(levels).enumerate() {
            let mut row_sum = 0u64;
            let mut row_cross = 0u64;
            for (j, &c) in row.iter().enumerate() {
                if c == 0 {
                    continue;
                }
                let c = u64::from(c);
                by_diff[i.abs_diff(j)] += c;
                row_sum += c;
                cols[j] += c;
                row_cross += c * j as u64;
                sq += u128::from(c) * u128::from(c);
            }
            rows[i] = row_sum;
            cross += u128::from(row_cross) * i as u128;
        }
        let total: u64 = rows.iter().sum();
        // An all-zero matrix stays zero when normalised (graycoprops divides by a sum of 1).
        let inv = if total == 0 { 1.0 } else { 1.0 / total as f64 };
        let (mut contrast, mut dissimilarity, mut homogeneity) = (0u128, 0u128, 0.0f64);
        for (d, &c) in by_diff.iter().enumerate() {
            let d = d as u128;
            contrast += u128::from(c) * d * d;
            dissimilarity += u128::from(c) * d;
            homogeneity += c as f64 / (1.0 + (d * d) as f64);
        }
        let asm = sq as f64 * inv * inv;
        for (pi, &prop) in props.iter().enumerate() {
            out[pi * n_matrices + k] = match prop {
                GlcmProperty::Contrast => contrast as f64 * inv,
                GlcmProperty::Dissimilarity => dissimilarity as f64 * inv,
                GlcmProperty::Homogeneity => homogeneity * inv,
                GlcmProperty::Asm => asm,
                GlcmProperty::Energy => asm.sqrt(),
                GlcmProperty::Correlation => correlation_from_counts(&rows, &cols, cross, total),
            };
        }
    }
}

/// The correlation of a count matrix from its marginals, `sum c i j` and its total `n`:
/// `(n sum c i j - sum_i sum_j) / sqrt((n sum c i^2 - (sum c i)^2) (n sum c j^2 - (sum c j)^2))`,
/// every bracket an exact integer; 1 where a standard deviation is below 1e-15 (scikit-image).
fn correlation_from_counts(rows: &[u64], cols: &[u64], cross: u128, total: u64) -> f64 {
    let moments = |marginal: &[u64]| -> (u128, u128) {
        marginal.iter().enumerate().fold((0, 0), |(s1, s2), (i, &c)| {
            let (c, i) = (u128::from(c), i as u128);
            (s1 + c * i, s2 + c * i * i)
        })
    };
    let ((si, sii), (sj, sjj)) = (moments(rows), moments(cols));
    let n = u128::from(total);
    // n sum c i^2 >= (sum c i)^2 (Cauchy-Schwarz), so the variances' numerators are >= 0.
    let (var_i, var_j) = ((n * sii - si * si) as f64, (n * sjj - sj * sj) as f64);
    let n_f = total as f64;
    if total == 0 || var_i.sqrt() / n_f < 1e-15 || var_j.sqrt() / n_f < 1e-15 {
        return 1.0;
    }
    // Exact in i128 (each product is below 2^128 / 2 for any image this crate accepts).
    let cov = ((n * cross) as i128 - (si * sj) as i128) as f64;
    cov / (var_i.sqrt() * var_j.sqrt())
}

/// Texture properties of co-occurrence matrices `p` (`n` matrices of `levels x levels`, one
/// after another), in `(property, matrix)` order, equal to `skimage.feature.graycoprops`: each
/// matrix is first divided by its sum (an all-zero matrix stays zero).
///
/// # Errors
/// `levels` is 0, `p` is not a whole number of matrices, or holds a negative or non-finite
/// entry.
pub fn glcm_properties(p: &[f64], levels: usize, props: &[GlcmProperty]) -> Result<Vec<f64>, CoreError> {
    if levels == 0 || levels > MAX_LEVELS {
        return Err(CoreError::invalid("levels", levels, format!("must be in [1, {MAX_LEVELS}]")));
    }
    let l2 = levels * levels;
    if p.is_empty() || !p.len().is_multiple_of(l2) {
        return Err(CoreError::Shape {
            name: "P".into(),
            got: format!("{} values", p.len()),
            expected: format!("a positive multiple of levels^2 = {l2}"),
        });
    }
    if let Some(&x) = p.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
        return Err(CoreError::invalid("P", x, "entries must be finite and >= 0 (counts or frequencies)"));
    }
    let n = p.len() / l2;
    let mut out = vec![0.0; props.len() * n];
    let mut m = vec![0.0; l2];
    for k in 0..n {
        let raw = &p[k * l2..(k + 1) * l2];
        let sum: f64 = raw.iter().sum();
        let sum = if sum == 0.0 { 1.0 } else { sum };
        for (dst, &x) in m.iter_mut().zip(raw) {
            *dst = x / sum;
        }
        for (pi, &prop) in props.iter().enumerate() {
            out[pi * n + k] = property(&m, levels, prop);
        }
    }
    Ok(out)
}

/// One property of one normalised matrix.
fn property(p: &[f64], levels: usize, prop: GlcmProperty) -> f64 {
    let weighted = |weight: &dyn Fn(f64) -> f64| -> f64 {
        let mut s = 0.0;
        for i in 0..levels {
            let row = &p[i * levels..(i + 1) * levels];
            for (j, &x) in row.iter().enumerate() {
                if x != 0.0 {
                    s += x * weight(i as f64 - j as f64);
                }
            }
        }
        s
    };
    match prop {
        GlcmProperty::Contrast => weighted(&|d| d * d),
        GlcmProperty::Dissimilarity => weighted(&|d: f64| d.abs()),
        GlcmProperty::Homogeneity => weighted(&|d| 1.0 / (1.0 + d * d)),
        GlcmProperty::Asm => p.iter().map(|x| x * x).sum(),
        GlcmProperty::Energy => p.iter().map(|x| x * x).sum::<f64>().sqrt(),
        GlcmProperty::Correlation => correlation(p, levels),
    }
}

fn correlation(p: &[f64], levels: usize) -> f64 {
    // Marginals first: the means and variances need only the row and column sums.
    let mut rows = vec![0.0; levels];
    let mut cols = vec![0.0; levels];
    for i in 0..levels {
        for j in 0..levels {
            let x = p[i * levels + j];
            rows[i] += x;
            cols[j] += x;
        }
    }
    let moments = |marginal: &[f64]| {
        let mean: f64 = marginal.iter().enumerate().map(|(i, &x)| i as f64 * x).sum();
        let var: f64 = marginal.iter().enumerate().map(|(i, &x)| x * (i as f64 - mean).powi(2)).sum();
        (mean, var.sqrt())
    };
    let (mean_i, std_i) = moments(&rows);
    let (mean_j, std_j) = moments(&cols);
    if std_i < 1e-15 || std_j < 1e-15 {
        return 1.0;
    }
    let mut cov = 0.0;
    for i in 0..levels {
        let di = i as f64 - mean_i;
        for j in 0..levels {
            let x = p[i * levels + j];
            if x != 0.0 {
                cov += x * di * (j as f64 - mean_j);
            }
        }
    }
    cov / (std_i * std_j)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const IMAGE: [u16; 16] = [0, 0, 1, 1, 0, 0, 1, 1, 0, 2, 2, 2, 2, 2, 3, 3];

    #[test]
    fn the_graycomatrix_docstring_example() {
        // scikit-image's graycomatrix docstring: distances [1], angles [0, pi/4, pi/2, 3pi/4].
        let img = LevelImage { height: 4, width: 4, levels: &IMAGE };
        let g = graycomatrix(&img, &[1.0], &[0.0, PI / 4.0, PI / 2.0, 3.0 * PI / 4.0], 4, false).expect("valid");
        let m = |a: usize| &g.counts[a * 16..(a + 1) * 16];
        assert_eq!(m(0), &[2, 2, 1, 0, 0, 2, 0, 0, 0, 0, 3, 1, 0, 0, 0, 1]);
        assert_eq!(m(1), &[1, 1, 3, 0, 0, 1, 1, 0, 0, 0, 0, 2, 0, 0, 0, 0]);
        assert_eq!(m(2), &[3, 0, 2, 0, 0, 2, 2, 0, 0, 0, 1, 2, 0, 0, 0, 0]);
        assert_eq!(m(3), &[2, 0, 0, 0, 1, 1, 2, 0, 0, 0, 2, 1, 0, 0, 0, 0]);
    }

    #[test]
    fn the_graycoprops_docstring_example() {
        // graycoprops docstring: contrast [[0.58333333, 1.], [1.25, 2.75]] for d [1, 2], a [0, pi/2].
        let img = LevelImage { height: 4, width: 4, levels: &IMAGE };
        let g = graycomatrix(&img, &[1.0, 2.0], &[0.0, PI / 2.0], 4, true).expect("valid");
        let c = g.properties(&[GlcmProperty::Contrast]).expect("valid");
        for (x, want) in c.iter().zip([0.58333333, 1.0, 1.25, 2.75]) {
            assert!((x - want).abs() < 1e-8, "{x} vs {want}");
        }
    }

    #[test]
    fn properties_of_a_brute_force_matrix() {
        // A hand-made 2 x 2 matrix: P = [[0.5, 0.25], [0, 0.25]].
        let p = [2.0, 1.0, 0.0, 1.0];
        let got = glcm_properties(&p, 2, &GlcmProperty::ALL).expect("valid");
        let asm: f64 = 0.25 + 0.0625 + 0.0625;
        // Rows: P(i=0) = 0.75, P(i=1) = 0.25; columns: 0.5, 0.5.
        let (mi, mj) = (0.25, 0.5);
        let (si, sj) = ((0.75f64 * mi * mi + 0.25 * 0.75 * 0.75).sqrt(), 0.5);
        let cov = 0.5 * (-mi) * (-mj) + 0.25 * (-mi) * (0.5) + 0.25 * (0.75) * (0.5);
        let want = [0.25, 0.25, 0.5 + 0.125 + 0.25, asm.sqrt(), cov / (si * sj), asm];
        for (x, w) in got.iter().zip(want) {
            assert!((x - w).abs() < 1e-12, "{x} vs {w}");
        }
        assert_eq!(glcm_properties(&[0.0; 4], 2, &[GlcmProperty::Correlation]).expect("valid"), vec![1.0]);
        assert!(glcm_properties(&[1.0, f64::NAN, 0.0, 0.0], 2, &[GlcmProperty::Asm]).is_err());
        assert!(GlcmProperty::from_name("entropy").is_err());
    }

    #[test]
    fn integer_properties_equal_the_float_sums() {
        // The float path (graycoprops' sums over the normalised matrix) is the oracle here;
        // the count path may differ by rounding only.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for case in 0..60 {
            let (h, w) = (rng.random_range(1..40), rng.random_range(1..40));
            let levels = [2, 3, 8, 32, 64, 256][case % 6];
            // Half the cases nearly flat (one level and a few others): correlation's hard case.
            let flat = case % 2 == 1;
            let img: Vec<u16> = (0..h * w)
                .map(|_| if flat && rng.random::<f64>() < 0.97 { 1 } else { rng.random_range(0..levels) as u16 })
                .collect();
            let image = LevelImage { height: h, width: w, levels: &img };
            let g =
                graycomatrix(&image, &[1.0, 3.0, 50.0], &[0.0, PI / 4.0, 2.0], levels, case % 3 != 0).expect("valid");
            let fast = g.properties(&GlcmProperty::ALL).expect("valid");
            let reference = glcm_properties(&g.normalized(), levels, &GlcmProperty::ALL).expect("valid");
            for (k, (a, b)) in fast.iter().zip(&reference).enumerate() {
                assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "case {case} value {k}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn shared_and_parallel_counts_equal_a_brute_force_count() {
        // Seed 002's offsets (two pairs round alike) and others, on 1 and 2 threads, against
        // a direct count of every pixel pair.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let (h, w, levels) = (23, 31, 32);
        let img: Vec<u16> = (0..h * w).map(|_| rng.random_range(0..levels) as u16).collect();
        let image = LevelImage { height: h, width: w, levels: &img };
        let (distances, angles) = ([1.0, 2.0, 4.0, 8.0, 40.0], [0.0, PI / 4.0, PI / 2.0, 3.0 * PI / 4.0, -1.0]);
        for symmetric in [false, true] {
            let mut want = Vec::new();
            for &d in &distances {
                for &a in &angles {
                    let (dr, dc) = glcm_offset(d, a);
                    let mut m = vec![0u32; levels * levels];
                    for r in 0..h as isize {
                        for c in 0..w as isize {
                            let (r2, c2) = (r + dr, c + dc);
                            if (0..h as isize).contains(&r2) && (0..w as isize).contains(&c2) {
                                let (i, j) = (img[(r * w as isize + c) as usize], img[(r2 * w as isize + c2) as usize]);
                                m[usize::from(i) * levels + usize::from(j)] += 1;
                                if symmetric {
                                    m[usize::from(j) * levels + usize::from(i)] += 1;
                                }
                            }
                        }
                    }
                    want.extend(m);
                }
            }
            for threads in [1, 2] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
                let g = pool.install(|| graycomatrix(&image, &distances, &angles, levels, symmetric)).expect("valid");
                assert_eq!(g.counts, want, "symmetric {symmetric}, {threads} threads");
            }
        }
    }

    #[test]
    fn bad_arguments_name_themselves() {
        let img = LevelImage { height: 4, width: 4, levels: &IMAGE };
        let err = |r: Result<Glcm, CoreError>| r.expect_err("invalid").to_string();
        assert!(err(graycomatrix(&img, &[1.0], &[0.0], 3, false)).contains("image"));
        assert!(err(graycomatrix(&img, &[], &[0.0], 4, false)).contains("distances"));
        assert!(err(graycomatrix(&img, &[-1.0], &[0.0], 4, false)).contains("distances[0]"));
        assert!(err(graycomatrix(&img, &[1.0], &[f64::NAN], 4, false)).contains("angles[0]"));
        assert!(err(graycomatrix(&img, &[1.0], &[0.0], 0, false)).contains("levels"));
        let empty = LevelImage { height: 0, width: 4, levels: &[] };
        assert!(err(graycomatrix(&empty, &[1.0], &[0.0], 4, false)).contains("image"));
    }
}
