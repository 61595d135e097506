//! Running a call with the GIL released, optionally inside a rayon pool of a given size.
//!
//! rayon's global pool is sized once, when it first starts (by `RAYON_NUM_THREADS` or the
//! number of cores). A `threads=n` argument instead runs the call inside a dedicated pool of
//! `n` threads, built on first use and kept for the life of the process, so a benchmark can
//! measure one thread and all cores in the same process.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use afford_core::CoreError;
use pyo3::prelude::*;
use rayon::{ThreadPool, ThreadPoolBuilder};

use crate::errors::{BindError, BindResult};

/// Largest accepted `threads` value.
pub const MAX_THREADS: usize = 1024;

static POOLS: Mutex<BTreeMap<usize, Arc<ThreadPool>>> = Mutex::new(BTreeMap::new());

fn pool(threads: usize) -> BindResult<Arc<ThreadPool>> {
    if threads == 0 || threads > MAX_THREADS {
        return Err(CoreError::invalid("threads", threads, format!("must be in [1, {MAX_THREADS}] or None")).into());
    }
    // A poisoned lock only means another thread panicked while holding it; the map is intact.
    let mut pools = POOLS.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(pool) = pools.get(&threads) {
        return Ok(Arc::clone(pool));
    }
    let pool = ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("afford-{i}"))
        .build()
        .map_err(|e| BindError::ThreadPool(format!("could not start a pool of {threads} threads: {e}")))?;
    let pool = Arc::new(pool);
    pools.insert(threads, Arc::clone(&pool));
    Ok(pool)
}

/// Runs `f` with the GIL released: on rayon's global pool (`threads = None`) or on a pool of
/// exactly `threads` threads.
pub fn detached<T, E, F>(py: Python<'_>, threads: Option<usize>, f: F) -> BindResult<T>
where
    T: Send,
    E: Into<BindError> + Send,
    F: FnOnce() -> Result<T, E> + Send,
{
    let pool = threads.map(pool).transpose()?;
    let result = py.detach(move || match pool {
        None => f(),
        Some(pool) => pool.install(f),
    });
    result.map_err(Into::into)
}
