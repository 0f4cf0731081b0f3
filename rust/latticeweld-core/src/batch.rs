//! N env instances stepped in one call across worker threads. Each env keeps its own
//! state and RNG, so results are bit-identical whatever the thread count or batch split.

use std::sync::Arc;

use rayon::prelude::*;

use crate::control::Variant;
use crate::env::{AnalyticPolicy, Env, EnvConfig, EpisodeMetrics, StepInfo, ACT_DIM, OBS_DIM};
use crate::error::{Error, Result};

/// Gymnasium's autoreset modes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AutoresetMode {
    /// The step after a terminal step resets that env and ignores its action.
    NextStep,
    /// A terminal step resets at once; the terminal observation goes to `final_obs`.
    SameStep,
    /// No automatic reset; stepping a finished env is an error.
    Disabled,
}

impl AutoresetMode {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "next_step" | "NextStep" => Ok(Self::NextStep),
            "same_step" | "SameStep" => Ok(Self::SameStep),
            "disabled" | "Disabled" => Ok(Self::Disabled),
            _ => Err(Error::unknown(
                &format!("autoreset_mode '{name}'"),
                &["next_step", "same_step", "disabled"],
            )),
        }
    }
}

/// Per-env outputs of a batched step, written in place.
pub struct BatchOut<'a> {
    pub obs: &'a mut [f32],
    pub rewards: &'a mut [f64],
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
    pub infos: &'a mut [StepInfo],
    pub metrics: &'a mut [Option<EpisodeMetrics>],
    /// SAME_STEP only: the observation that ended the episode (zeros elsewhere).
    pub final_obs: &'a mut [f32],
    /// NEXT_STEP only: envs that were reset by this call.
    pub was_reset: &'a mut [bool],
}

#[derive(Clone, Debug)]
pub struct BatchEnv {
    pub envs: Vec<Env>,
    workers: Workers,
    pub mode: AutoresetMode,
}

/// Default worker count: the available cores.
pub fn default_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

fn check_threads(threads: usize) -> Result<()> {
    if threads == 0 || threads > 256 {
        return Err(Error::invalid("num_threads", threads, "[1, 256]"));
    }
    Ok(())
}

/// Below this many items one thread is faster than waking the pool.
const MIN_PARALLEL: usize = 32;

/// A persistent worker pool of a fixed size (rayon), shared by clones.
#[derive(Clone, Debug)]
pub struct Workers {
    pool: Option<Arc<rayon::ThreadPool>>,
    threads: usize,
}

