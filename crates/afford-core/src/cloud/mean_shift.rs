//! Mean shift with a flat kernel (scikit-learn MeanShift's definition).
//!
//! Seed 001 (section III-B, its ref. 18: Comaniciu & Meer 2002) groups supervoxels into object
//! hypotheses with mean shift over their 39-D features. This is `sklearn.cluster.MeanShift`
//! (1.x) step for step, so the two give the same centres and labels:
//!
//! 1. seeds: every sample, or with `bin_seeding` the occupied cells of a grid of side
//!    `bandwidth` (`round(x / bandwidth)`, half to even, cells with at least `min_bin_freq`
//!    samples, scaled back in float32 as scikit-learn does; all samples again when every sample
//!    has its own cell);
//! 2. each seed climbs: its mean becomes the mean of the samples within `bandwidth` (distance
//!    `<=`), until the shift is `<= 1e-3 * bandwidth` or `max_iter` climbs were made; the
//!    intensity of the end point is the number of samples in its last window (a seed whose
//!    window is empty is dropped);
//! 3. equal end points are merged, the rest sorted by (intensity, centre) descending, and a
//!    centre within `bandwidth` of a kept, more intense one is dropped;
//! 4. each sample is labelled with its nearest centre (or -1 past `bandwidth` when not
//!    `cluster_all`).
//!
//! Windows are found by brute force (exact, like scikit-learn's trees); the climbs and the
//! labels run on rayon and are gathered in order, so any thread count gives the same bits.

use std::collections::HashMap;

use rayon::prelude::*;

use crate::error::CoreError;

/// The parameters of [`mean_shift`]; `MeanShiftParams::new(bandwidth)` gives scikit-learn's
/// defaults for the rest.
#[derive(Clone, Debug, PartialEq)]
pub struct MeanShiftParams {
    /// The flat kernel's radius (feature units), > 0.
    pub bandwidth: f64,
    /// Seed from grid cells of side `bandwidth` instead of from every sample.
    pub bin_seeding: bool,
    /// With `bin_seeding`, the fewest samples a cell needs to seed (>= 1).
    pub min_bin_freq: usize,
    /// Label every sample (true) or give -1 to samples farther than `bandwidth` from every centre.
    pub cluster_all: bool,
    /// Most climbs per seed (scikit-learn's default 300).
    pub max_iter: usize,
}

impl MeanShiftParams {
    /// scikit-learn's defaults around `bandwidth`: every sample seeds, all labelled, 300 climbs.
    pub fn new(bandwidth: f64) -> Self {
        MeanShiftParams { bandwidth, bin_seeding: false, min_bin_freq: 1, cluster_all: true, max_iter: 300 }
    }
}

/// What [`mean_shift`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct MeanShift {
    /// Number of features per row.
    pub n_features: usize,
    /// The centres, row-major `(n_centers, n_features)`, most intense first.
    pub centers: Vec<f64>,
    /// Each sample's centre index (or -1, see [`MeanShiftParams::cluster_all`]).
    pub labels: Vec<i64>,
    /// The largest number of climbs any seed made (scikit-learn's `n_iter_`).
    pub n_iter: usize,
}

impl MeanShift {
    /// Number of centres found.
    pub fn n_centers(&self) -> usize {
        self.centers.len() / self.n_features.max(1)
    }
}

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// One seed's climb: (end point, samples in its last window, climbs made).
fn climb(x: &[f64], d: usize, seed: &[f64], bandwidth: f64, max_iter: usize) -> (Vec<f64>, usize, usize) {
    let r2 = bandwidth * bandwidth;
    let stop = 1e-3 * bandwidth;
    let mut mean = seed.to_vec();
    let mut sum = vec![0.0; d];
    let mut done = 0;
    loop {
        sum.iter_mut().for_each(|s| *s = 0.0);
        let mut count = 0usize;
        for row in x.chunks_exact(d) {
            if sq_dist(row, &mean) <= r2 {
                count += 1;
                sum.iter_mut().zip(row).for_each(|(s, v)| *s += v);
            }
        }
        if count == 0 {
            // Only a bin seed can have an empty window; scikit-learn drops it.
            return (mean, 0, done);
        }
        let new: Vec<f64> = sum.iter().map(|s| s / count as f64).collect();
        let shift = sq_dist(&new, &mean).sqrt();
        mean = new;
        if shift <= stop || done == max_iter {
            return (mean, count, done);
        }
        done += 1;
    }
}

