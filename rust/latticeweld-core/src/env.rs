//! Environment logic shared by the single Gymnasium env and the batched env: reset, step,
//! observation, reward, termination and episode metrics. Python classes are thin shells.

use std::f64::consts::FRAC_PI_2;

use crate::rng::Rng as StdRng;
use rand::{Rng as _, SeedableRng};

use crate::control::{AnalyticController, Command, Phase, Variant};
use crate::error::{Error, Result};
use crate::geometry::{heading_dir, substep_geometry, tip_geometry, Cell, SubstepGeometry, Vec2};
use crate::params::RobotParams;
use crate::plant::{idx, Plant, State};
use crate::sensors::{measure, read_sensors, Measured, SensorNoise};

pub const OBS_DIM: usize = 10;
pub const ACT_DIM: usize = 3;

/// Observation scales: obs_i = measurement_i / OBS_SCALE_i (SI units below).
pub const OBS_NAMES: [&str; OBS_DIM] = [
    "x_s", "rear", "prox", "heading", "dtheta_r", "dtheta_l", "x_ts", "dx_ts", "v_weld", "v_ref",
];

/// Which task.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    CornerTurn,
    StraightSeam,
}

impl Task {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "corner_turn" => Ok(Task::CornerTurn),
            "straight_seam" => Ok(Task::StraightSeam),
            _ => Err(Error::unknown(
                &format!("task '{name}'"),
                &["corner_turn", "straight_seam"],
            )),
        }
    }
}

/// How the action in [-1, 1]^3 is interpreted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionMode {
    /// [τ_r, τ_l, τ_s] = a ⊙ [τ_wheel_max, τ_wheel_max, τ_slider_max].
    Torque,
    /// The paper's computed-torque input (eq 25): wheel accelerations u_p = a[0..2] u_p_max,
    /// turned into torques with the nominal model and the measured wheel speeds; τ_s = a[2] τ_slider_max.
    ComputedTorque,
}

/// Why an episode ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Outcome {
    #[default]
    Running = 0,
    Success = 1,
    SeamLost = 2,
    SensorSaturated = 3,
    SliderLimit = 4,
    WallContact = 5,
    LeftCell = 6,
    NumericalBlowup = 7,
    TimeLimit = 8,
}

impl Outcome {
    pub fn from_code(code: u8) -> Result<Self> {
        const ALL: [Outcome; 9] = [
            Outcome::Running,
            Outcome::Success,
            Outcome::SeamLost,
            Outcome::SensorSaturated,
            Outcome::SliderLimit,
            Outcome::WallContact,
            Outcome::LeftCell,
            Outcome::NumericalBlowup,
            Outcome::TimeLimit,
        ];
        ALL.get(code as usize)
            .copied()
            .ok_or_else(|| Error::invalid("outcome code", code, "[0, 8]"))
    }

    pub fn name(self) -> &'static str {
        match self {
            Outcome::Running => "running",
            Outcome::Success => "success",
            Outcome::SeamLost => "seam_lost",
            Outcome::SensorSaturated => "sensor_saturated",
            Outcome::SliderLimit => "slider_limit",
            Outcome::WallContact => "wall_contact",
            Outcome::LeftCell => "left_cell",
            Outcome::NumericalBlowup => "numerical_blowup",
            Outcome::TimeLimit => "time_limit",
        }
    }
}

/// Everything that configures an env. Defaults are documented in docs/envs.md.
#[derive(Clone, Debug)]
pub struct EnvConfig {
    pub task: Task,
    /// Control period, s (default 0.1). Must be a whole multiple of `physics_dt`.
    pub control_dt: f64,
    /// RK4 step, s (default 0.01, the paper's sampling time).
    pub physics_dt: f64,
    /// Episode length in control steps before truncation.
    pub max_episode_steps: u32,
    pub action_mode: ActionMode,
    /// Wheel torque limit, N m (default 0.1).
    pub tau_wheel_max: f64,
    /// Slider input limit, N m (default 400, in the paper's units where J = 100 kg m²).
    pub tau_slider_max: f64,
    /// Wheel acceleration limit in computed-torque mode, rad/s² (default 8).
    pub u_p_max: f64,
    /// Reference weld speed, m/s (default 0.0075).
    pub v_ref: f64,
    /// Seam error beyond which the seam counts as lost, m (default 0.015).
    pub seam_lost_bound: f64,
    /// Sensor noise std devs (default all zero).
    pub noise: SensorNoise,
    /// Relative parameter mismatch: plant masses, inertias and frictions are drawn per episode
    /// uniformly in [1 − m, 1 + m] × nominal (default 0).
    pub mismatch: f64,
    /// Wheel axle viscous friction, N m s/rad (default 0).
    pub wheel_friction: f64,
    /// Slider rack viscous friction, N s/m (default 0).
    pub slider_friction: f64,
    /// Scale of the wide initial-state spread option (default 0: only the small spread).
    pub init_spread: f64,
    /// Nominal model: what the analytic controllers and the computed-torque action believe.
    pub nominal: RobotParams,
}

