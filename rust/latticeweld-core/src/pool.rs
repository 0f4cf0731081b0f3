//! A persistent worker pool of a fixed size (rayon), shared by clones. Work is split into
//! contiguous chunks, each item processed by exactly one call, so the split never changes
//! results.

use std::sync::Arc;

use rayon::prelude::*;

use crate::error::{Error, Result};

/// The largest batch.
pub const MAX_ENVS: usize = 1 << 20;

/// A batch size in [1, MAX_ENVS], or an error naming `num_envs`.
pub fn check_num_envs(num_envs: usize) -> Result<()> {
    if num_envs == 0 || num_envs > MAX_ENVS {
        return Err(Error::invalid("num_envs", num_envs, "[1, 1048576]"));
    }
    Ok(())
}

/// Default worker count: the available cores.
pub fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Below this many items one thread is faster than waking the pool.
const MIN_PARALLEL: usize = 32;

#[derive(Clone, Debug)]
pub struct Workers {
    pool: Option<Arc<rayon::ThreadPool>>,
    threads: usize,
}

impl Workers {
    pub fn new(threads: usize) -> Result<Self> {
        if threads == 0 || threads > 256 {
            return Err(Error::invalid("num_threads", threads, "[1, 256]"));
        }
        let pool = if threads > 1 {
            Some(Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .thread_name(|i| format!("latticeweld-{i}"))
                    .build()
                    .map_err(|e| {
                        Error::InvalidState(format!("cannot start {threads} worker threads: {e}"))
                    })?,
            ))
        } else {
            None
        };
        Ok(Self { pool, threads })
    }

    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Runs `f` on contiguous chunks of `items`, one chunk per worker.
    pub fn for_chunks<T: Send, F>(&self, items: &mut [T], f: F)
    where
        F: Fn(&mut [T]) + Sync,
    {
        let n = items.len();
        match &self.pool {
            Some(pool) if n >= MIN_PARALLEL => {
                let chunk = n.div_ceil(self.threads);
                pool.install(|| items.par_chunks_mut(chunk).for_each(&f));
            }
            _ => f(items),
        }
    }
}
