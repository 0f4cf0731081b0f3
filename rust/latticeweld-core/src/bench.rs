//! Timed loops for `benchmarks/vector_throughput.py` (feature `bench`, which the binding
//! enables): the full batched env, the same plant's physics alone, and the machine's own
//! parallel ceiling. Not part of the library proper.

use rand::{Rng as _, SeedableRng};

use crate::batch::{AutoresetMode, BatchEnv, BatchOut};
use crate::control::Variant;
use crate::env::{EnvConfig, StepInfo, ACT_DIM};
use crate::error::Result;
use crate::plant::Plant;
use crate::policy::BatchPolicy;
use crate::pool::Workers;
use crate::rng::Xoshiro256PlusPlus;

crate::closed_set! {
    /// Which actions a benchmark rollout uses.
    pub enum BenchActions("actions") {
        /// Uniform random actions in [-0.05, 0.05], generated before timing.
        Random = "random",
        /// The paper's controllers, evaluated in the loop (batched, same threads).
        Paper = "paper",
    }
}

/// The pure-Rust batch loop, timed: `steps` batched steps of `num_envs` envs on `threads`
/// threads (NEXT_STEP autoreset). Returns the wall time in seconds of the stepping loop.
pub fn bench_rollout(
    config: &EnvConfig,
    num_envs: usize,
    threads: usize,
    steps: usize,
    actions: BenchActions,
    seed: u64,
) -> Result<f64> {
    let mut batch = BatchEnv::new(config.clone(), num_envs, threads, AutoresetMode::NextStep)?;
    let (n, d) = (num_envs, batch.obs_dim());
    let mut obs = vec![0f32; n * d];
    let mut infos = vec![StepInfo::default(); n];
    let seeds: Vec<u64> = (0..n as u64).map(|i| seed + i).collect();
    batch.reset(Some(&seeds), None, &mut obs, &mut infos)?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let random: Vec<f32> = match actions {
        BenchActions::Random => (0..steps * n * ACT_DIM)
            .map(|_| rng.random_range(-0.05f32..0.05))
            .collect(),
        BenchActions::Paper => Vec::new(),
    };
    let mut policy = BatchPolicy::new(Variant::Paper, config, n, threads)?;
    let mut act = vec![0f32; n * ACT_DIM];
    let (mut rewards, mut term, mut trunc) = (vec![0.0; n], vec![false; n], vec![false; n]);
    let mut metrics = vec![None; n];
    let mut final_obs = vec![0f32; n * d];
    let mut was_reset = vec![false; n];
    let start = std::time::Instant::now();
    for k in 0..steps {
        let a: &[f32] = match actions {
            BenchActions::Random => &random[k * n * ACT_DIM..(k + 1) * n * ACT_DIM],
            BenchActions::Paper => {
                policy.predict(&obs, Some(&was_reset), &mut act)?;
                &act
            }
        };
        batch.step(
            a,
            BatchOut {
                obs: &mut obs,
                rewards: &mut rewards,
                terminated: &mut term,
                truncated: &mut trunc,
                infos: &mut infos,
                metrics: &mut metrics,
                final_obs: &mut final_obs,
                was_reset: &mut was_reset,
            },
        )?;
    }
    Ok(start.elapsed().as_secs_f64())
}

/// The same plant's physics alone, as our own limit: `steps` control steps of `num_envs`
/// states, each `substeps` RK4 steps of `physics_dt` under random torques in the env's
/// limits, no sensors, geometry, checks or metrics. Returns the wall time in seconds.
pub fn bench_physics_only(
    config: &EnvConfig,
    num_envs: usize,
    threads: usize,
    steps: usize,
    seed: u64,
) -> Result<f64> {
    let plant = Plant::new(config.nominal.clone())?;
    let workers = Workers::new(threads)?;
    let mut env = crate::env::Env::new(config.clone())?;
    let mut states: Vec<crate::plant::State> = (0..num_envs as u64)
        .map(|i| env.reset(Some(seed + i)).map(|_| env.state))
        .collect::<Result<_>>()?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let torques: Vec<[f64; 3]> = (0..steps * num_envs)
        .map(|_| {
            [
                rng.random_range(-0.005..0.005),
                rng.random_range(-0.005..0.005),
                rng.random_range(-20.0..20.0),
            ]
        })
        .collect();
    let (dt, substeps) = (config.physics_dt, config.substeps());
    let start = std::time::Instant::now();
    for k in 0..steps {
        let tau = &torques[k * num_envs..(k + 1) * num_envs];
        let mut slots: Vec<(&mut crate::plant::State, &[f64; 3])> =
            states.iter_mut().zip(tau).collect();
        workers.for_chunks(&mut slots, |part| {
            for (x, t) in part.iter_mut() {
                for _ in 0..substeps {
                    plant.rk4_step(x, t, dt);
                }
            }
        });
    }
    let elapsed = start.elapsed().as_secs_f64();
    std::hint::black_box(&states);
    Ok(elapsed)
}

/// The machine's own parallel ceiling: the same pure arithmetic loop on 1 and on `threads`
/// threads; returns (1-thread seconds, `threads`-thread seconds) for equal total work.
pub fn bench_parallel_reference(iterations: u64, threads: usize) -> (f64, f64) {
    fn work(n: u64) -> f64 {
        let mut x = 1.0f64;
        for i in 0..n {
            x = (x * 1.000_000_1 + (i as f64).sin()).fract() + 1.0;
        }
        x
    }
    let threads = threads.max(1) as u64;
    let start = std::time::Instant::now();
    let mut sink = 0.0;
    for _ in 0..threads {
        sink += work(iterations);
    }
    let serial = start.elapsed().as_secs_f64();
    let start = std::time::Instant::now();
    let par: f64 = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| s.spawn(move || work(iterations)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or(f64::NAN))
            .sum()
    });
    let parallel = start.elapsed().as_secs_f64();
    std::hint::black_box((sink, par));
    (serial, parallel)
}
