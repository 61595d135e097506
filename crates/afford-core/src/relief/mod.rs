//! ReliefF feature weights (Kononenko 1994; Robnik-Šikonja & Kononenko 1997), defined to be
//! equal to `skrebate.ReliefF` (scikit-rebate 0.8.4) on data without missing values.
//!
//! Seed 000 weights the 35,100 range-image features of each action by ReliefF before a linear
//! SVM picks a threshold; this is the kernel. The Python wrapper `afford.learn.ReliefF` adds the
//! scikit-learn surface.
//!
//! # Definition (as skrebate computes it)
//!
//! Let `n` be the number of samples, `p` the number of features, `k = n_neighbors`.
//!
//! 1. **Attribute kinds.** A feature with at most `discrete_threshold` distinct values is
//!    *discrete*, otherwise *continuous* (skrebate's `categorical_threshold`, `<=`). A feature
//!    with a single value (a constant) is always discrete, so it weighs exactly 0 and never
//!    divides by a zero range. The data set is *continuous*, *discrete* or *mixed* accordingly.
//! 2. **Distance.** For continuous features, values are rescaled to `(x - min) / (max - min)`
//!    and compared by city-block distance `c(i, j)`; for discrete features, `h(i, j)` counts
//!    differing values. The distance is `c` (continuous data), `h / p` (discrete data: the
//!    Hamming distance) or `h / p_d * p + c` (mixed data, `p_d` discrete features).
//! 3. **Neighbours.** For every instance, the other instances are taken in order of increasing
//!    distance; the first `k` of its own class are its *hits*, the first `k` of every other class
//!    its *misses*. Exactly equal distances are ordered by sample index (skrebate leaves ties
//!    to numpy's unstable quicksort, so on exact ties the two may pick different neighbours).
//! 4. **Differences.** A discrete feature differs by 1 or 0. A continuous feature differs by
//!    `|a - b| / (max - min)`; in mixed data by 1 instead whenever `|a - b|` exceeds the
//!    feature's standard deviation (population, `ddof = 0`; skrebate's "ramp").
//! 5. **Weights.** Instance `i` adds, to every feature, `(-H / k + M) / n`, where `H` sums the
//!    differences to its hits and, for a binary label, `M = S / k` with `S` the sum over its
//!    misses; with `C > 2` classes `M = (sum_c S_c * (k / m) * (C - 1)) / m` with `m = k (C-1)`
//!    (skrebate's multiclass normalisation, which with `k` misses per class is the mean over
//!    all misses). Weights are the sums over instances; there is no further normalisation.
//!
//! Labels with more than 10 distinct values are refused (skrebate treats them as a continuous
//! endpoint, which is not implemented). `n_neighbors` must be smaller than the smallest class,
//! so every instance has `k` hits besides itself (skrebate would silently count the instance as
//! its own hit).
//!
//! # Computation
//!
//! The distance matrix dominates (`n^2 / 2 * p` operations). Continuous city-block distances
//! use `|a - b| = a + b - 2 min(a, b)`: with `s_i = sum_f z_if`, `c(i, j) = s_i + s_j -
//! 2 sum_f min(z_if, z_jf)`, two operations per element instead of three, in `f64` (so that
//! neighbours are those of skrebate's `f64` distances, not of a rounding), on panels of 4
//! samples x 512 features that stay in L1 while tiles of 64 x 64 samples are the parallel
//! work items. Discrete values become small integer codes compared 16 at a time; constant
//! features are not compared at all. Scoring runs over chunks of 256 features (a chunk of
//! every sample stays in L2). Everything runs on the current rayon pool, parallel over
//! independent tiles, instances or feature chunks, each result summed in one fixed order, so
//! the output is bit-identical whatever the thread count. Memory: the `n x n` distance matrix
//! in `f64`, one `f64` copy of the continuous columns and one byte per discrete value.
//!
//! # Example
//! ```
//! use afford_core::relief::{relieff, ReliefFConfig};
//! // Feature 0 is the label, feature 1 is noise.
//! let x = [0.0, 0.3, 0.0, 0.9, 0.0, 0.1, 1.0, 0.4, 1.0, 0.8, 1.0, 0.2];
//! let y = [0, 0, 0, 1, 1, 1];
//! let config = ReliefFConfig { n_neighbors: 2, ..ReliefFConfig::default() };
//! let w = relieff(&x, 6, 2, &y, &config)?;
//! assert!((w[0] - 1.0).abs() < 1e-12); // every instance adds (0 + 1) / 6
//! assert!(w[1] < w[0]);
//! # Ok::<(), afford_core::CoreError>(())
//! ```

