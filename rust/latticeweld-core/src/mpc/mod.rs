//! A nonlinear model-predictive controller for the corner, solved by PANOC
//! (`optimization_engine`, OpEn) with the exact gradient from an adjoint sweep.
//!
//! Every replanning period (`block_s`, default one 0.1 s control step) it plans
//! `horizon_blocks` blocks of piecewise-constant inputs [u_r, u_l, τ_s] (wheel accelerations
//! through the computed-torque law (25), and the slider input) on the nominal model
//! ([`model`]) and applies the first block. The objective (docs/model.md §10) tracks a
//! reference point moving along the seam at v_ref from the tip's present arc length, with
//! the tip error split normal to the seam and along it, the tip's speed along the seam
//! against v_ref, P0's distance from the turning point, effort and input changes; the box
//! on the inputs is the torque and slider-input limits and the stroke is a penalty.
//!
//! Two variants: [`MpcVariant::Measured`] estimates the state from the observation
//! ([`estimator`]): the fair comparison; [`MpcVariant::Oracle`] reads the env's true state:
//! an upper reference only. The model is always the nominal robot, never the episode's.
//!
//! When PANOC fails or stops at its iteration limit with a plan costlier than the previous
//! plan shifted by one block, the shifted plan is applied instead (before any plan exists,
//! the tuned controller's action): a fallback, counted in [`MpcStats`].

mod batch;
pub mod estimator;
mod measured;
pub mod model;
pub mod observer;
pub mod predictor;
mod prior;
mod settings;

pub use batch::BatchMpc;
pub use settings::{MpcSettingSpec, MpcSettings, MpcStats, MPC_SETTINGS};

use std::sync::Arc;
use std::time::Instant;

use optimization_engine::{constraints::Rectangle, panoc::PANOCCache, panoc::PANOCOptimizer};

use crate::control::Variant;
use crate::env::{ActionMode, Env, EnvConfig, Layout, ACT_DIM};
use crate::error::{Error, Result};
use crate::geometry::Vec2;
use crate::plant::{idx, Plant};
use crate::policy::AnalyticPolicy;
use model::{ModelConstants, Problem, Reference, A_DIM, SAMPLES_PER_BLOCK, Z};
use observer::Observer;
pub use predictor::ObservationPredictor;

/// Which state the MPC plans from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MpcVariant {
    /// From the robot's measurements, through the estimator: the fair comparison.
    Measured,
    /// From the env's true state: an upper reference, not a competitor.
    Oracle,
}

impl MpcVariant {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "mpc" => Ok(Self::Measured),
            "mpc_oracle" => Ok(Self::Oracle),
            _ => Err(Error::invalid(
                "variant",
                format!("'{name}'"),
                "'mpc' or 'mpc_oracle'",
            )),
        }
    }
}

/// The MPC as a policy on one env.
#[derive(Clone, Debug)]
pub struct MpcPolicy {
    pub variant: MpcVariant,
    pub settings: MpcSettings,
    config: EnvConfig,
    nominal: Plant,
    model: ModelConstants,
    /// The job's layout as configured (the measured variant's map of the corner); shared, so
    /// that a control step borrows it without copying its seam.
    layout: Arc<Layout>,
    block_steps: usize,
    tuned: AnalyticPolicy,
    /// The current plan, `horizon_blocks` × [a_r, a_l, a_s], normalised.
    plan: Vec<f64>,
    have_plan: bool,
    /// Control steps since the last solve (the block being applied).
    since_solve: usize,
    turning_point: Option<Vec2>,
    /// The measured variant's state from the observations and its own commands.
    observer: Observer,
    /// The measured variant's last action (what `record_applied` compares with).
    last_action: Option<[f32; ACT_DIM]>,
    /// The input block actually applied at the last control step when it was not this
    /// policy's own (`record_applied`): the next solve's input-change term starts from it,
    /// while the block being applied stays the plan's.
    applied_block: Option<[f64; A_DIM]>,
    pub stats: MpcStats,
}

/// The wheel-speed filter's gain per control step (see [`Observer`]). Against encoder noise
/// of 0.01 rad/s it removes most of the yaw-rate noise the plan would otherwise react to;
/// under mismatch the correction keeps it unbiased.
pub const RATE_FILTER_GAIN: f64 = 0.25;

/// What the MPC plans from: the state z, the measured wheel speeds (for the computed
/// torque), the job's layout and v_ref.
struct Situation<'a> {
    z: Z,
    eta: [f64; 2],
    layout: &'a Layout,
    v_ref: f64,
    turning_point: Option<Vec2>,
}

/// A valid config of a CornerTurn task, or an error naming the task and `why`.
fn require_corner_task(config: &EnvConfig, why: &str) -> Result<()> {
    config.validate()?;
    if config.task.kind.is_corner() {
        Ok(())
    } else {
        Err(Error::invalid(
            "task",
            config.task.name,
            &format!("a CornerTurn task ({why})"),
        ))
    }
}

