//! Environment logic shared by the single Gymnasium env and the batched env. `Env::step`
//! reads as: action → torques → integrate (accumulating metrics and checking the outcome
//! per physics substep, or once per control step under `sampling = "control_step"`) →
//! observe → reward → finish. The pieces live in their own modules.

mod actuation;
mod choices;
pub mod config;
mod dims;
mod episode_end;
pub mod layout;
mod measurement;
pub mod metrics;
pub mod observation;
pub mod outcome;
pub mod realism;
pub mod reward;
pub mod seam;
mod snapshot;
mod substep;
pub mod tasks;
pub mod weld;

use std::fmt::Debug;

use rand::{Rng as _, SeedableRng};

use crate::error::{Error, Result};
use crate::geometry::tip_geometry;
use crate::plant::{idx, Plant, State};
use crate::rng::Xoshiro256PlusPlus;

pub use config::{ActionMode, ConfigValue, EnvConfig, Residual, Sampling, OPTIONS};
pub use metrics::{EpisodeMetrics, StepInfo, WeldPhase, METRICS, STEP_INFO};
pub use observation::{Obs, ACT_DIM, BASE_OBS_DIM, CHANNELS, MAX_OBS_DIM};
pub use outcome::{Outcome, OUTCOMES};
pub use reward::RewardVersion;
pub use seam::SeamPath;
pub use tasks::{Layout, TaskDef, TASKS};

use crate::supervisor::{Odometry, Supervisor};
use metrics::{Accumulator, Sections};
use reward::{reward, RewardScales, StepSummary};

/// An action the env adds to the policy's (residual learning). Implemented by the analytic
/// policies (`crate::policy`), so the env itself knows no controller.
pub trait ActionPrior: Debug + Send + Sync {
    /// Starts an episode of `episode` (the config with this episode's draws: its v_ref and
    /// turning offset are job settings the robot is given).
    fn reset(&mut self, episode: &EnvConfig);
    /// The prior's action in [-1, 1]^3 for an observation of this env.
    fn act(&mut self, obs: &[f32]) -> [f32; ACT_DIM];
    /// The action the plant received for that observation (the prior's plus the policy's,
    /// clipped): a prior with an observer of the robot's commands (the MPC) records it.
    fn applied(&mut self, _action: &[f32; ACT_DIM]) {}
    fn box_clone(&self) -> Box<dyn ActionPrior>;
    /// Internal state as bytes ([`crate::codec`]), for snapshots.
    fn state_bytes(&self) -> Vec<u8>;
    /// Restores [`ActionPrior::state_bytes`]; on error nothing changes.
    fn set_state_bytes(&mut self, bytes: &[u8]) -> Result<()>;
}

impl Clone for Box<dyn ActionPrior> {
    fn clone(&self) -> Self {
        self.box_clone()
    }
}

/// Result of one env step.
#[derive(Clone, Copy, Debug)]
pub struct StepResult {
    /// The observation; the first `obs_dim()` entries are used.
    pub obs: Obs,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub info: StepInfo,
    /// Set when the episode ended in this step.
    pub metrics: Option<EpisodeMetrics>,
}

/// One environment instance.
#[derive(Clone, Debug)]
pub struct Env {
    pub config: EnvConfig,
    /// This episode's config: `config` with its `<name>_range` options drawn.
    episode: EnvConfig,
    nominal_plant: Plant,
    plant: Plant,
    layout: Layout,
    path_length: f64,
    pub state: State,
    /// (bits of φ, (sin φ, cos φ)) of the state the last substep left: the step's sensors,
    /// info and constraint residual reuse it while φ is unchanged.
    phi_trig: (u64, (f64, f64)),
    rng: Xoshiro256PlusPlus,
    steps: u32,
    progress: f64,
    /// The bead front: the largest progress so far (the v1 and v2 rewards pay only for advancing it).
    front: f64,
    odometry: Odometry,
    /// The robot's own supervisor state (LatticeCell observes it).
    supervisor: Supervisor,
    acc: Accumulator,
    sections: Sections,
    last_obs: Obs,
    last_torque: [f64; 3],
    last_action: [f32; ACT_DIM],
    /// Measurement delay, actuator lag and counting encoders (all off by default).
    realism: realism::Realism,
    done: bool,
    needs_reset: bool,
    outcome: Outcome,
    prior: Option<Box<dyn ActionPrior>>,
    /// Bead laid so far, for rendering: the tip (x, y) and its seam error, m, per substep
    /// while welding.
    pub bead: Vec<[f64; 3]>,
    pub keep_bead: bool,
}

/// Validates an action: length 3, finite. Out-of-range values are clipped by `step`.
pub fn check_action(action: &[f32]) -> Result<()> {
    if action.len() != ACT_DIM {
        return Err(Error::shape(
            "action",
            "3 values in [-1, 1]",
            format!("{} values", action.len()),
        ));
    }
    if let Some(i) = action.iter().position(|a| !a.is_finite()) {
        return Err(Error::invalid(
            &format!("action[{i}]"),
            action[i],
            "finite numbers (values outside [-1, 1] are clipped)",
        ));
    }
    Ok(())
}

