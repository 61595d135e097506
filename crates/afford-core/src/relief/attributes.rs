//! Step 1: which features are discrete, and the per-feature statistics the later steps use.

use rayon::prelude::*;

use super::DataType;

/// Features per parallel work item when scanning columns of a row-major matrix.
const COLUMN_CHUNK: usize = 64;

/// Per-feature kind and statistics (skrebate's `attr` dictionary).
#[derive(Debug, Clone)]
pub(super) struct Attributes {
    /// `true` for discrete features.
    pub discrete: Vec<bool>,
    /// Minimum value (used for continuous features).
    pub min: Vec<f64>,
    /// `max - min` (used for continuous features; positive there).
    pub range: Vec<f64>,
    /// Population standard deviation (used for continuous features in mixed data).
    pub std: Vec<f64>,
    /// Sorted distinct values of each discrete feature (empty for continuous ones), with
    /// `-0.0` folded into `0.0`: a value's position is its integer code.
    pub values: Vec<Vec<f32>>,
}

/// `-0.0` and `0.0` compare equal (as in numpy); give them one representation.
#[inline]
pub(super) fn canonical(v: f32) -> f32 {
    v + 0.0
}

struct Column {
    discrete: bool,
    min: f64,
    range: f64,
    std: f64,
    values: Vec<f32>,
}

impl Attributes {
    /// Classifies every column of the finite row-major `x` and collects its statistics.
    pub fn compute(x: &[f32], n: usize, p: usize, threshold: usize) -> Attributes {
        let starts: Vec<usize> = (0..p).step_by(COLUMN_CHUNK).collect();
        let columns: Vec<Vec<Column>> =
            starts.par_iter().map(|&f0| columns(x, n, p, f0, (f0 + COLUMN_CHUNK).min(p), threshold)).collect();
        let mut out = Attributes {
            discrete: Vec::with_capacity(p),
            min: Vec::with_capacity(p),
            range: Vec::with_capacity(p),
            std: Vec::with_capacity(p),
            values: Vec::with_capacity(p),
        };
        for c in columns.into_iter().flatten() {
            out.discrete.push(c.discrete);
            out.min.push(c.min);
            out.range.push(c.range);
            out.std.push(c.std);
            out.values.push(c.values);
        }
        out
    }

    /// The data set's kind (skrebate's `data_type`).
    pub fn data_type(&self) -> DataType {
        let d = self.discrete.iter().any(|&d| d);
        let c = self.discrete.iter().any(|&d| !d);
        match (c, d) {
            (true, true) => DataType::Mixed,
            (false, _) => DataType::Discrete,
            (true, false) => DataType::Continuous,
        }
    }
}

/// Statistics of columns `f0..f1`, reading the matrix row by row (cache friendly).
fn columns(x: &[f32], n: usize, p: usize, f0: usize, f1: usize, threshold: usize) -> Vec<Column> {
    let w = f1 - f0;
    // Distinct values are tracked until there are more than `limit` of them: then the column
    // is continuous (or, for threshold 0, non-constant) and the exact count no longer matters.
    let limit = threshold.max(1);
    let mut lo = vec![f32::INFINITY; w];
    let mut hi = vec![f32::NEG_INFINITY; w];
    let mut sum = vec![0.0f64; w];
    let mut distinct: Vec<Vec<f32>> = vec![Vec::new(); w];
    let mut tracking = vec![true; w];
    for i in 0..n {
        let row = &x[i * p + f0..i * p + f1];
        for (c, &v) in row.iter().enumerate() {
            lo[c] = lo[c].min(v);
            hi[c] = hi[c].max(v);
            sum[c] += f64::from(v);
            if tracking[c] {
                let v = canonical(v);
                let set = &mut distinct[c];
                if let Err(at) = set.binary_search_by(|probe| probe.total_cmp(&v)) {
                    set.insert(at, v);
                    if set.len() > limit {
                        tracking[c] = false;
                    }
                }
            }
        }
    }
    let mut out: Vec<Column> = (0..w)
        .map(|c| {
            let count = distinct[c].len();
            let discrete = count == 1 || (tracking[c] && count <= threshold);
            Column {
                discrete,
                min: f64::from(lo[c]),
                range: f64::from(hi[c]) - f64::from(lo[c]),
                std: 0.0,
                values: if discrete { std::mem::take(&mut distinct[c]) } else { Vec::new() },
            }
        })
        .collect();
    // Second pass for the standard deviation of the continuous columns (numpy's two-pass
    // formula: mean, then the mean of squared deviations).
    if out.iter().any(|c| !c.discrete) {
        let mean: Vec<f64> = sum.iter().map(|s| s / n as f64).collect();
        let mut sq = vec![0.0f64; w];
        for i in 0..n {
            let row = &x[i * p + f0..i * p + f1];
            for (c, &v) in row.iter().enumerate() {
                let d = f64::from(v) - mean[c];
                sq[c] += d * d;
            }
        }
        for (c, col) in out.iter_mut().enumerate() {
            if !col.discrete {
                col.std = (sq[c] / n as f64).sqrt();
            }
        }
    }
    out
}
