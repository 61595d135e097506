//! Seed 002's model-based object tracker's hot kernels (section 5.2); the tracker itself (its
//! model, the on-line learning, the confidence, re-detection) is `afford.grasping.tracker`.
//!
//! | file        | what |
//! |-------------|------|
//! | `search.rs` | [`search_window`]: the colour likelihood of a window's pixels (a ratio-histogram lookup), its summed-area table and the coarse-to-fine search of the box whose mean likelihood most exceeds its surrounding ring's; [`box_histograms`]: the colour histograms of a box and of its ring |
//!
//! Colours are RGB quantised to `n` levels per channel (`n` a power of two in [2, 64]): bin
//! `((r >> s) n + (g >> s)) n + (b >> s)` with `s = log2(256 / n)`. Boxes are inclusive pixel
//! rectangles ([`PixelBox`]). Every result equals the numpy reference of
//! `afford.grasping.tracker` bit for bit (same summation order, same ties).

mod search;

pub use self::search::{box_histograms, colour_bin, search_window, BoxHistograms, Candidate, PixelBox, WindowSearch};
