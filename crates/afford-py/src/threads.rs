//! Running a call with the GIL released, optionally inside a rayon pool of a given size.
//!
//! rayon's global pool is sized once, when it first starts (by `RAYON_NUM_THREADS` or the
//! number of cores). A `threads=n` argument instead runs the call inside a dedicated pool of
//! `n` threads, built on first use and kept for the life of the process, so a benchmark can
//! measure one thread and all cores in the same process.
//!
//! [`detached_interruptible`] is the form for calls that run for seconds (batch episode
//! collection, the ReliefF fit): Ctrl-C stops them and becomes `KeyboardInterrupt`.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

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

/// How often a long call wakes up to look for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Like [`detached`], for long calls that can stop early: `f` runs on a worker thread with a
/// cancel flag while the calling thread checks for signals every 50 ms. On Ctrl-C it sets the
/// flag, waits for `f` to stop (it returns at its next check) and returns `KeyboardInterrupt`
/// (or whatever the signal handler raised). Signals are only seen on Python's main thread.
pub fn detached_interruptible<T, E, F>(py: Python<'_>, threads: Option<usize>, f: F) -> BindResult<T>
where
    T: Send,
    E: Into<BindError> + Send,
    F: FnOnce(&AtomicBool) -> Result<T, E> + Send,
{
    let pool = threads.map(pool).transpose()?;
    let cancel = AtomicBool::new(false);
    let (result, interrupt) = py.detach(|| {
        std::thread::scope(|scope| {
            let (done_tx, done_rx) = mpsc::sync_channel::<()>(1);
            let cancel = &cancel;
            let worker = scope.spawn(move || {
                let out = match pool {
                    None => f(cancel),
                    Some(pool) => pool.install(|| f(cancel)),
                };
                // The receiver lives until after join; a send error cannot happen.
                let _ = done_tx.send(());
                out
            });
            let mut interrupt = None;
            while let Err(RecvTimeoutError::Timeout) = done_rx.recv_timeout(SIGNAL_POLL) {
                if interrupt.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        cancel.store(true, Ordering::Relaxed);
                        interrupt = Some(e);
                    }
                }
            }
            (worker.join(), interrupt)
        })
    });
    if let Some(interrupt) = interrupt {
        return Err(BindError::Py(interrupt));
    }
    match result {
        Ok(out) => out.map_err(Into::into),
        // Library code does not panic; if it ever does, keep the panic (PyO3 reports it).
        Err(panic) => std::panic::resume_unwind(panic),
    }
}