impl Workers {
    pub fn new(threads: usize) -> Result<Self> {
        check_threads(threads)?;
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

    /// Runs `f` on contiguous chunks of `items`, one chunk per worker. Each item is processed
    /// by exactly one call, so the split never changes results.
    fn for_chunks<T: Send, F>(&self, items: &mut [T], f: F)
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

impl BatchEnv {
    pub fn new(
        config: EnvConfig,
        num_envs: usize,
        threads: usize,
        mode: AutoresetMode,
    ) -> Result<Self> {
        if num_envs == 0 || num_envs > 1 << 20 {
            return Err(Error::invalid("num_envs", num_envs, "[1, 1048576]"));
        }
        let workers = Workers::new(threads)?;
        let env = Env::new(config)?;
        Ok(Self {
            envs: vec![env; num_envs],
            workers,
            mode,
        })
    }

    pub fn threads(&self) -> usize {
        self.workers.threads()
    }

    pub fn len(&self) -> usize {
        self.envs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    pub fn set_threads(&mut self, threads: usize) -> Result<()> {
        self.workers = Workers::new(threads)?;
        Ok(())
    }

    /// Resets the envs where `mask` is true (all when `mask` is None), with per-env seeds.
    pub fn reset(
        &mut self,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
        obs: &mut [f32],
        infos: &mut [StepInfo],
    ) -> Result<()> {
        let n = self.len();
        if let Some(s) = seeds {
            if s.len() != n {
                return Err(Error::shape(
                    "seed",
                    format!("{n} seeds"),
                    format!("{} seeds", s.len()),
                ));
            }
        }
        if let Some(m) = mask {
            if m.len() != n {
                return Err(Error::shape(
                    "reset_mask",
                    format!("{n} flags"),
                    format!("{} flags", m.len()),
                ));
            }
        }
        for i in 0..n {
            if mask.is_none_or(|m| m[i]) {
                let (o, info) = self.envs[i].reset(seeds.map(|s| s[i]));
                obs[i * OBS_DIM..(i + 1) * OBS_DIM].copy_from_slice(&o);
                infos[i] = info;
            } else {
                obs[i * OBS_DIM..(i + 1) * OBS_DIM].copy_from_slice(&self.envs[i].last_obs());
            }
        }
        Ok(())
    }

    /// Validates every action before any env is stepped; the error names the env index.
    pub fn check_actions(&self, actions: &[f32]) -> Result<()> {
        let n = self.len();
        if actions.len() != n * ACT_DIM {
            return Err(Error::shape(
                "actions",
                format!("shape ({n}, 3)"),
                format!("{} values", actions.len()),
            ));
        }
        for (i, a) in actions.chunks(ACT_DIM).enumerate() {
            Env::check_action(a).map_err(|e| match e {
                Error::InvalidValue { name, value, valid } => Error::InvalidValue {
                    name: format!("env {i}: {name}"),
                    value,
                    valid,
                },
                other => other,
            })?;
            if self.mode == AutoresetMode::Disabled && self.envs[i].is_done() {
                return Err(Error::InvalidState(format!(
                    "env {i} has ended; reset it before stepping (autoreset is disabled)"
                )));
            }
        }
        Ok(())
    }

    /// Steps every env once. On error nothing is stepped.
    pub fn step(&mut self, actions: &[f32], out: BatchOut<'_>) -> Result<()> {
        self.check_actions(actions)?;
        let mode = self.mode;
        struct Slot<'a> {
            env: &'a mut Env,
            action: &'a [f32],
            obs: &'a mut [f32],
            reward: &'a mut f64,
            terminated: &'a mut bool,
            truncated: &'a mut bool,
            info: &'a mut StepInfo,
            metrics: &'a mut Option<EpisodeMetrics>,
            final_obs: &'a mut [f32],
            was_reset: &'a mut bool,
        }
        let mut slots: Vec<Slot<'_>> = self
            .envs
            .iter_mut()
            .zip(actions.chunks(ACT_DIM))
            .zip(out.obs.chunks_mut(OBS_DIM))
            .zip(out.rewards.iter_mut())
            .zip(out.terminated.iter_mut())
            .zip(out.truncated.iter_mut())
            .zip(out.infos.iter_mut())
            .zip(out.metrics.iter_mut())
            .zip(out.final_obs.chunks_mut(OBS_DIM))
            .zip(out.was_reset.iter_mut())
            .map(
                |(
                    (
                        (
                            ((((((env, action), obs), reward), terminated), truncated), info),
                            metrics,
                        ),
                        final_obs,
                    ),
                    was_reset,
                )| Slot {
                    env,
                    action,
                    obs,
                    reward,
                    terminated,
                    truncated,
                    info,
                    metrics,
                    final_obs,
                    was_reset,
                },
            )
            .collect();
        self.workers.for_chunks(&mut slots, |part| {
            for s in part.iter_mut() {
                *s.metrics = None;
                *s.was_reset = false;
                s.final_obs.fill(0.0);
                if mode == AutoresetMode::NextStep && s.env.is_done() {
                    let (o, info) = s.env.reset(None);
                    s.obs.copy_from_slice(&o);
                    *s.reward = 0.0;
                    *s.terminated = false;
                    *s.truncated = false;
                    *s.info = info;
                    *s.was_reset = true;
                    continue;
                }
                let r = s
                    .env
                    .step(s.action)
                    .expect("actions were validated and envs are live");
                *s.reward = r.reward;
                *s.terminated = r.terminated;
                *s.truncated = r.truncated;
                *s.info = r.info;
                *s.metrics = r.metrics;
                if mode == AutoresetMode::SameStep && (r.terminated || r.truncated) {
                    s.final_obs.copy_from_slice(&r.obs);
                    let (o, info) = s.env.reset(None);
                    s.obs.copy_from_slice(&o);
                    *s.info = info;
                } else {
                    s.obs.copy_from_slice(&r.obs);
                }
            }
        });
        Ok(())
    }
}

/// The analytic policies for N envs, acting in parallel.
#[derive(Clone, Debug)]
pub struct BatchPolicy {
    pub policies: Vec<AnalyticPolicy>,
    workers: Workers,
}

impl BatchPolicy {
    pub fn new(
        variant: Variant,
        config: &EnvConfig,
        num_envs: usize,
        threads: usize,
    ) -> Result<Self> {
        let workers = Workers::new(threads)?;
        let p = AnalyticPolicy::new(variant, config)?;
        Ok(Self {
            policies: vec![p; num_envs],
            workers,
        })
    }

    /// Actions for a batch of observations; `episode_start[i]` resets policy i first.
    pub fn predict(
        &mut self,
        obs: &[f32],
        episode_start: Option<&[bool]>,
        actions: &mut [f32],
    ) -> Result<()> {
        let n = self.policies.len();
        if obs.len() != n * OBS_DIM {
            return Err(Error::shape(
                "observation",
                format!("shape ({n}, {OBS_DIM})"),
                format!("{} values", obs.len()),
            ));
        }
        if let Some(s) = episode_start {
            if s.len() != n {
                return Err(Error::shape(
                    "episode_start",
                    format!("{n} flags"),
                    format!("{} flags", s.len()),
                ));
            }
        }
        let mut slots: Vec<(&mut AnalyticPolicy, &[f32], &mut [f32], bool)> = self
            .policies
            .iter_mut()
            .zip(obs.chunks(OBS_DIM))
            .zip(actions.chunks_mut(ACT_DIM))
            .enumerate()
            .map(|(i, ((p, o), a))| (p, o, a, episode_start.is_some_and(|s| s[i])))
            .collect();
        self.workers.for_chunks(&mut slots, |part| {
            for (p, o, a, start) in part.iter_mut() {
                if *start {
                    p.reset();
                }
                a.copy_from_slice(&p.act(o));
            }
        });
        Ok(())
    }
}

/// Which actions a benchmark rollout uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchActions {
    /// Uniform random actions in [-0.05, 0.05], generated before timing.
    Random,
    /// The paper's controllers, evaluated in the loop (batched, same threads).
    Paper,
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
    use rand::{Rng as _, SeedableRng};
    let mut batch = BatchEnv::new(config.clone(), num_envs, threads, AutoresetMode::NextStep)?;
    let n = num_envs;
    let mut obs = vec![0f32; n * OBS_DIM];
    let mut infos = vec![StepInfo::default(); n];
    let seeds: Vec<u64> = (0..n as u64).map(|i| seed + i).collect();
    batch.reset(Some(&seeds), None, &mut obs, &mut infos)?;
    let mut rng = crate::rng::Rng::seed_from_u64(seed);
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
    let mut final_obs = vec![0f32; n * OBS_DIM];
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
