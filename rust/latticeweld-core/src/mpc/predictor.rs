//! The observation a policy would see now, from the one it sees and its own commands: the
//! robot's observer ([`super::observer`]) turned back into observation channels, a Smith
//! predictor. The change the nominal model predicts over the measurement delay is added to
//! the measured channels, so that the policy reads its own measurement moved to now, not a
//! model's reconstruction of it; the wheel speeds are the filtered ones, and the weld-speed
//! channel follows them (eq 20). Without a delay only the wheel speeds (and so the weld
//! speed) change.
//!
//! With [`ObservationPredictor::with_estimated_pose`] the pose sensors (seam, proximity,
//! rear and heading channels) read the observer's EKF pose instead of the measurement: the
//! channels the MPC itself plans from, filtered against the robot's commands.
//!
//! With [`ObservationPredictor::with_vertex_steps`] one feature follows the channels: the
//! control steps at v_ref the EKF's tip is short of the corner's vertex along the seam
//! ([`vertex_steps`]), the timing of the apex's slider reversal made explicit.
//!
//! It predicts from computed-torque actions (eq 25: the wheel accelerations are the
//! commands), in CornerTurn tasks (the job's map is one corner).

use std::sync::Arc;

use super::estimator::{prox_reading, rear_reading, seam_reading};
use super::measured::adopt_observed_job;
use super::model::{tip_of, zi, ModelConstants, Z};
use super::observer::Observer;
use crate::env::observation::{ch, weld_speed_channel, CHANNELS};
use crate::env::{ActionMode, EnvConfig, Layout, ACT_DIM};
use crate::error::{check_len, Error, Result};
use crate::plant::Plant;
use crate::policy::check_finite_obs;
use crate::sensors::wrap_angle;

#[derive(Clone, Debug)]
pub struct ObservationPredictor {
    config: EnvConfig,
    layout: Arc<Layout>,
    nominal: Plant,
    model: ModelConstants,
    observer: Observer,
    /// Pose sensors from the EKF's pose rather than the measurement.
    estimated_pose: bool,
    /// The vertex-steps feature after the channels.
    vertex_steps: bool,
    /// That feature at the last prediction (0 before the first).
    last_vertex_steps: f32,
}

/// The bound the vertex-steps feature is clipped to, control steps (3 s at the 0.1 s period):
/// far from the vertex only its side matters.
pub const VERTEX_STEPS_BOUND: f64 = 30.0;

/// Control steps at the episode's v_ref the tip of pose `z` is short of the corner's vertex,
/// along the seam (negative past it), clipped to ±[`VERTEX_STEPS_BOUND`]. The tip's arc is
/// its projection on the seam ([`tip_of`]).
pub fn vertex_steps(c: &EnvConfig, layout: &Layout, z: &Z) -> f64 {
    let tip = tip_of(z, c.nominal.l_torch);
    let vertex = layout.corners.first().map_or(0.0, |k| k.vertex_arc);
    let steps = (vertex - layout.progress(tip, vertex)) / (c.v_ref * c.control_dt);
    if steps.is_finite() {
        steps.clamp(-VERTEX_STEPS_BOUND, VERTEX_STEPS_BOUND)
    } else {
        0.0
    }
}

impl ObservationPredictor {
    /// For envs of `config`; `rate_gain` is the wheel-speed filter's gain per control step.
    pub fn new(config: &EnvConfig, rate_gain: f64) -> Result<Self> {
        super::require_corner_task(config, "the predictor's map is the job's one corner")?;
        super::require_known_delay(config)?;
        if config.action_mode != ActionMode::ComputedTorque {
            return Err(Error::invalid(
                "action_mode",
                "'torque'",
                "'computed_torque' (the predictor reads the commanded wheel accelerations)",
            ));
        }
        if !(rate_gain > 0.0 && rate_gain <= 1.0) {
            return Err(Error::invalid("rate_gain", rate_gain, "(0, 1]"));
        }
        let nominal = Plant::new(config.nominal.clone())?;
        Ok(Self {
            model: ModelConstants::of(config, &nominal),
            layout: Arc::new((config.task.layout)(config)),
            config: config.clone(),
            nominal,
            observer: Observer::new(rate_gain),
            estimated_pose: false,
            vertex_steps: false,
            last_vertex_steps: 0.0,
        })
    }

    /// The pose sensors' channels (x_s, prox, rear, heading) read from the observer's pose
    /// estimate (predicted to now) instead of the measurement moved to now.
    pub fn with_estimated_pose(mut self, on: bool) -> Self {
        self.estimated_pose = on;
        self
    }