impl EnvConfig {
    pub fn new(task: Task) -> Self {
        Self {
            task,
            control_dt: 0.1,
            physics_dt: 0.01,
            max_episode_steps: match task {
                Task::CornerTurn => 1200,
                Task::StraightSeam => 800,
            },
            action_mode: ActionMode::Torque,
            tau_wheel_max: 0.1,
            tau_slider_max: 400.0,
            u_p_max: 8.0,
            v_ref: 0.0075,
            seam_lost_bound: 0.015,
            noise: SensorNoise::default(),
            mismatch: 0.0,
            wheel_friction: 0.0,
            slider_friction: 0.0,
            init_spread: 0.0,
            nominal: RobotParams::default(),
        }
    }

    pub fn substeps(&self) -> usize {
        (self.control_dt / self.physics_dt).round() as usize
    }

    /// Validates every field; errors name the field and its valid range.
    pub fn validate(&self) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(name, v, "(0, inf), finite"))
            }
        };
        let non_negative = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(name, v, "[0, inf), finite"))
            }
        };
        if !(self.physics_dt.is_finite() && self.physics_dt > 0.0 && self.physics_dt <= 0.05) {
            return Err(Error::invalid("physics_dt", self.physics_dt, "(0, 0.05] s"));
        }
        if !(self.control_dt.is_finite()
            && self.control_dt >= self.physics_dt
            && self.control_dt <= 1.0)
        {
            return Err(Error::invalid(
                "control_dt",
                self.control_dt,
                "[physics_dt, 1] s",
            ));
        }
        let ratio = self.control_dt / self.physics_dt;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(Error::invalid(
                "control_dt",
                self.control_dt,
                "a whole multiple of physics_dt",
            ));
        }
        if self.max_episode_steps == 0 {
            return Err(Error::invalid("max_episode_steps", 0, "[1, 2^32)"));
        }
        positive("tau_wheel_max", self.tau_wheel_max)?;
        positive("tau_slider_max", self.tau_slider_max)?;
        positive("u_p_max", self.u_p_max)?;
        if !(self.v_ref.is_finite() && self.v_ref > 0.0 && self.v_ref <= 0.05) {
            return Err(Error::invalid("v_ref", self.v_ref, "(0, 0.05] m/s"));
        }
        if !(self.seam_lost_bound.is_finite()
            && self.seam_lost_bound > 0.0
            && self.seam_lost_bound < self.nominal.l_torch)
        {
            return Err(Error::invalid(
                "seam_lost_bound",
                self.seam_lost_bound,
                "(0, l_torch) m",
            ));
        }
        if !(self.mismatch.is_finite() && (0.0..=0.5).contains(&self.mismatch)) {
            return Err(Error::invalid("mismatch", self.mismatch, "[0, 0.5]"));
        }
        non_negative("wheel_friction", self.wheel_friction)?;
        non_negative("slider_friction", self.slider_friction)?;
        if !(self.init_spread.is_finite() && (0.0..=3.0).contains(&self.init_spread)) {
            return Err(Error::invalid("init_spread", self.init_spread, "[0, 3]"));
        }
        self.nominal.validate()
    }

    /// Scales from SI measurements to observations.
    pub fn obs_scales(&self) -> [f64; OBS_DIM] {
        let p = &self.nominal;
        [
            p.l_s, p.l_rear, p.l_prox, FRAC_PI_2, 1.0, 1.0, p.l_ts, 0.01, self.v_ref, 0.01,
        ]
    }

    /// Observation bounds (after scaling); observations are clipped into them.
    pub fn obs_bounds(&self) -> ([f32; OBS_DIM], [f32; OBS_DIM]) {
        (
            [0.0, 0.0, 0.0, -2.0, -20.0, -20.0, -0.5, -20.0, -20.0, 0.0],
            [1.0, 1.0, 1.0, 2.0, 20.0, 20.0, 1.5, 20.0, 20.0, 5.0],
        )
    }
}

