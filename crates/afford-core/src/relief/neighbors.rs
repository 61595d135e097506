//! Step 3: the nearest hits and misses of every instance.

use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use super::{check_cancel, Classes};
use crate::error::CoreError;

/// Every instance's neighbours, `k` per class.
#[derive(Debug, Clone)]
pub(super) struct Neighbors {
    /// Neighbours per instance and class: `groups[(i * n_classes + c) * k + r]` is the `r`-th
    /// nearest instance of class `c` to instance `i` (its hits when `c` is its own class).
    pub groups: Vec<usize>,
    /// Per instance, all its neighbours in order of increasing distance.
    pub ordered: Vec<Vec<usize>>,
    /// `k`.
    pub k: usize,
}

impl Neighbors {
    /// Walks each instance's other instances by increasing distance (equal distances by
    /// index) and keeps the first `k` of every class. Requires `k` smaller than every class.
    /// `Cancelled` if `cancel` is set before an instance starts.
    pub fn find(
        dist: &[f64],
        n: usize,
        classes: &Classes,
        k: usize,
        cancel: &AtomicBool,
    ) -> Result<Neighbors, CoreError> {
        let nc = classes.count;
        let per_instance: Vec<(Vec<usize>, Vec<usize>)> = (0..n)
            .into_par_iter()
            .map(|i| {
                check_cancel(cancel)?;
                let row = &dist[i * n..(i + 1) * n];
                let mut order: Vec<usize> = (0..n).filter(|&j| j != i).collect();
                order.sort_unstable_by(|&a, &b| row[a].total_cmp(&row[b]).then(a.cmp(&b)));
                let mut groups = vec![usize::MAX; nc * k];
                let mut filled = vec![0usize; nc];
                let mut ordered = Vec::with_capacity(nc * k);
                let mut remaining = nc * k;
                for j in order {
                    let c = classes.id[j];
                    if filled[c] < k {
                        groups[c * k + filled[c]] = j;
                        filled[c] += 1;
                        ordered.push(j);
                        remaining -= 1;
                        if remaining == 0 {
                            break;
                        }
                    }
                }
                Ok((groups, ordered))
            })
            .collect::<Result<_, CoreError>>()?;
        let mut groups = Vec::with_capacity(n * nc * k);
        let mut ordered = Vec::with_capacity(n);
        for (g, o) in per_instance {
            groups.extend(g);
            ordered.push(o);
        }
        Ok(Neighbors { groups, ordered, k })
    }
}
