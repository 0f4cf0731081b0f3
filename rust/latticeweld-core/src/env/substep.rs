//! The physics substeps of one control step and the samples taken of them: the seam
//! geometry, progress and bead front, the episode metrics, the reward's sums and the
//! outcome, after every substep or once per control step (the `sampling` option).

use super::outcome::{check_failure, Checks, Outcome};
use super::reward::{seam_penalty, speed_penalty, StepSummary, CORNER_EXCLUSION};
use super::{Env, Sampling};
use crate::geometry::{substep_geometry_at, SubstepGeometry, TipGeometry};
use crate::plant::idx;

/// The failure checks on one sampled state (pure; `check_failure` orders them).
fn failure_at(
    p: &crate::params::RobotParams,
    sub: &SubstepGeometry,
    x: &crate::plant::State,
    welding: bool,
    episode: &super::EnvConfig,
    drift: f64,
) -> Outcome {
    let tolerance = episode.turn_point_tolerance;
    check_failure(&Checks {
        wall_gap: sub.p0_wall_gap,
        r_body: p.r_body,
        x_s_raw: sub.x_s_raw,
        l_s: p.l_s,
        x_ts: x[idx::X_TS],
        l_ts: p.l_ts,
        welding,
        seam_error: sub.tip.seam_error,
        seam_lost_bound: episode.seam_lost_bound,
        turn_point: (tolerance > 0.0).then_some((drift, tolerance)),
    })
}

/// Whether a start state would fail before the first step (out of the cell, in wall
/// contact, off the seam, away from the turning point): the outcome the first sample would
/// check, on the state alone, with no metric or sum touched.
pub(super) fn start_outcome(
    plant: &crate::plant::Plant,
    layout: &super::Layout,
    episode: &super::EnvConfig,
    x: &crate::plant::State,
) -> Outcome {
    let p = &plant.params;
    let sub = substep_geometry_at(p, plant.c(), &layout.cell, x, x[idx::PHI].sin_cos());
    let s = layout.progress(sub.tip.tip, 0.0);
    let welding = s >= layout.weld_start && s < layout.path.length();
    failure_at(p, &sub, x, welding, episode, layout.p0_drift(sub.p0, s))
}

impl Env {
    /// The physics substeps of one control step: integrate and accumulate the energy after
    /// every substep; sample the episode metrics and the reward's sums and check the
    /// outcome after every substep, or after the last one under `Sampling::ControlStep`.
    pub(super) fn integrate(&mut self, tau: &[f64; 3], summary: &mut StepSummary) -> Outcome {
        let dt = self.config.physics_dt;
        let substeps = self.config.substeps();
        let every_substep = self.config.sampling == Sampling::Substep;
        let r_p = self.plant.params.r_p;
        // sin φ, cos φ of the current state: the geometry needs them after each substep and
        // the next substep's first RK4 stage starts from the same state.
        let mut sin_cos = self.state[idx::PHI].sin_cos();
        // Energy since the last sample, for the section it is booked to (0 + x is x, so
        // per-substep sampling books each substep's own energy, bit for bit).
        let mut energy_since_sample = 0.0;
        let mut outcome = Outcome::Running;
        let lag = self.episode.actuator_lag;
        for k in 0..substeps {
            let before = self.state;
            // The command itself without an actuator lag (the same array: the same bits).
            let tau = &self.realism.actuate(tau, lag, dt);
            if lag > 0.0 {
                self.last_torque = *tau;
            }
            self.plant.rk4_step_at(&mut self.state, tau, dt, sin_cos);
            let x = &self.state;
            // Not finite, or beyond 1e6 (infinities are beyond it).
            if x.iter().any(|v| v.is_nan() || v.abs() > 1e6) {
                self.state = before; // whose sin φ, cos φ `sin_cos` still holds
                outcome = Outcome::NumericalBlowup;
                break;
            }
            sin_cos = x[idx::PHI].sin_cos();
            let power = (tau[0] * x[idx::DTH_R]).abs()
                + (tau[1] * x[idx::DTH_L]).abs()
                + (tau[2] * x[idx::DX_TS] / r_p).abs();
            self.acc.energy += power * dt;
            energy_since_sample += power * dt;
            if every_substep || k + 1 == substeps {
                outcome = self.sample(sin_cos, energy_since_sample, summary);
                if outcome != Outcome::Running {
                    break;
                }
                energy_since_sample = 0.0;
            }
        }
        // For the step's sensors, info and constraint residual, on the state it ends in.
        self.phi_trig = (self.state[idx::PHI].to_bits(), sin_cos);
        outcome
    }