/// The task's seam section: a polyline along wall roots, welded from its first point.
#[derive(Clone, Debug)]
pub struct SeamPath {
    pub points: Vec<Vec2>,
}

impl SeamPath {
    pub fn length(&self) -> f64 {
        self.points.windows(2).map(|w| dist(w[0], w[1])).sum()
    }

    /// Whether `p` is within `radius` of an interior vertex (a corner) of the path.
    pub fn near_vertex(&self, p: Vec2, radius: f64) -> bool {
        let n = self.points.len();
        n > 2 && self.points[1..n - 1].iter().any(|v| dist(p, *v) < radius)
    }

    /// Arc length of the point of the path nearest `p` (clamped to the path).
    pub fn progress(&self, p: Vec2) -> f64 {
        let mut best = (f64::INFINITY, 0.0);
        let mut start = 0.0;
        for w in self.points.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = dist(a, b);
            let t = (((p[0] - a[0]) * (b[0] - a[0]) + (p[1] - a[1]) * (b[1] - a[1])) / (len * len))
                .clamp(0.0, 1.0);
            let q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            let d = dist(p, q);
            if d < best.0 {
                best = (d, start + t * len);
            }
            start += len;
        }
        best.1
    }
}

fn dist(a: Vec2, b: Vec2) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Per-step information.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepInfo {
    /// Seam error at the end of the step, mm.
    pub seam_error_mm: f64,
    /// True weld speed at the end of the step, mm/s.
    pub weld_speed_mm_s: f64,
    pub tip: Vec2,
    /// 0 approach, 1 first seam, 2 second seam, 3 section done.
    pub phase: u8,
    /// Seam progress along the task's section, m.
    pub progress: f64,
}

/// Metrics of a whole episode; the same for every policy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EpisodeMetrics {
    pub completed: bool,
    pub seam_rms_mm: f64,
    pub seam_max_mm: f64,
    pub speed_rmse_mm_s: f64,
    pub speed_max_err_mm_s: f64,
    pub duration_s: f64,
    /// ∫ Σ |τ_i ω_i| dt over both wheels and the slider rotor, J.
    pub energy_j: f64,
    /// Max |A(q) q̇| over the episode, m/s.
    pub constraint_violation: f64,
    pub outcome: Outcome,
    pub episode_return: f64,
    pub steps: u32,
}

#[derive(Clone, Debug, Default)]
struct Accumulator {
    seam_sq: f64,
    seam_max: f64,
    speed_sq: f64,
    speed_max: f64,
    samples: u64,
    energy: f64,
    violation: f64,
    ret: f64,
}

/// Result of one env step.
#[derive(Clone, Copy, Debug)]
pub struct StepResult {
    pub obs: [f32; OBS_DIM],
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub info: StepInfo,
    /// Set when the episode ended in this step.
    pub metrics: Option<EpisodeMetrics>,
}

/// Reward weights (documented in docs/envs.md and the env docstrings).
pub const W_PROGRESS: f64 = 1.0;
pub const W_SPEED: f64 = 0.5;
pub const W_SEAM: f64 = 0.5;
pub const W_EFFORT: f64 = 0.05;
pub const FAILURE_PENALTY: f64 = 50.0;
/// Radius around an inside corner where weld-speed errors are not scored, m (2 mm).
pub const CORNER_EXCLUSION: f64 = 0.002;
/// Seam-error scale of the reward, m (1 mm).
pub const SEAM_SCALE: f64 = 0.001;

/// One environment instance.
#[derive(Clone, Debug)]
pub struct Env {
    pub config: EnvConfig,
    nominal_plant: Plant,
    plant: Plant,
    cell: Cell,
    path: SeamPath,
    weld_start: f64,
    first_seam_heading: f64,
    pub state: State,
    rng: StdRng,
    steps: u32,
    progress: f64,
    acc: Accumulator,
    last_obs: [f32; OBS_DIM],
    done: bool,
    needs_reset: bool,
    outcome: Outcome,
    /// Bead laid so far (tip positions while welding), for rendering.
    pub bead: Vec<Vec2>,
    pub keep_bead: bool,
}

impl Env {
    pub fn new(config: EnvConfig) -> Result<Self> {
        config.validate()?;
        let nominal_plant = Plant::new(config.nominal.clone())?;
        let (cell, path, weld_start) = layout(&config);
        Ok(Self {
            plant: nominal_plant.clone(),
            nominal_plant,
            cell,
            path,
            weld_start,
            first_seam_heading: FRAC_PI_2,
            state: [0.0; 9],
            rng: StdRng::seed_from_u64(0),
            steps: 0,
            progress: 0.0,
            acc: Accumulator::default(),
            last_obs: [0.0; OBS_DIM],
            done: false,
            needs_reset: true,
            outcome: Outcome::Running,
            bead: Vec::new(),
            keep_bead: false,
            config,
        })
    }