    /// The [`vertex_steps`] feature after the observation's channels.
    pub fn with_vertex_steps(mut self, on: bool) -> Self {
        self.vertex_steps = on;
        self
    }

    pub fn obs_dim(&self) -> usize {
        self.config.obs_dim()
    }

    /// The prediction's length: the channels, then the features asked for.
    pub fn out_dim(&self) -> usize {
        self.obs_dim() + usize::from(self.vertex_steps)
    }

    pub fn reset(&mut self) {
        self.observer.reset();
        self.last_vertex_steps = 0.0;
    }

    /// `obs` as given, then the features as last predicted, into `out` (a row that did not
    /// start afresh in [`BatchPredictor::restart`]).
    fn unchanged(&self, obs: &[f32], out: &mut [f32]) {
        out[..obs.len()].copy_from_slice(obs);
        if self.vertex_steps {
            out[obs.len()] = self.last_vertex_steps;
        }
    }

    /// The observation predicted to now, then the features asked for, into `out`
    /// ([`Self::out_dim`] long).
    pub fn predict(&mut self, obs: &[f32], out: &mut [f32]) -> Result<()> {
        let (d, e) = (self.obs_dim(), self.out_dim());
        check_len("observation", obs.len(), d, &format!("{d} channels"))?;
        check_len("out", out.len(), e, &format!("{e} values"))?;
        check_finite_obs(obs)?;
        if !self.observer.started() {
            adopt_observed_job(&mut self.config, &mut self.layout, obs);
        }
        let seen =
            self.observer
                .observe(&self.config, &self.nominal, &self.model, &self.layout, obs);
        let (out, features) = out.split_at_mut(d);
        out.copy_from_slice(obs);
        let c = &self.config;
        if self.vertex_steps {
            self.last_vertex_steps = vertex_steps(c, &self.layout, &seen.z) as f32;
            features[0] = self.last_vertex_steps;
        }
        let shift = |out: &mut [f32], i: usize, delta: f64| {
            if i < out.len() {
                let ch = &CHANNELS[i];
                let v = out[i] as f64 + delta / (ch.scale)(c);
                out[i] = (v as f32).clamp(ch.low, ch.high);
            }
        };
        let now = readings(c, &self.layout, &seen.z);
        let change = |i: usize| seen.z[i] - seen.z_measured[i];
        let sensors = [ch::X_S, ch::PROX, ch::REAR].into_iter().enumerate();
        if self.estimated_pose {
            // The readings of the estimated pose now; the heading estimate less the measured
            // heading (both in the job's frame; the channel is relative to the current seam).
            for (k, i) in sensors {
                shift(out, i, now[k] - obs_value(c, obs, i));
            }
            let measured = seen.measured.heading + self.layout.first_seam_heading;
            shift(out, ch::HEADING, wrap_angle(seen.z[zi::PHI] - measured));
        } else {
            let then = readings(c, &self.layout, &seen.z_measured);
            for (k, i) in sensors {
                shift(out, i, now[k] - then[k]);
            }
            shift(out, ch::HEADING, change(zi::PHI));
        }
        shift(out, ch::X_TS, change(zi::XTS));
        shift(out, ch::DX_TS, change(zi::DXTS));
        // P0's displacement in the first seam's frame: what the odometry adds up.
        let (s, co) = self.layout.first_seam_heading.sin_cos();
        let (dx, dy) = (change(zi::PX), change(zi::PY));
        shift(out, ch::ODO_FORWARD, dx * co + dy * s);
        shift(out, ch::ODO_LATERAL, -dx * s + dy * co);
        shift(out, ch::ELAPSED, c.measurement_delay as f64 * c.control_dt);
        for (i, w) in [ch::DTHETA_R, ch::DTHETA_L].into_iter().zip(seen.eta) {
            let ch = &CHANNELS[i];
            out[i] = ((w / (ch.scale)(c)) as f32).clamp(ch.low, ch.high);
        }
        let ch = &CHANNELS[ch::V_WELD];
        out[ch::V_WELD] = weld_speed_channel(c, out).clamp(ch.low, ch.high);
        Ok(())
    }

    /// Records the (computed-torque) action applied to the last observation.
    pub fn record(&mut self, action: &[f32]) -> Result<()> {
        let block = Observer::block_of_action(&self.config, &self.model, action)?;
        self.observer.record(&self.config, block);
        Ok(())
    }
}

/// Channel `i` of `obs` in SI units.
fn obs_value(c: &EnvConfig, obs: &[f32], i: usize) -> f64 {
    obs[i] as f64 * (CHANNELS[i].scale)(c)
}