/// Drawn starts tried before a reset is refused; each infeasible start (one that would fail
/// before the first step) is redrawn from the seeded stream.
pub const MAX_START_TRIES: u32 = 100;

impl Env {
    /// An env without an action prior; see `crate::make_env` for residual configs.
    /// Refuses a config whose starts are infeasible (e.g. a turning offset whose start is
    /// in wall contact), at each end of a drawn `turn_offset_range`.
    pub fn new(config: EnvConfig) -> Result<Self> {
        let env = Self::unchecked(config)?;
        env.check_starts()?;
        Ok(env)
    }

    /// A trial reset at the configured turning offset and at each end of its drawn range.
    fn check_starts(&self) -> Result<()> {
        let c = &self.config;
        for x0 in c.turn_offsets() {
            let mut probe = c.clone();
            probe.turn_offset = x0;
            probe.draws.retain(|d| d.0 != "turn_offset");
            Self::unchecked(probe)?.reset(Some(0))?;
        }
        Ok(())
    }

    fn unchecked(config: EnvConfig) -> Result<Self> {
        config.validate()?;
        let nominal_plant = Plant::new(config.nominal.clone())?;
        let layout = (config.task.layout)(&config);
        Ok(Self {
            episode: config.clone(),
            plant: nominal_plant.clone(),
            nominal_plant,
            path_length: layout.path.length(),
            layout,
            state: [0.0; 9],
            phi_trig: (f64::NAN.to_bits(), (f64::NAN, f64::NAN)),
            rng: Xoshiro256PlusPlus::seed_from_u64(0),
            steps: 0,
            progress: 0.0,
            front: 0.0,
            odometry: Odometry::default(),
            supervisor: Supervisor::default(),
            acc: Accumulator::default(),
            sections: Sections::default(),
            last_obs: [0.0; MAX_OBS_DIM],
            last_torque: [0.0; 3],
            last_action: [0.0; ACT_DIM],
            realism: realism::Realism::default(),
            done: false,
            needs_reset: true,
            outcome: Outcome::Running,
            prior: None,
            bead: Vec::new(),
            keep_bead: false,
            config,
        })
    }

    /// Adds `prior` to every action (scaled by `residual_scale`).
    pub fn with_prior(mut self, prior: Box<dyn ActionPrior>) -> Self {
        self.prior = Some(prior);
        self
    }

    pub fn has_prior(&self) -> bool {
        self.prior.is_some()
    }

    pub fn obs_dim(&self) -> usize {
        self.config.obs_dim()
    }

    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    pub fn cell(&self) -> &crate::geometry::Cell {
        &self.layout.cell
    }

    pub fn path(&self) -> &SeamPath {
        &self.layout.path
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// This episode's config (with any per-episode draws).
    pub fn episode_config(&self) -> &EnvConfig {
        &self.episode
    }

    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Whether `reset` has been called since the env was made.
    pub fn is_started(&self) -> bool {
        !self.needs_reset || self.done
    }

    pub fn last_obs(&self) -> &[f32] {
        &self.last_obs[..self.obs_dim()]
    }

    /// Changes options from the next reset on (see [`EnvConfig::with_options`]); on error
    /// nothing changes.
    pub fn set_options(&mut self, pairs: &[(String, ConfigValue)]) -> Result<()> {
        self.config = self.options_applied(pairs)?;
        Ok(())
    }

    /// This env's config with `pairs` applied ([`EnvConfig::with_options`]), refused when
    /// its starts are infeasible.
    pub fn options_applied(&self, pairs: &[(String, ConfigValue)]) -> Result<EnvConfig> {
        let config = self.config.with_options(pairs)?;
        Self::unchecked(config.clone())?.check_starts()?;
        Ok(config)
    }

    /// Replaces the config by one from [`EnvConfig::with_options`] on this env's config.
    pub(crate) fn set_config(&mut self, config: EnvConfig) {
        self.config = config;
    }

    /// The options in effect for the next episode (before per-episode draws).
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// Resets; `seed` re-seeds the env's RNG, otherwise its stream continues.
    /// Fails (changing nothing) only if the drawn plant parameters are invalid.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(Obs, StepInfo)> {
        let mut rng = match seed {
            Some(s) => Xoshiro256PlusPlus::seed_from_u64(s),
            None => self.rng.clone(),
        };
        let episode = self.config.draw_episode(&mut rng);
        // Plant parameters for this episode: nominal, with the friction disturbances and mismatch.
        let mut p = episode.nominal.clone();
        p.wheel_friction = episode.wheel_friction;
        p.slider_friction = episode.slider_friction;
        p.magnet_hold = episode.magnet_hold;
        if episode.mismatch > 0.0 {
            let m = episode.mismatch;
            for v in p.mismatch_fields_mut() {
                *v *= 1.0 + rng.random_range(-m..=m);
            }
        }
        let plant = Plant::new(p)?;
        let layout = (episode.task.layout)(&episode);
        // A start that would fail before the first step is redrawn from the seeded stream
        // (the first feasible of MAX_START_TRIES draws): only weldable episodes.
        let mut tries = 1;
        let state = loop {
            let x = (episode.task.initial_state)(&episode, &layout, &mut rng);
            let outcome = substep::start_outcome(&plant, &layout, &episode, &x);
            if outcome == Outcome::Running {
                break x;
            }
            if tries == MAX_START_TRIES {
                // With no extra spread the geometry itself is infeasible: name the offset.
                let (name, value) = if episode.init_spread == 0.0 {
                    ("turn_offset", episode.turn_offset)
                } else {
                    ("init_spread", episode.init_spread)
                };
                return Err(Error::invalid(
                    name,
                    value,
                    &format!(
                        "values with feasible starts for {} (turn_offset = {} m, init_spread = {}): {MAX_START_TRIES} drawn starts all ended before the first step ({})",
                        episode.task.name,
                        episode.turn_offset,
                        episode.init_spread,
                        outcome.name()
                    ),
                ));
            }
            tries += 1;
        };
        self.state = state;
        self.path_length = layout.path.length();
        self.layout = layout;
        self.episode = episode;
        self.plant = plant;
        self.rng = rng;
        self.steps = 0;
        self.sections = Sections::default();
        self.odometry = Odometry::default();
        self.supervisor = Supervisor::default();
        self.last_torque = [0.0; 3];
        self.last_action = [0.0; ACT_DIM];
        self.realism.reset();
        self.done = false;
        self.needs_reset = false;
        self.outcome = Outcome::Running;
        self.bead.clear();
        if let Some(prior) = self.prior.as_mut() {
            prior.reset(&self.episode);
        }
        let geo = tip_geometry(&self.plant.params, &self.layout.cell, &self.state);
        self.progress = 0.0;
        self.progress = self.progress_of(geo.tip);
        self.front = self.progress;
        // A rolling start (CornerTurn's start_speed) has that much less start-up to excuse:
        // the weld-speed band holds from (1 - start_speed) x the window, from the first step
        // when it starts at v_ref, as after a cell's handover into a corner.
        self.acc = Accumulator::new(self.episode.v_ref, self.episode.start_speed, self.front);
        let obs = self.observe();
        self.last_obs = obs;
        Ok((obs, self.info()))
    }