    pub fn cell(&self) -> &Cell {
        &self.cell
    }

    pub fn path(&self) -> &SeamPath {
        &self.path
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Resets; `seed` re-seeds the env's RNG, otherwise its stream continues.
    pub fn reset(&mut self, seed: Option<u64>) -> ([f32; OBS_DIM], StepInfo) {
        if let Some(s) = seed {
            self.rng = StdRng::seed_from_u64(s);
        }
        let c = &self.config;
        // Plant parameters for this episode: nominal, with friction disturbances and mismatch.
        let mut p = c.nominal.clone();
        p.wheel_friction = c.wheel_friction;
        p.slider_friction = c.slider_friction;
        if c.mismatch > 0.0 {
            let m = c.mismatch;
            for v in p.mismatch_fields_mut() {
                *v *= 1.0 + self.rng.random_range(-m..=m);
            }
        }
        self.plant = Plant::new(p).expect("mismatch keeps parameters positive");
        self.state = initial_state(&self.config, &mut self.rng);
        self.steps = 0;
        self.acc = Accumulator::default();
        self.done = false;
        self.needs_reset = false;
        self.outcome = Outcome::Running;
        self.bead.clear();
        let geo = tip_geometry(&self.plant.params, &self.cell, &self.state);
        self.progress = self.path.progress(geo.tip);
        let obs = self.observe();
        self.last_obs = obs;
        (obs, self.info())
    }

    /// Measurements (with noise) of the current state.
    fn measure(&mut self) -> Measured {
        let r = read_sensors(
            &self.plant.params,
            &self.cell,
            &self.state,
            &self.config.noise,
            &mut self.rng,
        );
        measure(
            &self.config.nominal,
            &r,
            self.first_seam_heading,
            self.config.v_ref,
        )
    }

    fn observe(&mut self) -> [f32; OBS_DIM] {
        let m = self.measure();
        obs_from_measured(&self.config, &m)
    }

    pub fn last_obs(&self) -> [f32; OBS_DIM] {
        self.last_obs
    }

    fn info(&self) -> StepInfo {
        let geo = tip_geometry(&self.plant.params, &self.cell, &self.state);
        let len = self.path.length();
        let phase = if self.progress < self.weld_start {
            0
        } else if self.progress >= len - 1e-9 {
            3
        } else if self.config.task == Task::CornerTurn && self.progress >= len / 2.0 {
            2
        } else {
            1
        };
        StepInfo {
            seam_error_mm: geo.seam_error * 1e3,
            weld_speed_mm_s: geo.weld_speed * 1e3,
            tip: geo.tip,
            phase,
            progress: self.progress,
        }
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

    /// Torques the actuators apply for a (clipped) action, given the current measurements.
    fn torques(&self, a: [f64; 3], m_eta: [f64; 2]) -> [f64; 3] {
        let c = &self.config;
        let tau_s = a[2] * c.tau_slider_max;
        let (tr, tl) = match c.action_mode {
            ActionMode::Torque => (a[0] * c.tau_wheel_max, a[1] * c.tau_wheel_max),
            ActionMode::ComputedTorque => {
                let t = self.nominal_plant.computed_torque(
                    0.0,
                    m_eta,
                    [a[0] * c.u_p_max, a[1] * c.u_p_max],
                );
                (t[0], t[1])
            }
        };
        let lim = c.tau_wheel_max;
        [tr.clamp(-lim, lim), tl.clamp(-lim, lim), tau_s]
    }

    /// One control step. On an invalid action returns an error and changes nothing.
    pub fn step(&mut self, action: &[f32]) -> Result<StepResult> {
        Self::check_action(action)?;
        if self.needs_reset {
            return Err(Error::InvalidState(
                "call reset() before step(); the episode has ended or never started".into(),
            ));
        }
        let a = [
            (action[0] as f64).clamp(-1.0, 1.0),
            (action[1] as f64).clamp(-1.0, 1.0),
            (action[2] as f64).clamp(-1.0, 1.0),
        ];
        // The computed-torque action uses the wheel speeds the robot measured at the start of
        // the step (they are in the last observation).
        let scales = self.config.obs_scales();
        let m_eta = [
            self.last_obs[4] as f64 * scales[4],
            self.last_obs[5] as f64 * scales[5],
        ];
        let tau = self.torques(a, m_eta);
        let dt = self.config.physics_dt;
        let p = self.plant.params.clone();
        let len = self.path.length();
        let mut outcome = Outcome::Running;
        let prev_progress = self.progress;
        let mut seam_sq_step = 0.0;
        let mut speed_sq_step = 0.0;
        let mut weld_samples = 0u32;
        for _ in 0..self.config.substeps() {
            let before = self.state;
            self.plant.rk4_step(&mut self.state, &tau, dt);
            let x = &self.state;
            if x.iter().any(|v| !v.is_finite() || v.abs() > 1e6) {
                self.state = before;
                outcome = Outcome::NumericalBlowup;
                break;
            }
            let power = (tau[0] * x[idx::DTH_R]).abs()
                + (tau[1] * x[idx::DTH_L]).abs()
                + (tau[2] * x[idx::DX_TS] / p.r_p).abs();
            self.acc.energy += power * dt;
            let sub = substep_geometry(&p, &self.cell, x);
            let geo = sub.tip;
            let s = self.path.progress(geo.tip);
            self.progress = s;
            let welding = s >= self.weld_start && s < len;
            if welding {
                let e = geo.seam_error;
                // The seam turns by 90° at an inside corner, where the tangential speed is not
                // defined: weld-speed errors are not scored within CORNER_EXCLUSION of it.
                let ev = if self.path.near_vertex(geo.tip, CORNER_EXCLUSION) {
                    0.0
                } else {
                    geo.weld_speed - self.config.v_ref
                };
                self.acc.seam_sq += e * e;
                self.acc.seam_max = self.acc.seam_max.max(e.abs());
                self.acc.speed_sq += ev * ev;
                self.acc.speed_max = self.acc.speed_max.max(ev.abs());
                self.acc.samples += 1;
                seam_sq_step += e * e;
                speed_sq_step += ev * ev;
                weld_samples += 1;
                if self.keep_bead {
                    self.bead.push(geo.tip);
                }
            }
            outcome = self.check_failure(&sub, welding);
            if outcome != Outcome::Running {
                break;
            }
            if s >= len - 1e-6 {
                outcome = Outcome::Success;
                break;
            }
        }
        // Constraint residual |A(q) q̇| of (2)–(4), sampled once per control step.
        self.acc.violation = self
            .acc
            .violation
            .max(self.plant.constraint_residual(&self.state));
        self.steps += 1;
        let obs = self.observe();
        self.last_obs = obs;

        // Reward: progress at the reference speed scores 1 per step; speed and seam errors
        // (over the welding part of the step) and effort are penalised; failure costs 50.
        let progress_term = ((self.progress - prev_progress)
            / (self.config.v_ref * self.config.control_dt))
            .clamp(-1.0, 1.0); // clipped at 1: welding faster than the reference earns nothing
        let n = weld_samples.max(1) as f64;
        let speed_term = if weld_samples > 0 {
            (speed_sq_step / n / self.config.v_ref.powi(2)).min(4.0)
        } else {
            0.0
        };
        let seam_term = if weld_samples > 0 {
            (seam_sq_step / n / SEAM_SCALE.powi(2)).min(4.0)
        } else {
            0.0
        };
        let effort = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) / 3.0;
        let failed = !matches!(outcome, Outcome::Running | Outcome::Success);
        // A failure costs FAILURE_PENALTY plus the weld-speed penalty of standing still for the
        // rest of the time limit, so ending an episode early never beats standing still.
        let failure_cost = if failed {
            let remaining = self.config.max_episode_steps.saturating_sub(self.steps + 1) as f64;
            FAILURE_PENALTY + W_SPEED * remaining
        } else {
            0.0
        };
        let reward = W_PROGRESS * progress_term
            - W_SPEED * speed_term
            - W_SEAM * seam_term
            - W_EFFORT * effort
            - failure_cost;
        self.acc.ret += reward;

        let terminated = outcome != Outcome::Running;
        let truncated = !terminated && self.steps >= self.config.max_episode_steps;
        if truncated {
            outcome = Outcome::TimeLimit;
        }
        let metrics = if terminated || truncated {
            self.done = true;
            self.needs_reset = true;
            self.outcome = outcome;
            Some(self.metrics(outcome))
        } else {
            None
        };
        Ok(StepResult {
            obs,
            reward,
            terminated,
            truncated,
            info: self.info(),
            metrics,
        })
    }

    fn check_failure(&self, g: &SubstepGeometry, welding: bool) -> Outcome {
        let p = &self.plant.params;
        let x = &self.state;
        let (wall_gap, _) = self.cell.nearest_wall(g.p0);
        if wall_gap <= 0.0 {
            return Outcome::LeftCell;
        }
        if wall_gap < p.r_body || g.x_s_raw <= 0.0 {
            return Outcome::WallContact;
        }
        if x[idx::X_TS] < 0.0 || x[idx::X_TS] > p.l_ts {
            return Outcome::SliderLimit;
        }
        if g.x_s_raw >= p.l_s {
            return Outcome::SensorSaturated;
        }
        if welding && g.tip.seam_error.abs() > self.config.seam_lost_bound {
            return Outcome::SeamLost;
        }
        Outcome::Running
    }

    /// Metrics of the current (or just finished) episode, available at any step.
    pub fn episode_metrics(&self) -> EpisodeMetrics {
        self.metrics(self.outcome)
    }

    fn metrics(&self, outcome: Outcome) -> EpisodeMetrics {
        let n = self.acc.samples.max(1) as f64;
        EpisodeMetrics {
            completed: outcome == Outcome::Success,
            seam_rms_mm: (self.acc.seam_sq / n).sqrt() * 1e3,
            seam_max_mm: self.acc.seam_max * 1e3,
            speed_rmse_mm_s: (self.acc.speed_sq / n).sqrt() * 1e3,
            speed_max_err_mm_s: self.acc.speed_max * 1e3,
            duration_s: self.steps as f64 * self.config.control_dt,
            energy_j: self.acc.energy,
            constraint_violation: self.acc.violation,
            outcome,
            episode_return: self.acc.ret,
            steps: self.steps,
        }
    }
}

/// Cell, seam section and the arc length where welding starts, per task.
fn layout(c: &EnvConfig) -> (Cell, SeamPath, f64) {
    match c.task {
        Task::CornerTurn => {
            // The turning point sits x0 = 255 mm from both walls of the North-West corner.
            let x0 = 0.255;
            let cell = Cell::new(0.0, 1.0, -0.5, 0.5).unwrap();
            let path = SeamPath {
                points: vec![[0.0, cell.y_max - x0], [0.0, cell.y_max], [x0, cell.y_max]],
            };
            (cell, path, 0.0)
        }
        Task::StraightSeam => {
            // Fig. 5 start; welding starts at Y = 80 mm and the section ends at Y = 380 mm.
            let cell = Cell::new(0.0, 1.0, -0.5, 1.0).unwrap();
            let path = SeamPath {
                points: vec![[0.0, 0.0], [0.0, 0.38]],
            };
            (cell, path, 0.08)
        }
    }
}

/// Nominal start plus the small spread (always) and the wide spread (option).
fn initial_state(c: &EnvConfig, rng: &mut StdRng) -> State {
    let p = &c.nominal;
    // Half-widths of the uniform spread: small (always) and wide (× init_spread).
    let small = [0.001, 0.5f64.to_radians(), 0.001, 0.01];
    let wide = [0.005, 3f64.to_radians(), 0.005, 0.05];
    let mut draw = |i: usize| {
        let h = small[i] + c.init_spread * wide[i];
        rng.random_range(-h..=h)
    };
    let (p0x, p0y, phi, x_ts) = match c.task {
        Task::CornerTurn => (
            0.255 + draw(0),
            0.5 - 0.255 + draw(0),
            FRAC_PI_2 + draw(1),
            0.255 - p.l_torch + draw(2),
        ),
        Task::StraightSeam => {
            let phi = 80f64.to_radians() + draw(1);
            // Table 2 places Pc at (257 mm, 0); P0 = Pc − d h.
            let h = heading_dir(phi);
            (
                0.257 + draw(0) - p.d * h[0],
                draw(0) - p.d * h[1],
                phi,
                0.175 + draw(2),
            )
        }
    };
    let h = heading_dir(phi);
    let mut x = [0.0; 9];
    x[idx::X_C] = p0x + p.d * h[0];
    x[idx::Y_C] = p0y + p.d * h[1];
    x[idx::PHI] = phi;
    x[idx::DTH_R] = draw(3);
    x[idx::DTH_L] = draw(3);
    x[idx::X_TS] = x_ts;
    x
}

/// Scales and clips measurements into the observation box.
pub fn obs_from_measured(c: &EnvConfig, m: &Measured) -> [f32; OBS_DIM] {
    let s = c.obs_scales();
    let (lo, hi) = c.obs_bounds();
    let raw = [
        m.x_s,
        m.rear,
        m.prox,
        m.heading,
        m.dtheta_r,
        m.dtheta_l,
        m.x_ts,
        m.dx_ts,
        m.weld_speed,
        m.v_ref,
    ];
    let mut obs = [0f32; OBS_DIM];
    for i in 0..OBS_DIM {
        let v = (raw[i] / s[i]) as f32;
        obs[i] = if v.is_finite() {
            v.clamp(lo[i], hi[i])
        } else {
            0.0
        };
    }
    obs
}

/// Inverse of [`obs_from_measured`] (up to clipping and f32 rounding).
pub fn measured_from_obs(c: &EnvConfig, obs: &[f32]) -> Measured {
    let s = c.obs_scales();
    let v = |i: usize| obs[i] as f64 * s[i];
    Measured {
        x_s: v(0),
        rear: v(1),
        prox: v(2),
        heading: v(3),
        dtheta_r: v(4),
        dtheta_l: v(5),
        x_ts: v(6),
        dx_ts: v(7),
        weld_speed: v(8),
        v_ref: v(9),
    }
}

/// An analytic controller as a policy on the env's observations and action space.
#[derive(Clone, Debug)]
pub struct AnalyticPolicy {
    pub controller: AnalyticController,
    config: EnvConfig,
}

impl AnalyticPolicy {
    pub fn new(variant: Variant, config: &EnvConfig) -> Result<Self> {
        config.validate()?;
        let phase = match config.task {
            Task::CornerTurn => Phase::Turning,
            Task::StraightSeam => Phase::Straight,
        };
        let controller = AnalyticController::new(
            variant,
            Default::default(),
            config.nominal.clone(),
            config.control_dt,
            phase,
        )?;
        Ok(Self {
            controller,
            config: config.clone(),
        })
    }

