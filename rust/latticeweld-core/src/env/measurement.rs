//! What the robot measures and what the env reports: the sensors, the supervisor's corner
//! count, odometry, the observation, and the per-step info of true quantities.

use super::metrics::{StepInfo, WeldPhase};
use super::observation::{self, Obs, BASE_OBS_DIM};
use super::Env;
use crate::geometry::substep_geometry_at;
use crate::sensors::{measure, measured_weld_speed, read_sensors_at, Measured};
use crate::supervisor::{Odometry, Transition};

impl Env {
    pub(super) fn measure(&mut self) -> Measured {
        let mut r = read_sensors_at(
            &self.plant.params,
            &self.layout.cell,
            &self.state,
            self.phi_sin_cos(),
            &self.episode.noise,
            &mut self.rng,
        );
        let (counts, dt) = (self.episode.encoder_counts, self.config.control_dt);
        let rolling = super::tasks::rolling_wheel_speed(&self.episode);
        self.realism
            .count_wheels(&mut r, &self.state, counts, dt, rolling);
        let mut m = measure(
            &self.config.nominal,
            &r,
            self.layout.first_seam_heading,
            self.episode.v_ref,
        );
        if self.config.task.kind.is_cell() {
            // The weld speed along the current seam or the next, as the robot's corner count
            // says, not by the heading alone (which cannot tell the seams of a cell apart).
            let heading = self.supervisor.seam_heading(m.heading);
            m.weld_speed = measured_weld_speed(&self.config.nominal, heading, &r);
        }
        m
    }

    pub(super) fn observe(&mut self) -> Obs {
        let m = self.measure();
        if self.config.task.kind.is_cell() {
            self.count_corners(&m);
        }
        let obs = observation::observation(&self.episode, &m, &self.odometry, &self.supervisor);
        self.realism.delay(obs, self.episode.measurement_delay)
    }

    /// The robot's supervisor on one measurement; its proximity trigger restarts the
    /// odometry and clock, so a corner skill sees what CornerTurn-v1 shows it. True on a trigger.
    pub(super) fn count_corners(&mut self, m: &Measured) -> bool {
        let trigger = self.episode.turn_offset - self.config.nominal.a;
        let started = self.supervisor.update(m.prox, m.heading, trigger) == Transition::TurnStarted;
        if started {
            self.odometry = Odometry::default();
        }
        started
    }

    /// Progress of the tip along the seam: near the current progress on a closed seam.
    pub(super) fn progress_of(&self, tip: crate::geometry::Vec2) -> f64 {
        self.layout.progress(tip, self.progress)
    }

    /// Distance of P0 from where it must be, at the current progress.
    pub(super) fn p0_drift(&self, p0: crate::geometry::Vec2) -> f64 {
        self.layout.p0_drift(p0, self.progress)
    }

    pub(super) fn info(&self) -> StepInfo {
        let sub = substep_geometry_at(
            &self.plant.params,
            self.plant.c(),
            &self.layout.cell,
            &self.state,
            self.phi_sin_cos(),
        );
        let len = self.path_length;
        let phase = if self.progress < self.layout.weld_start {
            WeldPhase::Approach
        } else if self.progress >= len - 1e-9 {
            WeldPhase::Done
        } else if self.config.task.kind.is_corner() && self.progress >= len / 2.0 {
            WeldPhase::SecondSeam
        } else {
            WeldPhase::FirstSeam
        };
        StepInfo {
            seam_error_mm: sub.tip.seam_error * 1e3,
            weld_speed_mm_s: sub.tip.weld_speed * 1e3,
            tip: sub.tip.tip,
            phase,
            progress: self.progress,
            p0_drift_mm: self.p0_drift(sub.p0) * 1e3,
            torque: self.last_torque,
            applied_action: self.last_action,
        }
    }

    /// Odometry advances with the measurement that ends the step, then the observation.
    pub(super) fn observe_after_step(&mut self) -> Obs {
        let m = self.measure();
        let (r_w, dt) = (self.config.nominal.r_w, self.config.control_dt);
        if self.config.task.kind.is_cell() {
            if !self.count_corners(&m) {
                // In the frame of the seam the last turn started from, as in CornerTurn-v1.
                let heading = self.supervisor.frame_heading(m.heading);
                self.odometry.advance(r_w, &Measured { heading, ..m }, dt);
            }
        } else if self.config.obs_dim() > BASE_OBS_DIM {
            self.odometry.advance(r_w, &m, dt);
        }
        let obs = observation::observation(&self.episode, &m, &self.odometry, &self.supervisor);
        let obs = self.realism.delay(obs, self.episode.measurement_delay);
        self.last_obs = obs;
        obs
    }
}
