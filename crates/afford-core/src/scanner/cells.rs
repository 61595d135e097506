use crate::error::CoreError;
use crate::features::traversability::{GRID_COLS, GRID_ROWS};

/// A half-open rectangle of full-resolution pixels: rows `row0..row1`, columns `col0..col1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    /// First row.
    pub row0: usize,
    /// One past the last row.
    pub row1: usize,
    /// First column.
    pub col0: usize,
    /// One past the last column.
    pub col1: usize,
}

/// Cells of the 30 x 30 traversability grid to scan, as `(row, col)` pairs.
///
/// On a `height x width` image cell `(r, c)` covers rows `r * height / 30 ..` and columns
/// `c * width / 30 ..` (24 x 24 pixels at 720 x 720), which needs both sides divisible by 30.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CellSelection {
    cells: Vec<(usize, usize)>,
}

impl CellSelection {
    /// Validates the pairs, sorts them and drops duplicates.
    pub fn new(mut cells: Vec<(usize, usize)>) -> Result<Self, CoreError> {
        for &(r, c) in &cells {
            if r >= GRID_ROWS || c >= GRID_COLS {
                return Err(CoreError::invalid(
                    "cells",
                    format!("({r}, {c})"),
                    format!("cell indices must be in [0, {GRID_ROWS}) x [0, {GRID_COLS})"),
                ));
            }
        }
        cells.sort_unstable();
        cells.dedup();
        Ok(CellSelection { cells })
    }

    /// All 900 cells.
    pub fn all() -> Self {
        CellSelection { cells: (0..GRID_ROWS).flat_map(|r| (0..GRID_COLS).map(move |c| (r, c))).collect() }
    }

    /// The sorted, distinct cells.
    pub fn cells(&self) -> &[(usize, usize)] {
        &self.cells
    }

    /// The pixel rectangles of the cells on a `height x width` image.
    pub fn pixel_rects(&self, height: usize, width: usize) -> Result<Vec<PixelRect>, CoreError> {
        // Each cell must cover whole 2x2 blocks of the downscale.
        if !height.is_multiple_of(2 * GRID_ROWS) || !width.is_multiple_of(2 * GRID_COLS) {
            return Err(CoreError::invalid(
                "cells",
                format!("{height}x{width} image"),
                format!("scanning cells needs height and width divisible by {}", 2 * GRID_ROWS),
            ));
        }
        let (ch, cw) = (height / GRID_ROWS, width / GRID_COLS);
        Ok(self
            .cells
            .iter()
            .map(|&(r, c)| PixelRect { row0: r * ch, row1: (r + 1) * ch, col0: c * cw, col1: (c + 1) * cw })
            .collect())
    }
}
