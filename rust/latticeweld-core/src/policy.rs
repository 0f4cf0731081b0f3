//! The analytic controllers as policies on an env's observations and action space, one or a
//! batch at a time, and as the action prior of residual envs. The env itself knows no
//! controller: `crate::factory::make_env` attaches one when the config asks for a residual.

use serde::{Deserialize, Serialize};

use crate::codec;
use crate::control::{AnalyticController, Command, ControllerState, Phase, Variant};
use crate::env::observation::measured_from_obs;
use crate::env::{ActionMode, ActionPrior, EnvConfig, ACT_DIM};
use crate::error::{Error, Result};
use crate::pool::Workers;

/// An analytic controller as a policy on the env's observations and action space.
#[derive(Clone, Debug)]
pub struct AnalyticPolicy {
    pub controller: AnalyticController,
    config: EnvConfig,
    /// Whether the controller measures the turning offset on the first observation of an
    /// episode (when the env draws it per episode) instead of taking the configured one.
    measure_turn_offset: bool,
    awaiting_first_obs: bool,
}

impl AnalyticPolicy {
    pub fn new(variant: Variant, config: &EnvConfig) -> Result<Self> {
        config.validate()?;
        let phase = if config.task.kind.starts_turning() {
            Phase::Turning
        } else {
            Phase::Straight
        };
        let mut gains = crate::control::Gains::default();
        if config.task.kind.has_turning_point() {
            gains.x0 = config.turn_offset;
        }
        let mut controller = AnalyticController::new(
            variant,
            gains,
            config.nominal.clone(),
            config.control_dt,
            phase,
        )?;
        controller.slider_limit = config.tau_slider_max;
        let measure_turn_offset = config.draws.iter().any(|d| d.0 == "turn_offset");
        Ok(Self {
            controller,
            config: config.clone(),
            measure_turn_offset,
            awaiting_first_obs: true,
        })
    }

    pub fn reset(&mut self) {
        self.controller.reset();
        self.awaiting_first_obs = true;
    }

    /// The controller's command for an observation.
    pub fn command(&mut self, obs: &[f32]) -> Command {
        let m = measured_from_obs(&self.config, obs);
        if self.awaiting_first_obs && self.measure_turn_offset {
            // At rest at the turning point, square to the wall: the wall is x_ts + x_s away.
            self.controller.gains.x0 = m.x_ts + m.x_s;
        }
        self.awaiting_first_obs = false;
        self.controller.act(&m)
    }

    /// Action in [-1, 1]^3 for an observation.
    pub fn act(&mut self, obs: &[f32]) -> [f32; ACT_DIM] {
        let cmd = self.command(obs);
        let c = &self.config;
        let a = match c.action_mode {
            ActionMode::Torque => [
                cmd.tau[0] / c.tau_wheel_max,
                cmd.tau[1] / c.tau_wheel_max,
                cmd.tau[2] / c.tau_slider_max,
            ],
            ActionMode::ComputedTorque => [
                cmd.u_p[0] / c.u_p_max,
                cmd.u_p[1] / c.u_p_max,
                cmd.tau[2] / c.tau_slider_max,
            ],
        };
        a.map(|v| v.clamp(-1.0, 1.0) as f32)
    }
}

impl ActionPrior for AnalyticPolicy {
    fn reset(&mut self, episode: &EnvConfig) {
        AnalyticPolicy::reset(self);
        // The env tells its prior the episode's drawn job settings, so nothing is measured.
        if episode.task.kind.has_turning_point() {
            self.controller.gains.x0 = episode.turn_offset;
        }
        self.config.v_ref = episode.v_ref;
        self.measure_turn_offset = false;
    }

    fn act(&mut self, obs: &[f32]) -> [f32; ACT_DIM] {
        AnalyticPolicy::act(self, obs)
    }

    fn box_clone(&self) -> Box<dyn ActionPrior> {
        Box::new(self.clone())
    }

    fn state_bytes(&self) -> Vec<u8> {
        codec::encode(&PriorState {
            controller: self.controller.state(),
            awaiting_first_obs: self.awaiting_first_obs,
        })
    }

    fn set_state_bytes(&mut self, bytes: &[u8]) -> Result<()> {
        let s: PriorState = codec::decode("prior state", bytes)?;
        self.controller.set_state(s.controller)?;
        self.awaiting_first_obs = s.awaiting_first_obs;
        Ok(())
    }
}

/// What a residual prior changes while it runs.
#[derive(Serialize, Deserialize)]
struct PriorState {
    controller: ControllerState,
    awaiting_first_obs: bool,
}

/// Non-finite observations would give non-finite actions: refuse them.
pub fn check_finite_obs(obs: &[f32]) -> Result<()> {
    match obs.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::invalid(
            &format!("observation[{i}]"),
            obs[i],
            "finite numbers",
        )),
        None => Ok(()),
    }
}

/// The analytic policies for N envs, acting in parallel.
#[derive(Clone, Debug)]
pub struct BatchPolicy {
    pub policies: Vec<AnalyticPolicy>,
    obs_dim: usize,
    workers: Workers,
}

impl BatchPolicy {
    pub fn new(
        variant: Variant,
        config: &EnvConfig,
        num_envs: usize,
        threads: usize,
    ) -> Result<Self> {
        crate::pool::check_num_envs(num_envs)?;
        let workers = Workers::new(threads)?;
        let p = AnalyticPolicy::new(variant, config)?;
        Ok(Self {
            policies: vec![p; num_envs],
            obs_dim: config.obs_dim(),
            workers,
        })
    }

    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Actions for a batch of observations; `episode_start[i]` resets policy i first.
    pub fn predict(
        &mut self,
        obs: &[f32],
        episode_start: Option<&[bool]>,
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
        crate::error::check_len(
            "actions",
            actions.len(),
            n * ACT_DIM,
            &format!("shape ({n}, {ACT_DIM})"),
        )?;
        if let Some(s) = episode_start {
            crate::error::check_len("episode_start", s.len(), n, &format!("{n} flags"))?;
        }
        check_finite_obs(obs)?;
        let mut slots: Vec<(&mut AnalyticPolicy, &[f32], &mut [f32], bool)> = self
            .policies
            .iter_mut()
            .zip(obs.chunks(d))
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
