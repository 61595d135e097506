//! The on-line traversability clusterer of Kim et al. (seed 003, sections III-D and III-E):
//! Algorithm 1, its weighted chi-square distance, the base classifier `h(f)` of equation 2 and
//! the cell vote `H(g)` of equation 1.
//!
//! # Features
//!
//! A feature is the 13-D patch vector `f = [f_H, f_T]` of section III-F (see
//! [`crate::features::patches`]): indices `0..5` are the height histogram `f_H`
//! ([`N_HEIGHT_BINS`]), indices `5..13` the Laws-texture histogram `f_T`
//! ([`N_TEXTURE_BINS`]). Values must be finite and in `[0, MAX_VALUE]`; each histogram normally
//! sums to 1, but that is not required.
//!
//! # Distance (section III-D)
//!
//! ```text
//! D(f, c_i) = w Σ_{j=1}^{8} (c_i^j - f^j)^2 / (2 (c_i^j + f^j))
//!       + (1 - w) Σ_{j=9}^{13} (c_i^j - f^j)^2 / (2 (c_i^j + f^j))
//! ```
//!
//! **Which part gets `w`.** The paper's sum over `j = 1..8` has eight terms and the text says
//! "we set w = 0.7 because the appearance features have more discriminative characteristics":
//! `w` multiplies the eight *texture* (appearance) bins and `1 - w` the five *height* bins. (The
//! formula's index order, texture first, disagrees with `f ≜ [f_H, f_T]`; the bin counts and the
//! sentence decide.) With `w = 0.7` texture weighs 0.7 and height 0.3. A term whose two values
//! are both 0 is 0. For histograms summing to 1 each sum is at most 1, so `D ∈ [0, 1]`.
//! [`chi_square`] computes it in `f32`.
//!
//! # Algorithm 1, step by step
//!
//! The paper's pseudo-code, and where each line lives in [`OnlineClusterer::update`]:
//!
//! 1. *"For each feature f of a patch on the image, if the number of cluster is zero, then make
//!    new cluster center f."* — `update` is called once per feature ([`OnlineClusterer::partial_fit`]
//!    loops over rows in order). With no cluster, `f` becomes a centre with `f`'s label and count
//!    1 ([`Action::Created`]); nothing else happens for that feature.
//! 2. *"If the number of cluster reaches a given maximum number, then set fixed radius,
//!    r = r × 2. It enforces the criteria of adding new center."* — read as the guard of step 5:
//!    when `f` would become a new centre (its nearest centre is farther than `r`) while the
//!    number of clusters has reached `max_clusters`, `r` doubles, repeatedly, until `f` lies
//!    within `r` of its nearest centre; steps 3-4 then apply to that centre. So a new centre is
//!    never added at the cap and memory is bounded by `max_clusters` (the "finite storage"
//!    of section III-D). `r` never shrinks. [`Step`] reports how many doublings a feature caused.
//!    (Doubling on *every* feature while at the cap, the other reading, would double `r` on each
//!    of the next few features whatever they are, pass the largest possible distance 1 within
//!    five features and freeze the model; and it would still add centres beyond the cap.)
//! 3. *"If the minimum distance between f and a cluster center c_i, D(f, c_i) ≤ r as well as
//!    the label of f and c_i is the same, then update the center of c_i."* — `c_i` is the
//!    nearest centre over *both* label sets (ties: the older centre). The update is the running
//!    mean `c_i ← c_i + (f − c_i) / (n_i + 1)`, `n_i ← n_i + 1`, so a centre is the mean of the
//!    examples it absorbed ([`Action::Updated`]).
//! 4. *"If the label of f and c_i is different, then reduce the number of example in c_i by 1.
//!    If the number of examples in c_i reaches zero, then remove c_i."* — same nearest `c_i`,
//!    within `r`, other label: `n_i ← n_i − 1` ([`Action::Decremented`]), and at zero the
//!    cluster is removed ([`Action::Removed`]; the others keep their order). The feature itself is
//!    not stored: a conflicting example only erodes the cluster it lands in.
//! 5. *"If D(f, c_i) > r, then make new cluster center f."* — below the cap, `f` becomes a new
//!    centre with its label and count 1 ([`Action::Created`]).
//!
//! "Separate sets of clusters are maintained for positive and negative examples": every
//! cluster carries its label, and prediction looks for the nearest centre of each label.
//!
//! # Classifier (section III-E)
//!
//! For a feature `f`, `d_T = D(f, c_T)` and `d_NT = D(f, c_NT)` are the distances to the
//! nearest traversable and non-traversable centres (`+inf` when a set is empty).
//!
//! * **Unknown.** `f` is *unknown* ("sufficiently far from all available training samples",
//!   section IV-C) when `min(d_T, d_NT) > r_unknown`, where `r_unknown` is
//!   [`ClusterConfig::unknown_radius`] or, when that is `None`, the current radius `r` of
//!   Algorithm 1 (the radius within which a feature would join a cluster). With no cluster at
//!   all every feature is unknown.
//! * **Equation 2**, `h(f) = I[d_NT / d_T ≥ θ']` with `θ'` = [`ClusterConfig::ratio_threshold`],
//!   evaluated as `d_NT ≥ θ' d_T` (no division; `d_T = 0` gives 1, and so does
//!   `d_T = d_NT = 0`). A known feature is traversable iff `h(f) = 1`.
//! * **Score** for ROC curves: `s = (d_NT − d_T) / (d_NT + d_T)` in `[−1, 1]`, +1 when only
//!   traversable clusters exist, −1 when only non-traversable ones do, 0 when both distances are
//!   0 or no cluster exists. `s` is a monotone function of the ratio `q = d_NT / d_T`
//!   (`s = (q − 1)/(q + 1)`), so thresholding `s` at `(θ' − 1)/(θ' + 1)` is equation 2
//!   (up to rounding), and sweeping it sweeps `θ'`.
//! * **Equation 1**, `H(g) = I[(Σ_i h(f_i)) / n ≥ θ]` with `θ` =
//!   [`ClusterConfig::vote_threshold`], over the features of cell `g` ([`OnlineClusterer::classify_cells`]).
//!   Unknown features abstain: `n` counts the cell's *known* features only, and a cell with no
//!   known feature (including a cell that received none) is unknown. Otherwise the cell is
//!   traversable iff `n_T ≥ θ n` (so with `θ = 0.5` a tie is traversable).
//!
//! # Determinism and speed
//!
//! Training is sequential in row order and bit-reproducible. Prediction is parallel over rows
//! (rayon) and each row's result is independent of the thread count. Centres are stored as
//! structure of arrays in blocks of eight (`centres.rs`), and every search is branch-free vector
//! code dispatched at run time to AVX2 (8 `f32` lanes) where the CPU has it (`pulp`; the x86-64
//! baseline is SSE2, 4 lanes; the same bits either way: no fused or reordered operations).
//! Prediction (the nearest centre of each label) is an exhaustive exact search. Training's
//! nearest centre (over both labels) is exhaustive below 512 centres; from 512 on it first
//! computes, per centre, a lower bound of `D` that needs no division per bin (Cauchy-Schwarz on
//! each histogram; [`distance`] explains it and why it never exceeds the `f32` distance), and
//! takes exact distances only for the chunks of eight whose smallest bound does not exceed the
//! best distance found so far. Exact distances are always summed term by term in index order as
//! [`chi_square`] does, so results are bit for bit those of a plain scalar search (tested
//! against one); see `benches/cluster.rs`, `examples/cluster_rate.rs` and BENCHMARKS.md.

mod centres;
mod clusterer;
mod config;
pub mod distance;
mod reference;
mod vote;

pub use self::clusterer::{Action, Cluster, FeaturePrediction, OnlineClusterer, Step};
pub use self::config::ClusterConfig;
pub use self::distance::{chi_square, MAX_VALUE};
pub use self::vote::{vote_cells, CellVote, Prediction};
// The patch features define the feature's dimension; re-exported here for the clusterer's users.
pub use crate::features::patches::{N_DIMS, N_HEIGHT_BINS, N_TEXTURE_BINS};

#[cfg(test)]
mod tests;