/// scikit-learn's `get_bin_seeds`: `None` when it falls back to the samples themselves.
fn bin_seeds(x: &[f64], d: usize, bin: f64, min_freq: usize) -> Option<Vec<f64>> {
    let n = x.len() / d;
    // Cells in first-seen order (a Python dict), keyed by their float bits.
    let mut order: Vec<Vec<f64>> = Vec::new();
    let mut counts: HashMap<Vec<u64>, (usize, usize)> = HashMap::new();
    for row in x.chunks_exact(d) {
        // np.round rounds half to even; + 0.0 folds -0.0 into 0.0 as a tuple key would.
        let cell: Vec<f64> = row.iter().map(|v| (v / bin).round_ties_even() + 0.0).collect();
        let key: Vec<u64> = cell.iter().map(|v| v.to_bits()).collect();
        let slot = counts.entry(key).or_insert_with(|| {
            order.push(cell);
            (order.len() - 1, 0)
        });
        slot.1 += 1;
    }
    let mut freq = vec![0usize; order.len()];
    for (i, c) in counts.values() {
        freq[*i] = *c;
    }
    let kept: Vec<&Vec<f64>> = order.iter().zip(&freq).filter(|(_, f)| **f >= min_freq).map(|(c, _)| c).collect();
    if kept.len() == n {
        return None;
    }
    // scikit-learn builds the cells as float32 and scales them in float32 (NumPy 2 keeps the
    // array's dtype against a Python float).
    let bin32 = bin as f32;
    Some(kept.iter().flat_map(|c| c.iter().map(move |v| f64::from((*v as f32) * bin32))).collect())
}

