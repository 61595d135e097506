//! The classifier's answers and the cell vote of equation 1.

/// A feature's traversability: the three answers of the classifier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Prediction {
    /// `h(f) = 1` (or `H(g) = 1` for a cell).
    Traversable,
    /// `h(f) = 0` (or `H(g) = 0`).
    NonTraversable,
    /// Far from every cluster (or a cell without a known feature).
    Unknown,
}

impl Prediction {
    /// The integer code used by the Python layer: 1 traversable, 0 non-traversable, -1 unknown.
    pub fn code(self) -> i8 {
        match self {
            Prediction::Traversable => 1,
            Prediction::NonTraversable => 0,
            Prediction::Unknown => -1,
        }
    }
}

/// The vote of one cell (equation 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CellVote {
    /// `H(g)`, or unknown without a known feature.
    pub label: Prediction,
    /// Known features predicted traversable.
    pub n_traversable: u32,
    /// Known features (the `n` of equation 1).
    pub n_known: u32,
    /// All features assigned to the cell, unknown ones included.
    pub n_features: u32,
}

/// Equation 1 given per-feature labels (see [`super::OnlineClusterer::classify_cells`]); cell
/// ids must be `< n_cells` or negative (ignored).
pub fn vote_cells(
    predictions: &[super::FeaturePrediction],
    cells: &[i64],
    n_cells: usize,
    vote_threshold: f32,
) -> Vec<CellVote> {
    let mut votes = vec![CellVote { label: Prediction::Unknown, n_traversable: 0, n_known: 0, n_features: 0 }; n_cells];
    for (p, &c) in predictions.iter().zip(cells) {
        let Ok(c) = usize::try_from(c) else { continue };
        let Some(v) = votes.get_mut(c) else { continue };
        v.n_features += 1;
        match p.label {
            Prediction::Traversable => {
                v.n_traversable += 1;
                v.n_known += 1;
            }
            Prediction::NonTraversable => v.n_known += 1,
            Prediction::Unknown => {}
        }
    }
    for v in &mut votes {
        v.label = if v.n_known == 0 {
            Prediction::Unknown
        } else if f64::from(v.n_traversable) >= f64::from(vote_threshold) * f64::from(v.n_known) {
            Prediction::Traversable
        } else {
            Prediction::NonTraversable
        };
    }
    votes
}