    /// Measurements (with noise) of the current state.
    /// (sin φ, cos φ) of the current state: the last substep's when φ is still its φ (the
    /// same values, not recomputed), else computed.
    fn phi_sin_cos(&self) -> (f64, f64) {
        let phi = self.state[idx::PHI];
        if phi.to_bits() == self.phi_trig.0 {
            self.phi_trig.1
        } else {
            phi.sin_cos()
        }
    }

    /// Whether the episode has taken its `max_episode_steps` steps (each of
    /// `control_steps_per_action` control steps).
    pub(super) fn at_step_limit(&self) -> bool {
        let per_action = self.config.control_steps_per_action() as u64;
        self.steps as u64 >= self.episode.max_episode_steps as u64 * per_action
    }

    /// One step: the action held over `control_steps_per_action` control steps (one unless
    /// `action_period` is set; fewer when the episode ends first), a residual's base acting at
    /// each, and reported as one step whose reward is the task's for one period of that
    /// length. On an invalid action returns an error and changes nothing.
    pub fn step(&mut self, action: &[f32]) -> Result<StepResult> {
        check_action(action)?;
        if self.needs_reset {
            return Err(Error::InvalidState(
                "call reset() before step(); the episode has ended or never started".into(),
            ));
        }
        let per_action = self.config.control_steps_per_action();
        let prev_progress = self.progress;
        let mut summary = StepSummary::default();
        let (mut effort, mut taken) = (0.0, 0u32);
        let (outcome, obs) = loop {
            let a = self.applied_action(action);
            let tau = self.torques(a);
            self.last_torque = tau;
            self.last_action = a.map(|v| v as f32);
            effort += (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) / 3.0;
            let outcome = self.integrate(&tau, &mut summary);
            // Constraint residual |A(q) q̇| of (2)–(4), sampled once per control step.
            self.acc.violation = self.acc.violation.max(
                self.plant
                    .constraint_residual_at(&self.state, self.phi_sin_cos()),
            );
            self.steps += 1;
            taken += 1;
            let obs = self.observe_after_step();
            if outcome != Outcome::Running || taken == per_action || self.at_step_limit() {
                break (outcome, obs);
            }
        };
        summary.effort = effort / taken as f64;
        summary.progress_delta = self.progress - prev_progress;
        summary.outcome = outcome;
        // The reward counts steps, and the steps left of the limit, in the agent's steps.
        summary.steps = self.steps.div_ceil(per_action);
        summary.max_episode_steps = self.episode.max_episode_steps;
        let scales = RewardScales {
            v_ref: self.episode.v_ref,
            control_dt: self.config.control_dt * taken as f64,
            seam_lost_bound: self.episode.seam_lost_bound,
        };
        let r = reward(self.config.task.reward, &scales, &summary);
        self.acc.ret += r;
        Ok(self.finish(outcome, obs, r))
    }
}
