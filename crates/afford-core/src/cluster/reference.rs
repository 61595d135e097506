//! The pruned nearest-centre search as it was before the one-division bound (two divisions per
//! centre, a per-chunk horizontal minimum): kept as the `_reference` twin that the equality test
//! and the cluster bench run against the current search in the same process. Not a stable API.

use super::centres::{Centres, STRIDE, SUM_H, SUM_T};
use super::distance::{add_lanes, chunk_distances, distance_with, lesser, min_lanes, BoundQuery, LANES};
use super::N_DIMS;
use crate::features::patches::N_HEIGHT_BINS;

const BOUND_RELATIVE_MARGIN: f32 = 1.0e-4;
const BOUND_ABSOLUTE_MARGIN: f32 = 1.0e-16;
const L1_MARGIN: f32 = 1.0e-5;

struct Bound;

impl Bound {
    /// The bound from the group sums of `min(f_j, c_j)` and of the centre's bins. The L1
    /// distance of a group is `Σ f + Σ c − 2 Σ min(f, c)` (one min and one add per bin instead
    /// of a subtraction, an absolute value and an add); its cancellation error, at most about
    /// 34 ulp of the group sum, is taken off first so the result stays a lower bound.
    #[inline(always)]
    fn bound_reference(q: &BoundQuery<'_>, min_h: f32, min_t: f32, center_h: f32, center_t: f32) -> f32 {
        let pad = 16.0 * f32::MIN_POSITIVE;
        let (s_h, s_t) = (q.sum_h + center_h, q.sum_t + center_t);
        let a_h = (s_h - 2.0 * min_h - L1_MARGIN * s_h).max(0.0);
        let a_t = (s_t - 2.0 * min_t - L1_MARGIN * s_t).max(0.0);
        let l = q.w_h * a_h * a_h / (s_h + pad) + q.w_t * a_t * a_t / (s_t + pad);
        l * (1.0 - BOUND_RELATIVE_MARGIN) - BOUND_ABSOLUTE_MARGIN
    }
}

/// Pass 1 of the nearest-centre searches: the lower bound of `D(f, c_i)` of every centre into
/// `bounds` and the smallest bound of each chunk of [`LANES`] centres into `chunk_min`.
///
/// Run through [`pulp::Arch::dispatch`], so the same branch-free code is compiled for AVX2 (8
/// lanes) where the CPU has it and for the x86-64 baseline (SSE2, 4 lanes) otherwise; both give
/// the same bits (no fused or reordered operations).
struct BoundPass<'a> {
    query: &'a BoundQuery<'a>,
    /// The centres' blocks (see `centres.rs`), `len.div_ceil(LANES)` of them.
    blocks: &'a [f32],
    /// Number of centres.
    len: usize,
    /// One bound per lane of every block (`+inf` past the last centre).
    bounds: &'a mut [f32],
    chunk_min: &'a mut [f32],
}

impl pulp::WithSimd for BoundPass<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        let BoundPass { query: q, blocks, len, bounds, chunk_min } = self;
        for ((block, out), slot) in
            blocks.chunks_exact(STRIDE).zip(bounds.chunks_exact_mut(LANES)).zip(chunk_min.iter_mut())
        {
            let (Some(block), Some(out)) = (block.first_chunk::<STRIDE>(), out.first_chunk_mut::<LANES>()) else {
                continue;
            };
            *out = chunk_bounds(q, block);
            *slot = out.iter().fold(f32::INFINITY, |m, &x| lesser(m, x));
        }
        // Lanes past the last centre never qualify.
        let n_chunks = chunk_min.len();
        if len < n_chunks * LANES {
            let last = n_chunks - 1;
            for b in &mut bounds[len..] {
                *b = f32::INFINITY;
            }
            chunk_min[last] = bounds[last * LANES..].iter().fold(f32::INFINITY, |m, &x| lesser(m, x));
        }
    }
}

