//! Steps 4 and 5: per-feature differences to the neighbours, summed into weights.
//!
//! Parallel over chunks of features; within a chunk, instances are added in index order, so
//! every weight is the same sum in the same order whatever the thread count.

use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use super::attributes::Attributes;
use super::neighbors::Neighbors;
use super::{check_cancel, Classes, DataType};
use crate::error::CoreError;

/// Features per work item: a chunk of every row (`n x SCORE_CHUNK` `f32`) stays in L2.
const SCORE_CHUNK: usize = 256;

/// The ReliefF weight of every feature, or `Cancelled` if `cancel` is set before a chunk starts.
#[allow(clippy::too_many_arguments)]
pub(super) fn weights(
    x: &[f32],
    n: usize,
    p: usize,
    attrs: &Attributes,
    data_type: DataType,
    classes: &Classes,
    neighbors: &Neighbors,
    cancel: &AtomicBool,
) -> Result<Vec<f64>, CoreError> {
    // One formula for every kind: diff = 1 if |a - b| > threshold else |a - b| * scale.
    // Discrete: threshold 0, scale 0 (1 iff the values differ). Continuous: scale 1 / range,
    // threshold the standard deviation in mixed data (the ramp), +inf otherwise.
    let (threshold, scale): (Vec<f64>, Vec<f64>) = (0..p)
        .map(|f| {
            if attrs.discrete[f] {
                (0.0, 0.0)
            } else if data_type == DataType::Mixed {
                (attrs.std[f], 1.0 / attrs.range[f])
            } else {
                (f64::INFINITY, 1.0 / attrs.range[f])
            }
        })
        .unzip();
    let starts: Vec<usize> = (0..p).step_by(SCORE_CHUNK).collect();
    let chunks: Vec<Vec<f64>> = starts
        .par_iter()
        .map(|&f0| {
            check_cancel(cancel)?;
            let f1 = (f0 + SCORE_CHUNK).min(p);
            Ok(chunk_weights(x, n, p, f0, f1, &threshold[f0..f1], &scale[f0..f1], classes, neighbors))
        })
        .collect::<Result<_, CoreError>>()?;
    Ok(chunks.concat())
}

#[allow(clippy::too_many_arguments)]
fn chunk_weights(
    x: &[f32],
    n: usize,
    p: usize,
    f0: usize,
    f1: usize,
    threshold: &[f64],
    scale: &[f64],
    classes: &Classes,
    neighbors: &Neighbors,
) -> Vec<f64> {
    let w = f1 - f0;
    let (nc, k) = (classes.count, neighbors.k);
    let kf = k as f64;
    let misses = (k * (nc - 1)) as f64;
    let miss_classes = (nc - 1) as f64;
    let nf = n as f64;
    let mut total = vec![0.0f64; w];
    let mut sums = vec![0.0f64; nc * w];
    let mut rows: Vec<&[f32]> = Vec::with_capacity(k);
    for i in 0..n {
        let xi = &x[i * p + f0..i * p + f1];
        for (c, sum) in sums.chunks_exact_mut(w).enumerate() {
            let group = &neighbors.groups[(i * nc + c) * k..(i * nc + c + 1) * k];
            rows.clear();
            rows.extend(group.iter().map(|&j| &x[j * p + f0..j * p + f1]));
            group_sums(sum, xi, &rows, threshold, scale);
        }
        let own = classes.id[i];
        for (f, t) in total.iter_mut().enumerate() {
            // skrebate's compute_score: the misses of every other class, weighted by their
            // share of the misses (multiclass normalisation; exactly S / k for two classes) ...
            let mut diff = 0.0f64;
            for c in (0..nc).filter(|&c| c != own) {
                diff += sums[c * w + f] * (kf / misses) * miss_classes;
            }
            diff /= misses;
            // ... plus the hits, then the 'n' normalisation.
            diff += (0.0 - sums[own * w + f]) / kf;
            *t += diff / nf;
        }
    }
    total
}

/// Lanes of [`group_sums`]: features handled together, each in its own accumulator.
const LANES: usize = 8;

/// One feature's difference between values `a` and `b`.
#[inline(always)]
fn diff(a: f32, b: f32, threshold: f64, scale: f64) -> f64 {
    let raw = (f64::from(a) - f64::from(b)).abs();
    let ramp = raw * scale;
    if raw > threshold {
        1.0
    } else {
        ramp
    }
}

/// `out[f] = sum over rows (in order) of diff(xi[f], row[f])`. Not inlined, so that LLVM
/// vectorises it on its own; every feature's sum runs in the same order in the vector part
/// and in the scalar tail.
#[inline(never)]
fn group_sums(out: &mut [f64], xi: &[f32], rows: &[&[f32]], threshold: &[f64], scale: &[f64]) {
    let w = out.len();
    let body = w - w % LANES;
    let (out_v, out_t) = out.split_at_mut(body);
    let (xi_v, xi_t) = xi.split_at(body);
    let (t_v, t_t) = threshold.split_at(body);
    let (q_v, q_t) = scale.split_at(body);
    for (c, ((o, a), (t, q))) in out_v
        .as_chunks_mut::<LANES>()
        .0
        .iter_mut()
        .zip(xi_v.as_chunks::<LANES>().0)
        .zip(t_v.as_chunks::<LANES>().0.iter().zip(q_v.as_chunks::<LANES>().0))
        .enumerate()
    {
        let mut s = [0.0f64; LANES];
        for row in rows {
            let b = &row[c * LANES..(c + 1) * LANES];
            for l in 0..LANES {
                s[l] += diff(a[l], b[l], t[l], q[l]);
            }
        }
        *o = s;
    }
    for (f, o) in out_t.iter_mut().enumerate() {
        let mut s = 0.0f64;
        for row in rows {
            s += diff(xi_t[f], row[body + f], t_t[f], q_t[f]);
        }
        *o = s;
    }
}