/// The observer predicts over the robot's measurement delay, which it must know: a delay
/// drawn per episode (`measurement_delay_range`) is not observed, and an observer built for
/// the construction value would act on every delayed episode as if it had none. An MPC
/// prior is rebuilt from each episode's config, which holds the drawn delay, so it is not
/// checked here.
fn require_known_delay(config: &EnvConfig) -> Result<()> {
    match config.draws.iter().find(|d| d.0 == "measurement_delay") {
        Some((_, r)) => Err(Error::invalid(
            "measurement_delay_range",
            format!("({}, {})", r.low, r.high),
            "unset, with measurement_delay fixed (an observer acting on the observations \
             predicts over the robot's own delay, which a per-episode draw hides from it)",
        )),
        None => Ok(()),
    }
}

impl ModelConstants {
    /// The nominal model of a config: its robot's constants, and the largest
    /// wheel-acceleration box the torque limit allows for any sign combination, with 10% kept
    /// for the bias terms of (25) (in computed-torque mode, within `u_p_max`).
    pub fn of(config: &EnvConfig, nominal: &Plant) -> Self {
        let p = &config.nominal;
        let mr = nominal.reduced_inertia(0.0);
        let mut wheel_accel_max =
            0.9 * config.tau_wheel_max / (mr[(0, 0)].abs() + mr[(0, 1)].abs());
        if config.action_mode == ActionMode::ComputedTorque {
            wheel_accel_max = wheel_accel_max.min(config.u_p_max);
        }
        Self {
            c: nominal.c(),
            r_w: p.r_w,
            slider_gain: p.r_p / p.j_slider,
            slider_damping: p.d_slider / p.j_slider,
            l_torch: p.l_torch,
            wheel_accel_max,
            tau_slider_max: config.tau_slider_max,
        }
    }
}

impl MpcPolicy {
    pub fn new(variant: MpcVariant, settings: MpcSettings, config: &EnvConfig) -> Result<Self> {
        require_corner_task(config, "the MPC welds one corner from its turning point")?;
        let block_steps = settings.block_steps(config.control_dt)?;
        let nominal = Plant::new(config.nominal.clone())?;
        let model = ModelConstants::of(config, &nominal);
        let plan = vec![0.0; settings.horizon_blocks * A_DIM];
        Ok(Self {
            variant,
            tuned: AnalyticPolicy::new(Variant::Tuned, config)?,
            layout: Arc::new((config.task.layout)(config)),
            config: config.clone(),
            nominal,
            model,
            block_steps,
            plan,
            have_plan: false,
            since_solve: 0,
            turning_point: None,
            observer: Observer::new(RATE_FILTER_GAIN),
            last_action: None,
            applied_block: None,
            settings,
            stats: MpcStats::default(),
        })
    }

    pub fn reset(&mut self) {
        self.tuned.reset();
        self.plan.iter_mut().for_each(|a| *a = 0.0);
        self.have_plan = false;
        self.since_solve = 0;
        self.turning_point = None;
        self.observer.reset();
        self.last_action = None;
        self.applied_block = None;
    }

    /// The normalised input block being applied (zeros before the first plan).
    fn current_block(&self) -> [f64; A_DIM] {
        if self.have_plan {
            [self.plan[0], self.plan[1], self.plan[2]]
        } else {
            [0.0; A_DIM]
        }
    }

    /// The action from the env's true state (the oracle variant); `obs` is the env's last
    /// observation (the tuned fallback and the supervisor run on it).
    pub fn act_true(&mut self, env: &Env) -> Result<[f32; ACT_DIM]> {
        if self.variant != MpcVariant::Oracle {
            return Err(Error::InvalidState(
                "mpc acts on observations: use act(obs)".into(),
            ));
        }
        let tuned = self.tuned.act(env.last_obs());
        let x = &env.state;
        let plant = env.plant();
        let p0 = crate::geometry::p0(&plant.params, x);
        let eta = [x[idx::DTH_R], x[idx::DTH_L]];
        let z = [
            p0[0],
            p0[1],
            x[idx::PHI],
            plant.yaw_rate(eta),
            plant.forward_speed(eta),
            x[idx::X_TS],
            x[idx::DX_TS],
        ];
        let layout = env.layout();
        let v_ref = env.episode_config().v_ref;
        Ok(self.decide(
            &Situation {
                z,
                eta,
                turning_point: layout.turning_point,
                layout,
                v_ref,
            },
            tuned,
        ))
    }

    /// Replans when the current block is over, then turns the current block into an action.
    fn decide(&mut self, s: &Situation<'_>, tuned: [f32; ACT_DIM]) -> [f32; ACT_DIM] {
        if self.since_solve == 0 || self.since_solve >= self.block_steps {
            self.since_solve = 0;
            if !self.solve(s) && !self.have_plan {
                self.since_solve = 1;
                return tuned;
            }
        }
        self.since_solve += 1;
        self.action_of(&self.plan[..A_DIM], s)
    }

