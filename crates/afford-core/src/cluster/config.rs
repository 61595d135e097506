//! [`ClusterConfig`]: the parameters of Algorithm 1 and of the classifier.

use super::{N_DIMS, N_HEIGHT_BINS};
use crate::error::CoreError;

/// Parameters of the clusterer and classifier (defaults: the paper's where it gives them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusterConfig {
    /// Initial radius `r` of Algorithm 1 (the paper: 0.05). In `(0, inf)`.
    pub radius: f32,
    /// The cap on the number of clusters (both labels together), at least 1.
    pub max_clusters: usize,
    /// Weight `w` of the texture part of the distance; `1 - w` weighs the height part (the
    /// paper: 0.7). In `[0, 1]`.
    pub weight: f32,
    /// `θ'` of equation 2: a feature is traversable iff `d_NT ≥ θ' d_T`. In `(0, inf)`; 1 means
    /// the nearer label wins.
    pub ratio_threshold: f32,
    /// `θ` of equation 1: a cell is traversable iff at least this fraction of its known features
    /// is. In `[0, 1]`.
    pub vote_threshold: f32,
    /// Distance beyond which a feature is unknown; `None`: the current radius of Algorithm 1.
    pub unknown_radius: Option<f32>,
}

impl Default for ClusterConfig {
    fn default() -> Self {
        ClusterConfig {
            radius: 0.05,
            max_clusters: 1000,
            weight: 0.7,
            ratio_threshold: 1.0,
            vote_threshold: 0.5,
            unknown_radius: None,
        }
    }
}

impl ClusterConfig {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), CoreError> {
        let positive = |name: &str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(CoreError::invalid(name, v, "must be finite and > 0"))
            }
        };
        let unit = |name: &str, v: f32| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(CoreError::invalid(name, v, "must be in [0, 1]"))
            }
        };
        positive("radius", self.radius)?;
        if self.max_clusters == 0 {
            return Err(CoreError::invalid("max_clusters", self.max_clusters, "must be at least 1"));
        }
        unit("weight", self.weight)?;
        positive("ratio_threshold", self.ratio_threshold)?;
        unit("vote_threshold", self.vote_threshold)?;
        if let Some(r) = self.unknown_radius {
            if !(r.is_finite() && r >= 0.0) {
                return Err(CoreError::invalid("unknown_radius", r, "must be finite and >= 0, or None"));
            }
        }
        Ok(())
    }

    /// Per-dimension factors: `(1 - w) / 2` on the height bins, `w / 2` on the texture bins.
    pub(crate) fn dim_weights(&self) -> [f32; N_DIMS] {
        let mut w = [0.0; N_DIMS];
        for (j, v) in w.iter_mut().enumerate() {
            *v = if j < N_HEIGHT_BINS { (1.0 - self.weight) * 0.5 } else { self.weight * 0.5 };
        }
        w
    }
}