mod attributes;
mod distance;
mod neighbors;
mod scoring;

use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::CoreError;

/// skrebate's `multiclass_threshold`: labels with more distinct values are a continuous
/// endpoint there, which this kernel refuses.
pub const MAX_CLASSES: usize = 10;

/// Parameters of [`relieff`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReliefFConfig {
    /// Nearest hits, and nearest misses of every other class, per instance (`k`). Must be at
    /// least 1 and smaller than the smallest class.
    pub n_neighbors: usize,
    /// A feature with at most this many distinct values is discrete (skrebate's
    /// `categorical_threshold`, called `discrete_threshold` before skrebate 0.7).
    pub discrete_threshold: usize,
}

impl Default for ReliefFConfig {
    /// `n_neighbors = 10`, `discrete_threshold = 10`. skrebate 0.6 had these defaults;
    /// skrebate 0.8's `ReliefF` defaults to `n_neighbors = 100`.
    fn default() -> Self {
        ReliefFConfig { n_neighbors: 10, discrete_threshold: 10 }
    }
}

/// How the features of a data set were classified (step 1 of the definition).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataType {
    /// Every feature is continuous: distance is city-block, no ramp.
    Continuous,
    /// Every feature is discrete: distance is Hamming.
    Discrete,
    /// Both kinds: weighted Hamming plus city-block, ramp on continuous differences.
    Mixed,
}

/// Everything [`relieff_detailed`] computes, for inspection and tests.
#[derive(Debug, Clone, PartialEq)]
pub struct ReliefFOutput {
    /// One weight per feature (skrebate's `feature_importances_`).
    pub weights: Vec<f64>,
    /// Per feature: `true` if it was treated as discrete.
    pub discrete: Vec<bool>,
    /// The kind of the data set.
    pub data_type: DataType,
    /// Per instance, its hits and misses in order of increasing distance (skrebate's
    /// `_find_neighbors` list); each holds `n_neighbors * n_classes` sample indices.
    pub neighbors: Vec<Vec<usize>>,
}

/// ReliefF weights of `n_features` features from `n_samples` labelled samples.
///
/// `x` is row-major `n_samples x n_features`; `y` holds one class label per sample (2 to
/// [`MAX_CLASSES`] distinct values). See the [module documentation](self) for the definition.
///
/// # Errors
/// [`CoreError::InvalidParameter`] naming `n_samples`, `n_features`, `X` (wrong length, NaN or
/// infinite values), `y` (wrong length, one class only, too many classes) or `n_neighbors`
/// (zero, or not smaller than the smallest class).
pub fn relieff(
    x: &[f32],
    n_samples: usize,
    n_features: usize,
    y: &[i64],
    config: &ReliefFConfig,
) -> Result<Vec<f64>, CoreError> {
    Ok(relieff_detailed(x, n_samples, n_features, y, config)?.weights)
}

/// [`relieff`] that stops early with [`CoreError::Cancelled`] once `cancel` is set. The flag
/// is checked before each distance tile, each instance's neighbour search and each scoring
/// chunk, so a caller waits at most for the work items in flight; when it is never set the
/// weights are exactly those of [`relieff`].
///
/// # Errors
/// As [`relieff`], and [`CoreError::Cancelled`].
pub fn relieff_cancellable(
    x: &[f32],
    n_samples: usize,
    n_features: usize,
    y: &[i64],
    config: &ReliefFConfig,
    cancel: &AtomicBool,
) -> Result<Vec<f64>, CoreError> {
    Ok(relieff_detailed_cancellable(x, n_samples, n_features, y, config, cancel)?.weights)
}

/// [`relieff`] that also returns the feature kinds and every instance's neighbours.
///
/// # Errors
/// As [`relieff`].
pub fn relieff_detailed(
    x: &[f32],
    n_samples: usize,
    n_features: usize,
    y: &[i64],
    config: &ReliefFConfig,
) -> Result<ReliefFOutput, CoreError> {
    relieff_detailed_cancellable(x, n_samples, n_features, y, config, &AtomicBool::new(false))
}

