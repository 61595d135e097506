//! Step 2: the `n x n` distance matrix, tiled over samples x features.
//!
//! Continuous part: `c(i, j) = s_i + s_j - 2 m(i, j)` with `m(i, j) = sum_f min(z_if, z_jf)`
//! and `s_i = m(i, i)`, all in `f64` on the rescaled values `z`. Discrete part: the number of
//! differing integer codes. Each pair's sum runs in one fixed order (feature by feature
//! within a block of [`FEATURE_BLOCK`], blocks in order), whatever tile or thread computes
//! it; identical rows therefore get a distance of exactly 0.
//!
//! `z` is stored in panels of [`PANEL`] samples, feature-major inside a panel
//! (`z[panel][f][r]`), so that the micro-kernel compares a panel with a panel: one vector of
//! `PANEL` samples against each of the other panel's samples broadcast, `PANEL x PANEL`
//! independent accumulators, no reduction across lanes.

use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use super::attributes::{canonical, Attributes};
use super::{check_cancel, DataType};
use crate::error::CoreError;

/// Samples per panel of `z` (one side of the micro-kernel).
const PANEL: usize = 4;
/// Samples per tile side. Tiles of `TILE x TILE` pairs are the parallel work items.
const TILE: usize = 64;
/// Continuous features per cache block: a panel's block (`PANEL x FEATURE_BLOCK` `f64`,
/// 16 KB) stays in L1 while the other panels of the tile stream past it from L2.
const FEATURE_BLOCK: usize = 512;
/// Codes compared at once.
const CODE_LANES: usize = 16;
/// Codes per block: small enough that per-lane `u8` counters cannot overflow.
const CODE_BLOCK: usize = CODE_LANES * 255;
/// Rows are padded to whole panels (a multiple of the 2 x 2 code micro-kernel too).
const ROW_MULTIPLE: usize = PANEL;

/// Discrete values as integer codes (`u8` unless a feature has more than 256 values).
enum Codes {
    None,
    U8(Vec<u8>),
    U16(Vec<u16>),
    U32(Vec<u32>),
}

/// The rescaled continuous columns and coded discrete columns, rows padded with zeros.
pub(super) struct Prepared {
    n: usize,
    rows: usize,
    n_features: usize,
    /// Continuous features.
    nc: usize,
    /// Rescaled continuous values in panels: `z[(panel * nc + f) * PANEL + r]` is feature `f`
    /// of sample `panel * PANEL + r`.
    z: Vec<f64>,
    /// Discrete features (constants included).
    nd: usize,
    /// Discrete features that are not constant: only those are coded and compared.
    coded: usize,
    /// Row stride of the codes (`coded` rounded up to `CODE_LANES`).
    cs: usize,
    codes: Codes,
}

fn round_up(v: usize, m: usize) -> usize {
    v.div_ceil(m) * m
}

impl Prepared {
    /// Rescales and codes the columns of the finite row-major `x` (`n x p`).
    pub fn new(x: &[f32], n: usize, p: usize, attrs: &Attributes) -> Prepared {
        let rows = round_up(n, ROW_MULTIPLE);
        let cont: Vec<usize> = (0..p).filter(|&f| !attrs.discrete[f]).collect();
        let nd = (0..p).filter(|&f| attrs.discrete[f]).count();
        // A constant never differs: it counts in `nd` but needs no comparisons.
        let disc: Vec<usize> = (0..p).filter(|&f| attrs.discrete[f] && attrs.values[f].len() > 1).collect();
        let (nc, coded) = (cont.len(), disc.len());
        let cs = round_up(coded, CODE_LANES);
        let mut z = vec![0.0f64; rows * nc];
        if nc > 0 {
            z.par_chunks_mut(nc * PANEL).enumerate().for_each(|(panel, out)| {
                for r in 0..PANEL {
                    let i = panel * PANEL + r;
                    if i >= n {
                        break;
                    }
                    let row = &x[i * p..(i + 1) * p];
                    for (c, &f) in cont.iter().enumerate() {
                        // skrebate's pre_normalize: subtract the minimum, divide by the range.
                        out[c * PANEL + r] = (f64::from(row[f]) - attrs.min[f]) / attrs.range[f];
                    }
                }
            });
        }
        let most = disc.iter().map(|&f| attrs.values[f].len()).max().unwrap_or(0);
        let codes = if coded == 0 {
            Codes::None
        } else if most <= 1 << 8 {
            Codes::U8(code_matrix(x, n, rows, p, cs, &disc, attrs, |c| c as u8))
        } else if most <= 1 << 16 {
            Codes::U16(code_matrix(x, n, rows, p, cs, &disc, attrs, |c| c as u16))
        } else {
            Codes::U32(code_matrix(x, n, rows, p, cs, &disc, attrs, |c| c as u32))
        };
        Prepared { n, rows, n_features: p, nc, z, nd, coded, cs, codes }
    }

