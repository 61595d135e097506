//! The index layout of the feature vector: cell-major, 39 values per cell.

use super::{FEATURES_PER_CELL, GRID_COLS, GRID_ROWS, N_BINS, N_FEATURES};

/// What a feature measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeatureGroup {
    /// The smallest downscaled range in the cell (m); offset 0 in the cell's block.
    DistanceMin,
    /// The largest downscaled range in the cell (m); offset 1.
    DistanceMax,
    /// The mean downscaled range in the cell (m); offset 2.
    DistanceMean,
    /// A bin of the latitude histogram (frequency); offsets 3 .. 21.
    Phi,
    /// A bin of the longitude histogram (frequency); offsets 21 .. 39.
    Theta,
}

impl FeatureGroup {
    /// The group's part of a feature name: `dist_min`, `dist_max`, `dist_mean`, `phi`, `theta`.
    pub fn as_str(self) -> &'static str {
        match self {
            FeatureGroup::DistanceMin => "dist_min",
            FeatureGroup::DistanceMax => "dist_max",
            FeatureGroup::DistanceMean => "dist_mean",
            FeatureGroup::Phi => "phi",
            FeatureGroup::Theta => "theta",
        }
    }
}

/// Where a feature index points: its grid cell, group and histogram bin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FeatureInfo {
    /// Grid row, 0 at the top.
    pub row: usize,
    /// Grid column, 0 at the far left.
    pub col: usize,
    /// What the feature measures.
    pub group: FeatureGroup,
    /// Histogram bin in `0..18`; 0 for the distances.
    pub bin: usize,
}

/// The first index of cell `(row, col)`'s block of [`FEATURES_PER_CELL`] features:
/// `(row * 30 + col) * 39`.
///
/// Out-of-grid arguments give an index at or beyond [`N_FEATURES`].
pub fn feature_index(row: usize, col: usize) -> usize {
    (row * GRID_COLS + col) * FEATURES_PER_CELL
}

/// The cell, group and bin of feature `index`, or `None` if `index >= N_FEATURES`.
pub fn feature_info(index: usize) -> Option<FeatureInfo> {
    if index >= N_FEATURES {
        return None;
    }
    let cell = index / FEATURES_PER_CELL;
    let (row, col) = (cell / GRID_COLS, cell % GRID_COLS);
    debug_assert!(row < GRID_ROWS);
    let (group, bin) = match index % FEATURES_PER_CELL {
        0 => (FeatureGroup::DistanceMin, 0),
        1 => (FeatureGroup::DistanceMax, 0),
        2 => (FeatureGroup::DistanceMean, 0),
        k if k < 3 + N_BINS => (FeatureGroup::Phi, k - 3),
        k => (FeatureGroup::Theta, k - 3 - N_BINS),
    };
    Some(FeatureInfo { row, col, group, bin })
}

/// The name of feature `index`, e.g. `r12c15_dist_min` or `r12c15_phi_b07` (row, column and
/// bin zero-padded to two digits), or `None` if `index >= N_FEATURES`.
pub fn feature_name(index: usize) -> Option<String> {
    let info = feature_info(index)?;
    let cell = format!("r{:02}c{:02}_{}", info.row, info.col, info.group.as_str());
    Some(match info.group {
        FeatureGroup::Phi | FeatureGroup::Theta => format!("{cell}_b{:02}", info.bin),
        _ => cell,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_index_round_trips_through_its_info() {
        let mut names = std::collections::HashSet::new();
        for index in 0..N_FEATURES {
            let info = feature_info(index).expect("in range");
            let offset = match info.group {
                FeatureGroup::DistanceMin => 0,
                FeatureGroup::DistanceMax => 1,
                FeatureGroup::DistanceMean => 2,
                FeatureGroup::Phi => 3 + info.bin,
                FeatureGroup::Theta => 3 + N_BINS + info.bin,
            };
            assert_eq!(feature_index(info.row, info.col) + offset, index);
            assert!(names.insert(feature_name(index).expect("in range")));
        }
        assert_eq!(feature_info(N_FEATURES), None);
        assert_eq!(feature_name(N_FEATURES), None);
    }
}