fn relieff_detailed_cancellable(
    x: &[f32],
    n_samples: usize,
    n_features: usize,
    y: &[i64],
    config: &ReliefFConfig,
    cancel: &AtomicBool,
) -> Result<ReliefFOutput, CoreError> {
    let classes = validate(x, n_samples, n_features, y, config)?;
    let attrs = attributes::Attributes::compute(x, n_samples, n_features, config.discrete_threshold);
    let data_type = attrs.data_type();
    let dist = {
        let prepared = distance::Prepared::new(x, n_samples, n_features, &attrs);
        prepared.distance_matrix(data_type, cancel)?
    };
    let neighbors = neighbors::Neighbors::find(&dist, n_samples, &classes, config.n_neighbors, cancel)?;
    let weights = scoring::weights(x, n_samples, n_features, &attrs, data_type, &classes, &neighbors, cancel)?;
    Ok(ReliefFOutput { weights, discrete: attrs.discrete.clone(), data_type, neighbors: neighbors.ordered })
}

/// `Err(Cancelled)` once `cancel` is set: the check every parallel work item makes first.
pub(crate) fn check_cancel(cancel: &AtomicBool) -> Result<(), CoreError> {
    if cancel.load(Ordering::Relaxed) {
        Err(CoreError::Cancelled)
    } else {
        Ok(())
    }
}

/// Labels mapped to class ids `0..n_classes` in order of first appearance (skrebate iterates
/// its per-class bookkeeping in that order).
#[derive(Debug, Clone)]
pub(crate) struct Classes {
    /// Class id of every sample.
    pub id: Vec<usize>,
    /// Number of classes.
    pub count: usize,
}

fn validate(
    x: &[f32],
    n_samples: usize,
    n_features: usize,
    y: &[i64],
    config: &ReliefFConfig,
) -> Result<Classes, CoreError> {
    if n_samples == 0 {
        return Err(CoreError::invalid("n_samples", 0, "must be at least 2"));
    }
    if n_features == 0 {
        return Err(CoreError::invalid("n_features", 0, "must be at least 1"));
    }
    let expected = n_samples.checked_mul(n_features).ok_or_else(|| {
        CoreError::invalid("n_samples", n_samples, format!("n_samples * n_features ({n_features}) overflows"))
    })?;
    if x.len() != expected {
        return Err(CoreError::invalid(
            "X",
            format!("{} values", x.len()),
            format!("must hold n_samples * n_features = {n_samples} * {n_features} = {expected} values"),
        ));
    }
    if let Some(at) = x.iter().position(|v| !v.is_finite()) {
        return Err(CoreError::invalid(
            "X",
            x[at],
            format!("must be finite; found at row {}, column {}", at / n_features, at % n_features),
        ));
    }
    if y.len() != n_samples {
        return Err(CoreError::invalid(
            "y",
            format!("{} labels", y.len()),
            format!("must hold one label per sample ({n_samples})"),
        ));
    }
    let mut labels: Vec<i64> = Vec::new();
    let mut sizes: Vec<usize> = Vec::new();
    let mut id = Vec::with_capacity(n_samples);
    for &label in y {
        let c = match labels.iter().position(|&l| l == label) {
            Some(c) => c,
            None => {
                if labels.len() == MAX_CLASSES {
                    return Err(CoreError::invalid(
                        "y",
                        format!("more than {MAX_CLASSES} classes"),
                        "must have at most 10 classes (skrebate treats more as a continuous endpoint, not implemented)",
                    ));
                }
                labels.push(label);
                sizes.push(0);
                labels.len() - 1
            }
        };
        sizes[c] += 1;
        id.push(c);
    }
    if labels.len() < 2 {
        return Err(CoreError::invalid("y", format!("only class {}", y[0]), "must have at least two classes"));
    }
    let k = config.n_neighbors;
    if k == 0 {
        return Err(CoreError::invalid("n_neighbors", 0, "must be at least 1"));
    }
    let (smallest, &size) = sizes.iter().enumerate().min_by_key(|&(_, &s)| s).unwrap_or((0, &0));
    if k >= size {
        return Err(CoreError::invalid(
            "n_neighbors",
            k,
            format!(
                "must be smaller than the smallest class (label {} has {size} samples): every \
                 instance needs n_neighbors hits besides itself and n_neighbors misses per other class",
                labels[smallest]
            ),
        ));
    }
    Ok(Classes { id, count: labels.len() })
}
