//! The MPC for a batch of envs on the worker pool.

use crate::env::{Env, EnvConfig, ACT_DIM};
use crate::error::{Error, Result};
use crate::policy::check_finite_obs;
use crate::pool::Workers;

use super::{MpcPolicy, MpcSettings, MpcStats, MpcVariant};

/// The MPC for N envs, acting in parallel; each env's policy is independent, so the
/// actions do not depend on the thread count.
#[derive(Clone, Debug)]
pub struct BatchMpc {
    pub policies: Vec<MpcPolicy>,
    obs_dim: usize,
    workers: Workers,
}

impl BatchMpc {
    pub fn new(
        variant: MpcVariant,
        settings: MpcSettings,
        config: &EnvConfig,
        num_envs: usize,
        threads: usize,
    ) -> Result<Self> {
        crate::pool::check_num_envs(num_envs)?;
        if variant == MpcVariant::Measured {
            super::require_known_delay(config)?;
        }
        let p = MpcPolicy::new(variant, settings, config)?;
        Ok(Self {
            policies: vec![p; num_envs],
            obs_dim: config.obs_dim(),
            workers: Workers::new(threads)?,
        })
    }

    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    pub fn stats(&self) -> MpcStats {
        let mut s = MpcStats::default();
        for p in &self.policies {
            s.merge(&p.stats);
        }
        s
    }

    fn check(&self, episode_start: Option<&[bool]>, actions: &[f32]) -> Result<()> {
        let n = self.policies.len();
        crate::error::check_len(
            "actions",
            actions.len(),
            n * ACT_DIM,
            &format!("shape ({n}, {ACT_DIM})"),
        )?;
        if let Some(s) = episode_start {
            crate::error::check_len("episode_start", s.len(), n, &format!("{n} flags"))?;
        }
        Ok(())
    }

    /// Actions for a batch of observations (the measured variant). With `active`, only the
    /// envs it marks act (the others' actions are 0 and their policies keep their state): a
    /// supervisor that uses the MPC as its corner skill calls it while turning only.
    pub fn predict(
        &mut self,
        obs: &[f32],
        episode_start: Option<&[bool]>,
        active: Option<&[bool]>,
        actions: &mut [f32],
    ) -> Result<()> {
        let n = self.policies.len();
        let d = self.obs_dim;
        crate::error::check_len(
            "observation",
            obs.len(),
            n * d,
            &format!("shape ({n}, {d})"),
        )?;
        self.check(episode_start, actions)?;
        if let Some(m) = active {
            crate::error::check_len("active", m.len(), n, &format!("{n} flags"))?;
        }
        check_finite_obs(obs)?;
        if self.policies[0].variant != MpcVariant::Measured {
            return Err(Error::InvalidState(
                "mpc_oracle acts on the env's true state: use predict_true(envs)".into(),
            ));
        }
        type Slot<'a> = (&'a mut MpcPolicy, &'a [f32], &'a mut [f32], bool, bool);
        let mut slots: Vec<Slot<'_>> = self
            .policies
            .iter_mut()
            .zip(obs.chunks(d))
            .zip(actions.chunks_mut(ACT_DIM))
            .enumerate()
            .map(|(i, ((p, o), a))| {
                let start = episode_start.is_some_and(|s| s[i]);
                (p, o, a, start, active.is_none_or(|m| m[i]))
            })
            .collect();
        self.workers.for_chunks(&mut slots, |part| {
            for (p, o, a, start, act) in part.iter_mut() {
                if *start {
                    p.reset();
                }
                a.fill(0.0);
                // Measured policies on finite observations of the right length cannot fail.
                if *act {
                    if let Ok(action) = p.act(o) {
                        a.copy_from_slice(&action);
                    }
                }
            }
        });
        Ok(())
    }

    /// Records the actions actually applied to the last observations (the measured
    /// variant, computed-torque action mode), shape (N, ACT_DIM): see
    /// [`MpcPolicy::record_applied`]. Checked whole before any policy changes.
    pub fn record_applied(&mut self, actions: &[f32]) -> Result<()> {
        self.check(None, actions)?;
        if let Some(i) = actions.iter().position(|a| !a.is_finite()) {
            return Err(Error::invalid(
                &format!("actions[{}, {}]", i / ACT_DIM, i % ACT_DIM),
                actions[i],
                "finite numbers",
            ));
        }
        if let Some(i) = self.policies.iter().position(|p| p.last_action.is_none()) {
            return Err(Error::InvalidState(format!(
                "env {i} has no observation yet: call predict before recording the applied actions"
            )));
        }
        for (p, a) in self.policies.iter_mut().zip(actions.chunks(ACT_DIM)) {
            p.record_applied(a)?;
        }
        Ok(())
    }

    /// Actions from the true states of `envs` (the oracle variant), one env per policy.
    pub fn predict_true(
        &mut self,
        envs: &[Env],
        episode_start: Option<&[bool]>,
        actions: &mut [f32],
    ) -> Result<()> {
        let n = self.policies.len();
        crate::error::check_len("envs", envs.len(), n, &format!("{n} envs"))?;
        self.check(episode_start, actions)?;
        if self.policies[0].variant != MpcVariant::Oracle {
            return Err(Error::InvalidState(
                "mpc acts on observations: use predict(obs)".into(),
            ));
        }
        if let Some(i) = envs.iter().position(|e| !e.is_started()) {
            return Err(Error::InvalidState(format!(
                "env {i} has not been reset: call reset() before predicting"
            )));
        }
        let mut slots: Vec<(&mut MpcPolicy, &Env, &mut [f32], bool)> = self
            .policies
            .iter_mut()
            .zip(envs)
            .zip(actions.chunks_mut(ACT_DIM))
            .enumerate()
            .map(|(i, ((p, e), a))| (p, e, a, episode_start.is_some_and(|s| s[i])))
            .collect();
        self.workers.for_chunks(&mut slots, |part| {
            for (p, e, a, start) in part.iter_mut() {
                if *start || e.is_done() {
                    p.reset();
                }
                // An ended episode waits for its autoreset, which ignores the action.
                if e.is_done() {
                    a.fill(0.0);
                } else if let Ok(act) = p.act_true(e) {
                    a.copy_from_slice(&act);
                }
            }
        });
        Ok(())
    }
}
