//! N env instances stepped in one call across worker threads. Each env keeps its own
//! state and RNG, so results are bit-identical whatever the thread count or batch split.

use crate::env::{check_action, Env, EnvConfig, EpisodeMetrics, StepInfo, ACT_DIM};
use crate::error::{check_len, Error, Result};
use crate::factory::make_env;
use crate::pool::{check_num_envs, Workers};

pub use crate::pool::{default_threads, MAX_ENVS};

/// The most RK4 substeps one batched step may run (num_envs × the step's period / physics_dt),
/// so that one call, which cannot be interrupted, stays within seconds.
pub const MAX_SUBSTEPS_PER_CALL: usize = 1 << 25;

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
    /// Every name, as Gymnasium spells the modes in lower case.
    pub const NAMES: &'static [&'static str] = &["next_step", "same_step", "disabled"];

    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "next_step" | "NextStep" => Ok(Self::NextStep),
            "same_step" | "SameStep" => Ok(Self::SameStep),
            "disabled" | "Disabled" => Ok(Self::Disabled),
            _ => Err(Error::unknown(
                &format!("autoreset_mode '{name}'"),
                Self::NAMES,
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

impl BatchEnv {
    pub fn new(
        config: EnvConfig,
        num_envs: usize,
        threads: usize,
        mode: AutoresetMode,
    ) -> Result<Self> {
        check_num_envs(num_envs)?;
        let per_step = config.substeps() * config.control_steps_per_action() as usize;
        if num_envs * per_step > MAX_SUBSTEPS_PER_CALL {
            return Err(Error::invalid(
                "num_envs",
                num_envs,
                &format!(
                    "[1, {}] at {per_step} substeps per step (at most 2^25 RK4 substeps per batched step)",
                    MAX_SUBSTEPS_PER_CALL / per_step,
                ),
            ));
        }
        let workers = Workers::new(threads)?;
        let env = make_env(config)?;
        Ok(Self {
            envs: vec![env; num_envs],
            workers,
            mode,
        })
    }

    pub fn config(&self) -> &EnvConfig {
        &self.envs[0].config
    }

    pub fn obs_dim(&self) -> usize {
        self.envs[0].obs_dim()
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

    /// Changes options of the envs where `mask` is true (all when None) from their next
    /// reset on; every new config is validated before any env changes.
    pub fn set_options(
        &mut self,
        pairs: &[(String, crate::env::ConfigValue)],
        mask: Option<&[bool]>,
    ) -> Result<()> {
        let n = self.len();
        if let Some(m) = mask {
            check_len("indices mask", m.len(), n, &format!("{n} flags"))?;
        }
        let chosen: Vec<usize> = (0..n).filter(|&i| mask.is_none_or(|m| m[i])).collect();
        let configs = chosen
            .iter()
            .map(|&i| self.envs[i].options_applied(pairs))
            .collect::<Result<Vec<_>>>()?;
        for (i, config) in chosen.into_iter().zip(configs) {
            self.envs[i].set_config(config);
        }
        Ok(())
    }

    /// Resets the envs where `mask` is true (all when `mask` is None), with per-env seeds.
    /// Inputs are checked before any env is reset.
    pub fn reset(
        &mut self,
        seeds: Option<&[u64]>,
        mask: Option<&[bool]>,
        obs: &mut [f32],
        infos: &mut [StepInfo],
    ) -> Result<()> {
        let (n, d) = (self.len(), self.obs_dim());
        if let Some(s) = seeds {
            check_len("seed", s.len(), n, &format!("{n} seeds"))?;
        }
        if let Some(m) = mask {
            check_len("reset_mask", m.len(), n, &format!("{n} flags"))?;
        }
        check_len(
            "observation buffer",
            obs.len(),
            n * d,
            &format!("shape ({n}, {d})"),
        )?;
        check_len("info buffer", infos.len(), n, &format!("{n} infos"))?;
        for i in 0..n {
            let o = &mut obs[i * d..(i + 1) * d];
            if mask.is_none_or(|m| m[i]) {
                let (first, info) = self.envs[i]
                    .reset(seeds.map(|s| s[i]))
                    .map_err(|e| in_env(i, e))?;
                o.copy_from_slice(&first[..d]);
                infos[i] = info;
            } else {
                o.copy_from_slice(self.envs[i].last_obs());
            }
        }
        Ok(())
    }

    /// Validates every action, and that every env can be stepped, before any env is stepped;
    /// the error names the env index.
    pub fn check_actions(&self, actions: &[f32]) -> Result<()> {
        let n = self.len();
        check_len(
            "actions",
            actions.len(),
            n * ACT_DIM,
            &format!("shape ({n}, 3)"),
        )?;
        for (i, a) in actions.chunks(ACT_DIM).enumerate() {
            check_action(a).map_err(|e| in_env(i, e))?;
            let env = &self.envs[i];
            if !env.is_started() {
                return Err(Error::InvalidState(format!(
                    "env {i} has never been reset: call reset() before step()"
                )));
            }
            if self.mode != AutoresetMode::NextStep && env.is_done() {
                return Err(Error::InvalidState(format!(
                    "env {i} has ended; reset it before stepping (autoreset is {})",
                    if self.mode == AutoresetMode::Disabled {
                        "disabled"
                    } else {
                        "same_step, yet the env is done"
                    }
                )));
            }
        }
        Ok(())
    }

    /// Steps every env once. On an input error nothing is stepped.
    pub fn step(&mut self, actions: &[f32], out: BatchOut<'_>) -> Result<()> {
        self.check_actions(actions)?;
        let (n, d) = (self.len(), self.obs_dim());
        out.check(n, d)?;
        let mode = self.mode;
        struct Slot<'a> {
            env: &'a mut Env,
            action: &'a [f32],
            out: StepSlot<'a>,
            error: Option<Error>,
        }
        let mut slots: Vec<Slot<'_>> = self
            .envs
            .iter_mut()
            .zip(actions.chunks(ACT_DIM))
            .zip(out.into_slots(d))
            .map(|((env, action), out)| Slot {
                env,
                action,
                out,
                error: None,
            })
            .collect();
        self.workers.for_chunks(&mut slots, |part| {
            for s in part.iter_mut() {
                if let Err(e) = step_one(s.env, s.action, mode, &mut s.out) {
                    s.error = Some(e);
                }
            }
        });
        match slots
            .into_iter()
            .enumerate()
            .find_map(|(i, s)| s.error.map(|e| in_env(i, e)))
        {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

impl<'a> BatchOut<'a> {
    /// Every buffer sized for `n` envs with `d` observation channels, or an error naming it.
    fn check(&self, n: usize, d: usize) -> Result<()> {
        let rows = format!("shape ({n}, {d})");
        check_len("observation buffer", self.obs.len(), n * d, &rows)?;
        check_len(
            "final observation buffer",
            self.final_obs.len(),
            n * d,
            &rows,
        )?;
        for (name, len) in [
            ("rewards", self.rewards.len()),
            ("terminated", self.terminated.len()),
            ("truncated", self.truncated.len()),
            ("infos", self.infos.len()),
            ("metrics", self.metrics.len()),
            ("was_reset", self.was_reset.len()),
        ] {
            check_len(name, len, n, &format!("{n} entries"))?;
        }
        Ok(())
    }

    /// One slot per env over the checked buffers.
    fn into_slots(self, d: usize) -> impl Iterator<Item = StepSlot<'a>> {
        let mut obs = self.obs.chunks_mut(d);
        let mut final_obs = self.final_obs.chunks_mut(d);
        let mut rewards = self.rewards.iter_mut();
        let mut terminated = self.terminated.iter_mut();
        let mut truncated = self.truncated.iter_mut();
        let mut infos = self.infos.iter_mut();
        let mut metrics = self.metrics.iter_mut();
        let mut was_reset = self.was_reset.iter_mut();
        std::iter::from_fn(move || {
            Some(StepSlot {
                obs: obs.next()?,
                reward: rewards.next()?,
                terminated: terminated.next()?,
                truncated: truncated.next()?,
                info: infos.next()?,
                metrics: metrics.next()?,
                final_obs: final_obs.next()?,
                was_reset: was_reset.next()?,
            })
        })
    }
}

/// One env's outputs of a batched step.
struct StepSlot<'a> {
    obs: &'a mut [f32],
    reward: &'a mut f64,
    terminated: &'a mut bool,
    truncated: &'a mut bool,
    info: &'a mut StepInfo,
    metrics: &'a mut Option<EpisodeMetrics>,
    final_obs: &'a mut [f32],
    was_reset: &'a mut bool,
}

fn step_one(
    env: &mut Env,
    action: &[f32],
    mode: AutoresetMode,
    s: &mut StepSlot<'_>,
) -> Result<()> {
    let d = env.obs_dim();
    *s.metrics = None;
    *s.was_reset = false;
    s.final_obs.fill(0.0);
    if mode == AutoresetMode::NextStep && env.is_done() {
        let (o, info) = env.reset(None)?;
        s.obs.copy_from_slice(&o[..d]);
        *s.reward = 0.0;
        *s.terminated = false;
        *s.truncated = false;
        *s.info = info;
        *s.was_reset = true;
        return Ok(());
    }
    let r = env.step(action)?;
    *s.reward = r.reward;
    *s.terminated = r.terminated;
    *s.truncated = r.truncated;
    *s.info = r.info;
    *s.metrics = r.metrics;
    if mode == AutoresetMode::SameStep && (r.terminated || r.truncated) {
        s.final_obs.copy_from_slice(&r.obs[..d]);
        let (o, info) = env.reset(None)?;
        s.obs.copy_from_slice(&o[..d]);
        *s.info = info;
    } else {
        s.obs.copy_from_slice(&r.obs[..d]);
    }
    Ok(())
}

/// Prefixes an error's name with the env index.
fn in_env(i: usize, e: Error) -> Error {
    match e {
        Error::InvalidValue { name, value, valid } => Error::InvalidValue {
            name: format!("env {i}: {name}"),
            value,
            valid,
        },
        Error::InvalidShape {
            name,
            expected,
            got,
        } => Error::InvalidShape {
            name: format!("env {i}: {name}"),
            expected,
            got,
        },
        Error::InvalidState(msg) if !msg.starts_with("env ") => {
            Error::InvalidState(format!("env {i}: {msg}"))
        }
        other => other,
    }
}