/// The bounds of the eight centres of one block: fixed offsets and fixed accumulators, so the
/// loops unroll into one vector operation per dimension (two on SSE2).
#[inline(always)]
fn chunk_bounds(q: &BoundQuery<'_>, block: &[f32; STRIDE]) -> [f32; LANES] {
    let mut min_h = [0.0f32; LANES];
    let mut min_t = [0.0f32; LANES];
    for j in 0..N_DIMS {
        let fj = q.f[j];
        let Some(row) = block[j * LANES..].first_chunk::<LANES>() else { continue };
        let acc = if j < N_HEIGHT_BINS { &mut min_h } else { &mut min_t };
        *acc = add_lanes(acc, &min_lanes(fj, row));
    }
    let (Some(sum_h), Some(sum_t)) = (block[SUM_H..].first_chunk::<LANES>(), block[SUM_T..].first_chunk::<LANES>())
    else {
        return [f32::INFINITY; LANES];
    };
    std::array::from_fn(|t| Bound::bound_reference(q, min_h[t], min_t[t], sum_h[t], sum_t[t]))
}

/// The smallest value of `v`, with eight independent lanes so that it vectorises.
#[inline(always)]
fn min_value(v: &[f32]) -> f32 {
    let mut lanes = [f32::INFINITY; 8];
    let mut chunks = v.chunks_exact(8);
    for chunk in &mut chunks {
        for (l, &x) in lanes.iter_mut().zip(chunk) {
            *l = lesser(*l, x);
        }
    }
    let tail = chunks.remainder().iter().fold(f32::INFINITY, |m, &x| lesser(m, x));
    lanes.iter().fold(tail, |m, &x| lesser(m, x))
}

/// The old pruned search: index and distance of the nearest of `len` centres (ties: the lowest
/// index), `None` without centres.
pub(crate) fn nearest_reference(
    centres: &Centres,
    len: usize,
    f: &[f32; N_DIMS],
    w: &[f32; N_DIMS],
) -> Option<(usize, f32)> {
    if len == 0 {
        return None;
    }
    SCRATCH.with_borrow_mut(|(bounds, chunk_min)| {
        let n_chunks = len.div_ceil(LANES);
        bounds.resize(bounds.len().max(n_chunks * LANES), 0.0);
        chunk_min.resize(chunk_min.len().max(n_chunks), 0.0);
        let (bounds, chunk_min) = (&mut bounds[..n_chunks * LANES], &mut chunk_min[..n_chunks]);
        search(centres, len, f, w, bounds, chunk_min)
    })
}

std::thread_local! {
    /// Per-thread scratch, as the old search had it: the bound of each centre and the smallest
    /// of each chunk.
    static SCRATCH: std::cell::RefCell<(Vec<f32>, Vec<f32>)> = const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
}

fn search(
    centres: &Centres,
    len: usize,
    f: &[f32; N_DIMS],
    w: &[f32; N_DIMS],
    bounds: &mut [f32],
    chunk_min: &mut [f32],
) -> Option<(usize, f32)> {
    let query = BoundQuery::new(f, w);
    pulp::Arch::new().dispatch(BoundPass {
        query: &query,
        blocks: centres.blocks(),
        len,
        bounds: &mut *bounds,
        chunk_min: &mut *chunk_min,
    });
    let bounds = &bounds[..len];
    let m = min_value(chunk_min);
    let chunk = chunk_min.iter().position(|&b| b == m).unwrap_or(0);
    let seed = (chunk * LANES..bounds.len()).find(|&i| bounds[i] == m).unwrap_or(0);
    let exact = |i: usize| distance_with(f, |j| centres.get(i, j), w);
    let mut best = (seed, exact(seed));
    for (c, &cm) in chunk_min.iter().enumerate() {
        if cm > best.1 {
            continue;
        }
        let base = c * LANES;
        let d8 = chunk_distances(f, w, &centres.blocks()[base / LANES * STRIDE..]);
        for (t, &d) in d8.iter().enumerate().take(len - base) {
            let i = base + t;
            if d < best.1 || (d == best.1 && i < best.0) {
                best = (i, d);
            }
        }
    }
    Some(best)
}
