//! Timed pure-Rust loops for benchmarks/vector_throughput.py (private functions).

use pyo3::prelude::*;
use pyo3::types::PyDict;

use core::bench::{bench_parallel_reference, bench_physics_only, bench_rollout, BenchActions};
use latticeweld_core as core;

use crate::conversions::config_from;
use crate::error::{guarded, IntoPy};

/// The pure-Rust batch loop (no Python inside): `steps` batched steps, in seconds.
#[pyfunction]
#[pyo3(signature = (task, num_envs, num_threads, steps, actions="random", seed=0, **kwargs))]
#[allow(clippy::too_many_arguments)]
pub fn _bench_rust_rollout(
    py: Python<'_>,
    task: &str,
    num_envs: usize,
    num_threads: usize,
    steps: usize,
    actions: &str,
    seed: u64,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<f64> {
    let cfg = config_from(task, kwargs)?;
    let actions = BenchActions::parse(actions).py()?;
    py.detach(|| guarded(|| bench_rollout(&cfg, num_envs, num_threads, steps, actions, seed)))
}

/// The same plant's physics alone (RK4 substeps, no sensors or metrics), in seconds.
#[pyfunction]
#[pyo3(signature = (task, num_envs, num_threads, steps, seed=0))]
pub fn _bench_physics_only(
    py: Python<'_>,
    task: &str,
    num_envs: usize,
    num_threads: usize,
    steps: usize,
    seed: u64,
) -> PyResult<f64> {
    let cfg = config_from(task, None)?;
    py.detach(|| guarded(|| bench_physics_only(&cfg, num_envs, num_threads, steps, seed)))
}

/// The machine's parallel ceiling on a pure arithmetic loop: (1-thread s, n-thread s).
#[pyfunction]
pub fn _bench_parallel_reference(
    py: Python<'_>,
    iterations: u64,
    num_threads: usize,
) -> (f64, f64) {
    py.detach(|| bench_parallel_reference(iterations, num_threads))
}

/// Bytes of one env instance: its struct plus its heap (seam path), without the bead.
#[pyfunction]
pub fn _env_size_bytes(task: &str) -> PyResult<usize> {
    let env = core::env::Env::new(config_from(task, None)?).py()?;
    Ok(std::mem::size_of::<core::env::Env>() + env.path().heap_bytes())
}