    pub fn reset(&mut self) {
        self.controller.reset();
    }

    /// The controller's command for an observation.
    pub fn command(&mut self, obs: &[f32]) -> Command {
        self.controller.act(&measured_from_obs(&self.config, obs))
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
        [
            a[0].clamp(-1.0, 1.0) as f32,
            a[1].clamp(-1.0, 1.0) as f32,
            a[2].clamp(-1.0, 1.0) as f32,
        ]
    }
}

/// A configuration value from a caller (number or string).
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigValue {
    Num(f64),
    Str(String),
}

/// Names accepted by [`EnvConfig::set`] (plus `noise.<channel>` and `params.<field>`).
pub const CONFIG_NAMES: [&str; 14] = [
    "control_dt",
    "physics_dt",
    "max_episode_steps",
    "action_mode",
    "tau_wheel_max",
    "tau_slider_max",
    "u_p_max",
    "v_ref",
    "seam_lost_bound",
    "noise",
    "mismatch",
    "wheel_friction",
    "slider_friction",
    "init_spread",
];

impl EnvConfig {
    /// Sets one option by name. `noise` is a scale of [`SensorNoise::typical`] (0 = off);
    /// `noise.<channel>` sets one std dev; `params.<field>` overrides a nominal parameter.
    /// Call [`EnvConfig::validate`] after the last change.
    pub fn set(&mut self, name: &str, value: &ConfigValue) -> Result<()> {
        let num = |v: &ConfigValue| match v {
            ConfigValue::Num(x) => Ok(*x),
            ConfigValue::Str(s) => Err(Error::invalid(name, format!("'{s}'"), "a number")),
        };
        if let Some(channel) = name.strip_prefix("noise.") {
            return self.noise.set(channel, num(value)?);
        }
        if let Some(field) = name.strip_prefix("params.") {
            return self.nominal.set(field, num(value)?);
        }
        match name {
            "action_mode" => {
                self.action_mode = match value {
                    ConfigValue::Str(s) if s == "torque" => ActionMode::Torque,
                    ConfigValue::Str(s) if s == "computed_torque" => ActionMode::ComputedTorque,
                    other => {
                        return Err(Error::invalid(
                            "action_mode",
                            format!("{other:?}"),
                            "'torque' or 'computed_torque'",
                        ))
                    }
                }
            }
            "noise" => {
                let k = num(value)?;
                if !(k.is_finite() && k >= 0.0) {
                    return Err(Error::invalid(
                        "noise",
                        k,
                        "[0, inf): a scale of the typical noise",
                    ));
                }
                self.noise = SensorNoise::typical().scaled(k);
            }
            "max_episode_steps" => {
                let v = num(value)?;
                if !((1.0..4.0e9).contains(&v) && v.fract() == 0.0) {
                    return Err(Error::invalid(
                        "max_episode_steps",
                        v,
                        "whole numbers in [1, 4e9)",
                    ));
                }
                self.max_episode_steps = v as u32;
            }
            _ => {
                let v = num(value)?;
                let slot = match name {
                    "control_dt" => &mut self.control_dt,
                    "physics_dt" => &mut self.physics_dt,
                    "tau_wheel_max" => &mut self.tau_wheel_max,
                    "tau_slider_max" => &mut self.tau_slider_max,
                    "u_p_max" => &mut self.u_p_max,
                    "v_ref" => &mut self.v_ref,
                    "seam_lost_bound" => &mut self.seam_lost_bound,
                    "mismatch" => &mut self.mismatch,
                    "wheel_friction" => &mut self.wheel_friction,
                    "slider_friction" => &mut self.slider_friction,
                    "init_spread" => &mut self.init_spread,
                    _ => return Err(Error::unknown(name, &CONFIG_NAMES)),
                };
                *slot = v;
            }
        }
        Ok(())
    }

