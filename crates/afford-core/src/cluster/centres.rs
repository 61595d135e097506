//! [`Centres`]: the cluster centres in chunks of [`LANES`], structure of arrays within a chunk.
//!
//! Chunk `c` holds centres `8c .. 8c + 8` as one contiguous block of [`STRIDE`] values: for each
//! dimension `j` the eight centres' values (`block[j * 8 + t]`), then the eight sums of their
//! height bins and the eight sums of their texture bins (for the distance bound). The bound
//! kernel reads one block per chunk at fixed offsets, so it loads no per-column pointers and
//! checks no per-column bounds; lanes past the last centre are zeros.

use super::distance::{group_sums, LANES};
use super::N_DIMS;

/// Values per chunk: 13 dimensions and 2 group sums, 8 lanes each.
pub(crate) const STRIDE: usize = (N_DIMS + 2) * LANES;
/// Offset of the height-bin sums in a block.
pub(crate) const SUM_H: usize = N_DIMS * LANES;
/// Offset of the texture-bin sums in a block.
pub(crate) const SUM_T: usize = (N_DIMS + 1) * LANES;

/// The centres, oldest first.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Centres {
    blocks: Vec<f32>,
    len: usize,
}

impl Centres {
    /// The blocks, `len.div_ceil(8)` of them.
    pub fn blocks(&self) -> &[f32] {
        &self.blocks
    }

    #[inline(always)]
    fn at(i: usize, j: usize) -> usize {
        (i / LANES) * STRIDE + j * LANES + i % LANES
    }

    /// Value `j` of centre `i`.
    #[inline(always)]
    pub fn get(&self, i: usize, j: usize) -> f32 {
        self.blocks[Self::at(i, j)]
    }

    /// Centre `i`.
    pub fn center(&self, i: usize) -> [f32; N_DIMS] {
        std::array::from_fn(|j| self.get(i, j))
    }

    /// Overwrites centre `i` (and its group sums).
    pub fn set(&mut self, i: usize, c: &[f32; N_DIMS]) {
        for (j, &v) in c.iter().enumerate() {
            self.blocks[Self::at(i, j)] = v;
        }
        let (h, t) = group_sums(c);
        self.blocks[Self::at(i, N_DIMS)] = h;
        self.blocks[Self::at(i, N_DIMS + 1)] = t;
    }

    /// Appends a centre.
    pub fn push(&mut self, c: &[f32; N_DIMS]) {
        if self.len.is_multiple_of(LANES) {
            self.blocks.resize(self.blocks.len() + STRIDE, 0.0);
        }
        self.len += 1;
        self.set(self.len - 1, c);
    }

    /// Removes centre `i`, keeping the others in order (a rare step: O(len)).
    pub fn remove(&mut self, i: usize) {
        for k in i..self.len - 1 {
            for j in 0..N_DIMS + 2 {
                self.blocks[Self::at(k, j)] = self.blocks[Self::at(k + 1, j)];
            }
        }
        let last = self.len - 1;
        for j in 0..N_DIMS + 2 {
            self.blocks[Self::at(last, j)] = 0.0;
        }
        self.len -= 1;
        if self.len.is_multiple_of(LANES) {
            self.blocks.truncate(self.len / LANES * STRIDE);
        }
    }
}