    /// One sample of the current state: the seam geometry, progress and bead front, the
    /// episode metrics and the reward's sums, then the outcome.
    fn sample(&mut self, sin_cos: (f64, f64), energy: f64, summary: &mut StepSummary) -> Outcome {
        let sample_dt = self.config.sample_dt();
        let len = self.path_length;
        let sub: SubstepGeometry = substep_geometry_at(
            &self.plant.params,
            self.plant.c(),
            &self.layout.cell,
            &self.state,
            sin_cos,
        );
        let geo = sub.tip;
        let s = self.progress_of(geo.tip);
        let section = self.layout.section_at(s);
        let front = self.front.max(s);
        self.acc.tick(sample_dt, section, front);
        self.sections.add_energy(section, energy);
        // Each reward version's sums only: the other's would cost per sample for nothing.
        let version = self.config.task.reward;
        if version.uses_front() {
            summary.substeps += 1;
            summary.front_rate_err_sum += speed_penalty(
                version,
                (front - self.front) / sample_dt,
                self.episode.v_ref,
            );
            summary.front_delta += front - self.front;
        }
        self.front = front;
        let previous = self.progress;
        self.progress = s;
        let welding = s >= self.layout.weld_start && s < len;
        let drift = self.p0_drift(sub.p0);
        let broken = match welding {
            true => self.weld_sample(&geo, (previous, s), section, drift, summary),
            false => None,
        };
        self.acc.p0_drift_max = self.acc.p0_drift_max.max(drift);
        let outcome = failure_at(
            &self.plant.params,
            &sub,
            &self.state,
            welding,
            &self.episode,
            drift,
        );
        if outcome != Outcome::Running {
            return outcome;
        }
        if let Some(fault) = broken {
            return fault;
        }
        if s >= len - 1e-6 {
            return Outcome::Success;
        }
        Outcome::Running
    }

    /// One welding sample at arc length `arc.1` (the last sample's at `arc.0`): the metrics'
    /// and the reward's sums, the bead, and under v3 the tolerance check.
    fn weld_sample(
        &mut self,
        geo: &TipGeometry,
        arc: (f64, f64),
        section: usize,
        drift: f64,
        summary: &mut StepSummary,
    ) -> Option<Outcome> {
        let version = self.config.task.reward;
        let e = geo.seam_error;
        // The seam turns by 90° at an inside corner, where the tangential speed is not
        // defined: weld-speed errors are not scored within CORNER_EXCLUSION of it.
        let ev = if self.layout.path.near_vertex(geo.tip, CORNER_EXCLUSION) {
            0.0
        } else {
            geo.weld_speed - self.episode.v_ref
        };
        self.acc.add_weld_sample(e, ev);
        self.acc.add_settled(e, ev, self.front);
        let broken = match version {
            super::reward::RewardVersion::V3 => super::weld::tolerance_broken(
                e,
                ev,
                self.acc.settled(self.front),
                self.episode.v_ref,
                &super::weld::DEFAULT_TOLERANCE,
            ),
            _ => None,
        };
        // Near a vertex along the seam, or jumping across it (a tip that cuts the corner
        // by more than the radius projects onto one wall, then onto the other).
        if self
            .layout
            .near_vertex_arc(arc.1, super::weld::VERTEX_RADIUS)
            || self.layout.crosses_vertex(arc.0, arc.1)
        {
            self.acc.vertex_max = self.acc.vertex_max.max(e.abs());
        }
        self.sections.add(section, e, ev, drift);
        if version.uses_front() {
            summary.seam_log_sum += seam_penalty(version, e, self.episode.seam_lost_bound);
        } else {
            summary.seam_sq_sum += e * e;
            summary.speed_sq_sum += ev * ev;
        }
        summary.weld_samples += 1;
        if self.keep_bead {
            self.bead.push([geo.tip[0], geo.tip[1], e]);
        }
        broken
    }
}