    /// Builds a config from name/value pairs over the task's defaults and validates it.
    pub fn from_pairs(task: Task, pairs: &[(String, ConfigValue)]) -> Result<Self> {
        let mut c = Self::new(task);
        for (k, v) in pairs {
            c.set(k, v)?;
        }
        c.validate()?;
        Ok(c)
    }
}

/// Exact snapshot of an env's mutable state (for pickle and deepcopy), as f64 words
/// (integers and RNG words are bit-cast, so the round trip is exact).
impl Env {
    pub fn snapshot(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(64 + 2 * self.bead.len());
        out.extend_from_slice(&self.state);
        out.extend(self.rng.state().iter().map(|w| f64::from_bits(*w)));
        let p = &self.plant.params;
        out.extend_from_slice(&p.mismatch_fields());
        out.push(self.steps as f64);
        out.push(self.progress);
        let a = &self.acc;
        out.extend_from_slice(&[
            a.seam_sq,
            a.seam_max,
            a.speed_sq,
            a.speed_max,
            f64::from_bits(a.samples),
            a.energy,
            a.violation,
            a.ret,
        ]);
        out.extend(self.last_obs.iter().map(|v| *v as f64));
        out.push(self.done as u8 as f64);
        out.push(self.needs_reset as u8 as f64);
        out.push(self.keep_bead as u8 as f64);
        out.push(self.outcome as u8 as f64);
        for b in &self.bead {
            out.extend_from_slice(b);
        }
        out
    }