    /// The env action for a normalised input block.
    fn action_of(&self, a: &[f64], s: &Situation<'_>) -> [f32; ACT_DIM] {
        let c = &self.config;
        let u_max = self.model.wheel_accel_max;
        let u_p = [a[0] * u_max, a[1] * u_max];
        let tau_s = a[2] * self.model.tau_slider_max;
        let out = match c.action_mode {
            ActionMode::Torque => {
                let t = self.nominal.computed_torque(s.z[2], s.eta, u_p);
                [
                    t[0] / c.tau_wheel_max,
                    t[1] / c.tau_wheel_max,
                    tau_s / c.tau_slider_max,
                ]
            }
            ActionMode::ComputedTorque => [
                u_p[0] / c.u_p_max,
                u_p[1] / c.u_p_max,
                tau_s / c.tau_slider_max,
            ],
        };
        out.map(|v| v.clamp(-1.0, 1.0) as f32)
    }

    /// The reference along the seam at every cost sample, from the tip's present arc.
    fn reference(&self, s: &Situation<'_>, h: f64) -> Reference {
        let tip = model::tip_of(&s.z, self.model.l_torch);
        let path = &s.layout.path;
        let s0 = path.progress(tip);
        let n = self.settings.horizon_blocks * SAMPLES_PER_BLOCK;
        let mut r = Reference {
            v_ref: s.v_ref,
            turning_point: s.turning_point,
            stroke: (
                self.settings.stroke_margin,
                self.config.nominal.l_ts - self.settings.stroke_margin,
            ),
            ..Default::default()
        };
        for j in 0..n {
            let (p, t) = path.point_at(s0 + s.v_ref * h * (j + 1) as f64);
            r.point.push(p);
            r.tangent.push(t);
            r.normal.push([-t[1], t[0]]);
        }
        match self.applied_block {
            Some(applied) => r.previous_input = applied,
            None => r.previous_input.copy_from_slice(&self.plan[..A_DIM]),
        }
        r
    }

    /// One PANOC solve, warm-started from the previous plan shifted by one block. True when
    /// a plan (new, or the shifted previous one) is in place.
    fn solve(&mut self, s: &Situation<'_>) -> bool {
        let h = self.settings.block_s / SAMPLES_PER_BLOCK as f64;
        let reference = self.reference(s, h);
        let problem = Problem {
            model: &self.model,
            weights: &self.settings.weights,
            reference: &reference,
            z0: s.z,
            h,
        };
        // Shift: drop the block just applied, repeat the last one.
        let mut shifted = self.plan.clone();
        if self.have_plan {
            shifted.rotate_left(A_DIM);
            let n = shifted.len();
            shifted.copy_within(n - 2 * A_DIM..n - A_DIM, n - A_DIM);
        }
        let dim = shifted.len();
        let (lo, hi) = (vec![-1.0; dim], vec![1.0; dim]);
        let bounds = Rectangle::new(Some(&lo), Some(&hi));
        let traj = std::cell::RefCell::new(Vec::with_capacity(dim));
        let cost = |a: &[f64], c: &mut f64| {
            *c = problem.cost(a, &mut traj.borrow_mut());
            Ok(())
        };
        let grad = |a: &[f64], g: &mut [f64]| {
            problem.gradient(a, g, &mut traj.borrow_mut());
            Ok(())
        };
        let mut cache = PANOCCache::new(dim, self.settings.tolerance, self.settings.lbfgs_memory);
        let mut u = shifted.clone();
        let started = Instant::now();
        let result = {
            let prob = optimization_engine::Problem::new(&bounds, grad, cost);
            PANOCOptimizer::new(prob, &mut cache)
                .with_max_iter(self.settings.max_iter)
                .solve(&mut u)
        };
        self.stats
            .solve_us
            .push(started.elapsed().as_secs_f64() as f32 * 1e6);
        self.stats.solves += 1;
        let mut traj = traj.into_inner();
        let accepted = match result {
            Ok(status) => {
                self.stats.iterations += status.iterations() as u64;
                let converged = status.has_converged();
                if !converged {
                    self.stats.unconverged += 1;
                }
                let finite = u.iter().all(|v| v.is_finite());
                finite
                    && (converged
                        || !self.have_plan
                        || problem.cost(&u, &mut traj) <= problem.cost(&shifted, &mut traj))
            }
            Err(_) => false,
        };
        if accepted {
            self.plan = u;
            self.have_plan = true;
        } else {
            self.stats.fallbacks += 1;
            if self.have_plan {
                self.plan = shifted;
            }
        }
        self.have_plan
    }
}