    /// The full symmetric distance matrix, row-major `n x n` (the diagonal is 0), or
    /// `Cancelled` if `cancel` is set before a tile starts.
    pub fn distance_matrix(&self, data_type: DataType, cancel: &AtomicBool) -> Result<Vec<f64>, CoreError> {
        let n = self.n;
        let blocks: Vec<(usize, usize)> =
            (0..self.rows).step_by(TILE).map(|s| (s, (s + TILE).min(self.rows))).collect();
        let tiles: Vec<(usize, usize)> = (0..blocks.len()).flat_map(|a| (0..=a).map(move |b| (a, b))).collect();
        let m_tiles: Vec<Vec<f64>> = if self.nc > 0 {
            each_tile(&tiles, cancel, |a, b| self.min_sum_tile(blocks[a], blocks[b]))?
        } else {
            Vec::new()
        };
        let h_tiles: Vec<Vec<u32>> = match &self.codes {
            Codes::None => Vec::new(),
            Codes::U8(c) => each_tile(&tiles, cancel, |a, b| count_tile(c, self.cs, blocks[a], blocks[b]))?,
            Codes::U16(c) => each_tile(&tiles, cancel, |a, b| count_tile(c, self.cs, blocks[a], blocks[b]))?,
            Codes::U32(c) => each_tile(&tiles, cancel, |a, b| count_tile(c, self.cs, blocks[a], blocks[b]))?,
        };
        // Gather the lower triangles of the min-sums and counts.
        let mut m = vec![0.0f64; if self.nc > 0 { n * n } else { 0 }];
        let mut h = vec![0u32; if self.coded > 0 { n * n } else { 0 }];
        for (t, &(a, b)) in tiles.iter().enumerate() {
            let ((i0, i1), (j0, j1)) = (blocks[a], blocks[b]);
            let tw = j1 - j0;
            for i in i0..i1.min(n) {
                for j in j0..j1.min(n).min(i + 1) {
                    let at = (i - i0) * tw + (j - j0);
                    if let Some(mt) = m_tiles.get(t) {
                        m[i * n + j] = mt[at];
                    }
                    if let Some(ht) = h_tiles.get(t) {
                        h[i * n + j] = ht[at];
                    }
                }
            }
        }
        let (p, nd) = (self.n_features as f64, self.nd as f64);
        let mut d = vec![0.0f64; n * n];
        d.par_chunks_mut(n).enumerate().for_each(|(i, row)| {
            for (j, out) in row.iter_mut().enumerate().take(i) {
                let c = if self.nc > 0 { (m[i * n + i] + m[j * n + j]) - 2.0 * m[i * n + j] } else { 0.0 };
                let count = if self.coded > 0 { f64::from(h[i * n + j]) } else { 0.0 };
                *out = match data_type {
                    DataType::Continuous => c,
                    // scipy's Hamming distance over all features.
                    DataType::Discrete => count / p,
                    // skrebate: hamming(discrete) * n_features + cityblock(continuous).
                    DataType::Mixed => (count / nd) * p + c,
                };
            }
        });
        // Mirror the lower triangle.
        for i in 0..n {
            for j in 0..i {
                d[j * n + i] = d[i * n + j];
            }
        }
        Ok(d)
    }

    /// `m(i, j)` for `i` in rows `ia`, `j` in rows `ja`, pairs with `j <= i` only (others 0).
    /// Row ranges start and end on panel boundaries.
    fn min_sum_tile(&self, ia: (usize, usize), ja: (usize, usize)) -> Vec<f64> {
        let (ti, tj) = (ia.1 - ia.0, ja.1 - ja.0);
        let diagonal = ia == ja;
        let nc = self.nc;
        let mut out = vec![0.0f64; ti * tj];
        let panel = |row: usize, f0: usize, f1: usize| {
            let q = row / PANEL;
            &self.z[(q * nc + f0) * PANEL..(q * nc + f1) * PANEL]
        };
        for f0 in (0..nc).step_by(FEATURE_BLOCK) {
            let f1 = (f0 + FEATURE_BLOCK).min(nc);
            for a in (0..ti).step_by(PANEL) {
                let pa = panel(ia.0 + a, f0, f1);
                let bend = if diagonal { a + PANEL } else { tj };
                for b in (0..bend).step_by(PANEL) {
                    let m = min_sum_panels(pa, panel(ja.0 + b, f0, f1));
                    for (q, mq) in m.iter().enumerate() {
                        for (r, &v) in mq.iter().enumerate() {
                            out[(a + r) * tj + b + q] += v;
                        }
                    }
                }
            }
        }
        out
    }
}