    pub fn restore(&mut self, s: &[f64]) -> Result<()> {
        const FIXED: usize = 9 + 4 + 9 + 2 + 8 + OBS_DIM + 4;
        if s.len() < FIXED || (s.len() - FIXED) % 2 != 0 {
            return Err(Error::shape(
                "snapshot",
                format!("{FIXED} + 2k words"),
                format!("{} words", s.len()),
            ));
        }
        let mut it = s.iter().copied();
        let mut next = || it.next().expect("length checked");
        let mut state = [0.0; 9];
        state.iter_mut().for_each(|v| *v = next());
        let rng = [
            next().to_bits(),
            next().to_bits(),
            next().to_bits(),
            next().to_bits(),
        ];
        let mut p = self.config.nominal.clone();
        for v in p.mismatch_fields_mut() {
            *v = next();
        }
        let plant = Plant::new(p)?;
        let steps = next() as u32;
        let progress = next();
        let acc = Accumulator {
            seam_sq: next(),
            seam_max: next(),
            speed_sq: next(),
            speed_max: next(),
            samples: next().to_bits(),
            energy: next(),
            violation: next(),
            ret: next(),
        };
        let mut last_obs = [0f32; OBS_DIM];
        last_obs.iter_mut().for_each(|v| *v = next() as f32);
        let (done, needs_reset, keep_bead) = (next() != 0.0, next() != 0.0, next() != 0.0);
        let outcome = Outcome::from_code(next() as u8)?;
        let rest = &s[FIXED..];
        self.bead = rest.chunks(2).map(|c| [c[0], c[1]]).collect();
        self.state = state;
        self.rng = StdRng::from_state(rng);
        self.plant = plant;
        self.steps = steps;
        self.progress = progress;
        self.acc = acc;
        self.last_obs = last_obs;
        self.done = done;
        self.needs_reset = needs_reset;
        self.keep_bead = keep_bead;
        self.outcome = outcome;
        Ok(())
    }
}