/// The range sensors [x_s, prox, rear] the pose of `z` gives, clipped to their ranges as
/// the sensors clip them.
fn readings(c: &EnvConfig, layout: &Layout, z: &Z) -> [f64; 3] {
    let p = &c.nominal;
    let x = [z[zi::PX], z[zi::PY], z[zi::PHI]];
    let cell = &layout.cell;
    let clip = |v: f64, range: f64| {
        if v.is_finite() {
            v.clamp(0.0, range)
        } else {
            range
        }
    };
    [
        clip(seam_reading(cell, &x, z[zi::XTS]), p.l_s),
        clip(prox_reading(p, cell, &x), p.l_prox),
        clip(rear_reading(p, cell, &x), p.l_rear),
    ]
}

/// The predictor for N envs; each env's is independent.
#[derive(Clone, Debug)]
pub struct BatchPredictor {
    pub predictors: Vec<ObservationPredictor>,
}

impl BatchPredictor {
    /// `num_envs` copies of `predictor`.
    pub fn new(predictor: ObservationPredictor, num_envs: usize) -> Result<Self> {
        crate::pool::check_num_envs(num_envs)?;
        Ok(Self {
            predictors: vec![predictor; num_envs],
        })
    }

    pub fn obs_dim(&self) -> usize {
        self.predictors[0].obs_dim()
    }

    pub fn out_dim(&self) -> usize {
        self.predictors[0].out_dim()
    }

    /// The shapes of a batch's observations, output and per-env flags (named), and the
    /// observations' finiteness, checked before any predictor changes; the observation's and
    /// the output's row lengths.
    fn check_batch(
        &self,
        obs: &[f32],
        out: &[f32],
        flags: Option<(&str, &[bool])>,
    ) -> Result<(usize, usize)> {
        let (n, d, e) = (self.predictors.len(), self.obs_dim(), self.out_dim());
        check_len(
            "observation",
            obs.len(),
            n * d,
            &format!("shape ({n}, {d})"),
        )?;
        check_len("out", out.len(), n * e, &format!("shape ({n}, {e})"))?;
        if let Some((name, f)) = flags {
            check_len(name, f.len(), n, &format!("{n} flags"))?;
        }
        check_finite_obs(obs)?;
        Ok((d, e))
    }

    /// Predicted observations for a batch; an env flagged in `episode_start` starts afresh.
    /// Every input is checked before any predictor changes.
    pub fn predict(
        &mut self,
        obs: &[f32],
        episode_start: Option<&[bool]>,
        out: &mut [f32],
    ) -> Result<()> {
        let (d, e) = self.check_batch(obs, out, episode_start.map(|s| ("episode_start", s)))?;
        for (k, p) in self.predictors.iter_mut().enumerate() {
            if episode_start.is_some_and(|s| s[k]) {
                p.reset();
            }
            p.predict(&obs[k * d..(k + 1) * d], &mut out[k * e..(k + 1) * e])?;
        }
        Ok(())
    }

    /// A new episode's first observation for each env flagged in `rows`: its predictor starts
    /// afresh on it. The other envs' predictors are untouched and their rows of `out` are
    /// their observations as given, then their features as last predicted. (A vector env that
    /// resets an env inside its step returns the last observation of the old episode and the
    /// first of the new one in one step: the first goes through [`Self::predict`], the second
    /// through this.) Every input is checked before any predictor changes.
    pub fn restart(&mut self, obs: &[f32], rows: &[bool], out: &mut [f32]) -> Result<()> {
        let (d, e) = self.check_batch(obs, out, Some(("rows", rows)))?;
        for (k, p) in self.predictors.iter_mut().enumerate() {
            let (row, into) = (&obs[k * d..(k + 1) * d], &mut out[k * e..(k + 1) * e]);
            if rows[k] {
                p.reset();
                p.predict(row, into)?;
            } else {
                p.unchanged(row, into);
            }
        }
        Ok(())
    }

    /// Records the actions applied to the last observations, shape (N, 3).
    pub fn record(&mut self, actions: &[f32]) -> Result<()> {
        let n = self.predictors.len();
        check_len(
            "actions",
            actions.len(),
            n * ACT_DIM,
            &format!("shape ({n}, {ACT_DIM})"),
        )?;
        if let Some(i) = actions.iter().position(|a| !a.is_finite()) {
            return Err(Error::invalid(
                &format!("actions[{}, {}]", i / ACT_DIM, i % ACT_DIM),
                actions[i],
                "finite numbers",
            ));
        }
        for (p, a) in self
            .predictors
            .iter_mut()
            .zip(actions.chunks_exact(ACT_DIM))
        {
            p.record(a)?;
        }
        Ok(())
    }

    pub fn reset(&mut self) {
        self.predictors
            .iter_mut()
            .for_each(ObservationPredictor::reset);
    }
}