/// Mean shift of the `n x n_features` row-major `features` (see the module doc).
pub fn mean_shift(features: &[f64], n_features: usize, params: &MeanShiftParams) -> Result<MeanShift, CoreError> {
    if n_features == 0 {
        return Err(CoreError::invalid("n_features", n_features, "must be at least 1"));
    }
    if features.is_empty() || !features.len().is_multiple_of(n_features) {
        return Err(CoreError::Shape {
            name: "features".into(),
            got: format!("{} values", features.len()),
            expected: format!("a non-empty multiple of n_features = {n_features}"),
        });
    }
    if let Some(i) = features.iter().position(|v| !v.is_finite()) {
        return Err(CoreError::invalid(
            format!("features[{}, {}]", i / n_features, i % n_features),
            features[i],
            "must be finite",
        ));
    }
    let bw = params.bandwidth;
    if !(bw.is_finite() && bw > 0.0) {
        return Err(CoreError::invalid("bandwidth", bw, "must be finite and > 0"));
    }
    if params.min_bin_freq == 0 {
        return Err(CoreError::invalid("min_bin_freq", 0, "must be at least 1"));
    }
    let d = n_features;
    let binned = if params.bin_seeding { bin_seeds(features, d, bw, params.min_bin_freq) } else { None };
    let seeds: &[f64] = binned.as_deref().unwrap_or(features);
    let climbs: Vec<(Vec<f64>, usize, usize)> =
        seeds.par_chunks_exact(d).map(|s| climb(features, d, s, bw, params.max_iter)).collect();
    let n_iter = climbs.iter().map(|c| c.2).max().unwrap_or(0);

    // A dict keyed by the end point: a later seed with the same end point overwrites the count.
    let mut index: HashMap<Vec<u64>, usize> = HashMap::new();
    let mut ends: Vec<(Vec<f64>, usize)> = Vec::new();
    for (center, count, _) in climbs.into_iter().filter(|c| c.1 > 0) {
        let key: Vec<u64> = center.iter().map(|v| (v + 0.0).to_bits()).collect();
        match index.get(&key) {
            Some(&i) => ends[i].1 = count,
            None => {
                index.insert(key, ends.len());
                ends.push((center, count));
            }
        }
    }
    if ends.is_empty() {
        return Err(CoreError::invalid(
            "bandwidth",
            bw,
            "no sample lies within bandwidth of any seed (try without bin_seeding or a larger bandwidth)",
        ));
    }
    ends.sort_by(|a, b| {
        // Python compares the (count, centre) tuples element-wise; every value is finite.
        let by_centre = b.0.iter().zip(&a.0).map(|(x, y)| x.partial_cmp(y).unwrap_or(std::cmp::Ordering::Equal));
        b.1.cmp(&a.1).then_with(|| by_centre.into_iter().find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal))
    });
    let r2 = bw * bw;
    let mut unique = vec![true; ends.len()];
    for i in 0..ends.len() {
        if unique[i] {
            for j in 0..ends.len() {
                if sq_dist(&ends[i].0, &ends[j].0) <= r2 {
                    unique[j] = false;
                }
            }
            unique[i] = true;
        }
    }
    let centers: Vec<f64> =
        ends.iter().zip(&unique).filter(|(_, u)| **u).flat_map(|(e, _)| e.0.iter().copied()).collect();

    let labels: Vec<i64> = features
        .par_chunks_exact(d)
        .map(|row| {
            let mut best = (f64::INFINITY, 0usize);
            for (k, c) in centers.chunks_exact(d).enumerate() {
                let dist = sq_dist(row, c);
                if dist < best.0 {
                    best = (dist, k);
                }
            }
            if params.cluster_all || best.0 <= r2 {
                best.1 as i64
            } else {
                -1
            }
        })
        .collect();
    Ok(MeanShift { n_features: d, centers, labels, n_iter })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn blobs(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let centres = [[0.0, 0.0], [5.0, 5.0], [0.0, 6.0]];
        (0..n)
            .flat_map(|i| {
                let c = centres[i % 3];
                [c[0] + rng.random_range(-1.0..1.0), c[1] + rng.random_range(-1.0..1.0)]
            })
            .collect()
    }

    #[test]
    fn sklearn_docstring_example() {
        // The example in sklearn.cluster.mean_shift's docstring.
        let x = [1.0, 1.0, 2.0, 1.0, 1.0, 0.0, 4.0, 7.0, 3.0, 5.0, 3.0, 6.0];
        let r = mean_shift(&x, 2, &MeanShiftParams::new(2.0)).expect("valid input");
        assert_eq!(r.labels, vec![1, 1, 1, 0, 0, 0]);
        let want = [10.0 / 3.0, 6.0, 4.0 / 3.0, 2.0 / 3.0];
        for (g, w) in r.centers.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{g} vs {w}");
        }
    }

    #[test]
    fn three_blobs_three_centres() {
        let x = blobs(300, 7);
        let r = mean_shift(&x, 2, &MeanShiftParams::new(2.0)).expect("valid input");
        assert_eq!(r.n_centers(), 3);
        for (i, l) in r.labels.iter().enumerate() {
            assert_eq!(*l, r.labels[i % 3], "sample {i}");
        }
    }

    #[test]
    fn same_bits_for_one_and_two_threads() {
        let x = blobs(500, 3);
        let mut p = MeanShiftParams::new(1.5);
        let run = |n: usize, p: &MeanShiftParams| {
            rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("pool").install(|| mean_shift(&x, 2, p))
        };
        assert_eq!(run(1, &p).expect("ok"), run(2, &p).expect("ok"));
        p.bin_seeding = true;
        assert_eq!(run(1, &p).expect("ok"), run(2, &p).expect("ok"));
    }

    #[test]
    fn bad_input_names_the_parameter() {
        let x = [0.0, 1.0];
        let e = mean_shift(&x, 2, &MeanShiftParams::new(0.0)).expect_err("zero bandwidth");
        assert!(e.to_string().contains("bandwidth"), "{e}");
        let e = mean_shift(&[0.0, f64::NAN], 2, &MeanShiftParams::new(1.0)).expect_err("NaN");
        assert!(e.to_string().contains("features[0, 1]"), "{e}");
        assert!(mean_shift(&[], 2, &MeanShiftParams::new(1.0)).is_err());
        assert!(mean_shift(&[0.0; 3], 2, &MeanShiftParams::new(1.0)).is_err());
    }
}
