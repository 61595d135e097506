//! The 35,100 traversability features of seed 000, section 4.1.

/// Rows of the feature grid.
pub const GRID_ROWS: usize = 30;
/// Columns of the feature grid.
pub const GRID_COLS: usize = 30;