/// `tile(a, b)` for every tile, in parallel, kept in tile order. Each tile is computed whole
/// or not at all (`Cancelled` once `cancel` is set), so the check changes no kept value.
fn each_tile<T: Send>(
    tiles: &[(usize, usize)],
    cancel: &AtomicBool,
    tile: impl Fn(usize, usize) -> Vec<T> + Sync,
) -> Result<Vec<Vec<T>>, CoreError> {
    tiles.par_iter().map(|&(a, b)| check_cancel(cancel).map(|()| tile(a, b))).collect()
}

/// Codes of the discrete columns `disc`, row-major with stride `cs`, padded rows/columns 0.
#[allow(clippy::too_many_arguments)]
fn code_matrix<T: Copy + Default + Send>(
    x: &[f32],
    n: usize,
    rows: usize,
    p: usize,
    cs: usize,
    disc: &[usize],
    attrs: &Attributes,
    cast: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    let mut codes = vec![T::default(); rows * cs];
    codes.par_chunks_mut(cs).take(n).enumerate().for_each(|(i, out)| {
        let row = &x[i * p..(i + 1) * p];
        for (o, &f) in out.iter_mut().zip(disc) {
            let v = canonical(row[f]);
            let values = &attrs.values[f];
            // Every value of a discrete column is in its sorted value list.
            let code = values.binary_search_by(|probe| probe.total_cmp(&v)).unwrap_or_else(|at| at);
            *o = cast(code);
        }
    });
    codes
}

#[inline(always)]
fn min(a: f64, b: f64) -> f64 {
    // No NaN here; this form compiles to `minpd`.
    if a < b {
        a
    } else {
        b
    }
}

/// `m[q][r] = sum_f min(a[f][r], b[f][q])` for two panels (feature-major, [`PANEL`] samples
/// per feature), feature by feature. Not inlined: on its own LLVM vectorises it over `r`.
#[inline(never)]
fn min_sum_panels(a: &[f64], b: &[f64]) -> [[f64; PANEL]; PANEL] {
    let mut acc = [[0.0f64; PANEL]; PANEL];
    for (a, b) in a.as_chunks::<PANEL>().0.iter().zip(b.as_chunks::<PANEL>().0) {
        for q in 0..PANEL {
            for r in 0..PANEL {
                acc[q][r] += min(a[r], b[q]);
            }
        }
    }
    acc
}

/// Differing codes for `i` in rows `ia`, `j` in rows `ja` (pairs with `j <= i` only).
fn count_tile<T: Copy + PartialEq>(codes: &[T], cs: usize, ia: (usize, usize), ja: (usize, usize)) -> Vec<u32> {
    let (ti, tj) = (ia.1 - ia.0, ja.1 - ja.0);
    let diagonal = ia == ja;
    let mut out = vec![0u32; ti * tj];
    let row = |r: usize, f0: usize, f1: usize| &codes[r * cs + f0..r * cs + f1];
    for f0 in (0..cs).step_by(CODE_BLOCK) {
        let f1 = (f0 + CODE_BLOCK).min(cs);
        for a in (0..ti).step_by(2) {
            let (x0, x1) = (row(ia.0 + a, f0, f1), row(ia.0 + a + 1, f0, f1));
            let bend = if diagonal { a + 2 } else { tj };
            for b in (0..bend).step_by(2) {
                let (y0, y1) = (row(ja.0 + b, f0, f1), row(ja.0 + b + 1, f0, f1));
                let r = count_ne_2x2(x0, x1, y0, y1);
                out[a * tj + b] += r[0];
                out[a * tj + b + 1] += r[1];
                out[(a + 1) * tj + b] += r[2];
                out[(a + 1) * tj + b + 1] += r[3];
            }
        }
    }
    out
}

/// Number of positions where the codes differ, for the four pairs of `(x0, x1) x (y0, y1)`.
/// Slices have one length, a multiple of [`CODE_LANES`] and at most [`CODE_BLOCK`].
#[inline(never)]
fn count_ne_2x2<T: Copy + PartialEq>(x0: &[T], x1: &[T], y0: &[T], y1: &[T]) -> [u32; 4] {
    let (mut s00, mut s01, mut s10, mut s11) =
        ([0u8; CODE_LANES], [0u8; CODE_LANES], [0u8; CODE_LANES], [0u8; CODE_LANES]);
    let (x0, x1, y0, y1) = (
        x0.as_chunks::<CODE_LANES>().0,
        x1.as_chunks::<CODE_LANES>().0,
        y0.as_chunks::<CODE_LANES>().0,
        y1.as_chunks::<CODE_LANES>().0,
    );
    for (((a0, a1), b0), b1) in x0.iter().zip(x1).zip(y0).zip(y1) {
        for l in 0..CODE_LANES {
            s00[l] += u8::from(a0[l] != b0[l]);
            s01[l] += u8::from(a0[l] != b1[l]);
            s10[l] += u8::from(a1[l] != b0[l]);
            s11[l] += u8::from(a1[l] != b1[l]);
        }
    }
    [s00, s01, s10, s11].map(|a| a.iter().map(|&v| u32::from(v)).sum())
}
