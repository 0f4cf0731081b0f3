//! The measured variant's step: the job read from the observation, the wheel speeds filtered
//! against the model, the EKF pose estimate, and the state predicted past the measurement
//! delay, then the plan.

use std::sync::Arc;

use super::estimator::{Estimator, Reading};
use super::model::{self, SAMPLES_PER_BLOCK};
use super::{MpcPolicy, MpcVariant, Situation, RATE_FILTER_GAIN};
use crate::env::observation::measured_from_obs;
use crate::env::ACT_DIM;
use crate::error::{Error, Result};

impl MpcPolicy {
    /// At an episode's first observation: where the task observes the job's turning offset
    /// (CornerTurn-v3), the map and the fallback follow it, as they follow v_ref's channel.
    pub(super) fn adopt_observed_job(&mut self, obs: &[f32]) {
        use crate::env::observation::{ch, CHANNELS};
        if obs.len() <= ch::TURN_OFFSET || !self.config.task.kind.has_turning_point() {
            return;
        }
        let x0 = obs[ch::TURN_OFFSET] as f64 * (CHANNELS[ch::TURN_OFFSET].scale)(&self.config);
        if (x0 - self.config.turn_offset).abs() > 1e-6 {
            self.config.turn_offset = x0;
            self.layout = Arc::new((self.config.task.layout)(&self.config));
            self.tuned.controller.gains.x0 = x0;
        }
    }

    /// The action for an observation (the measured variant).
    pub fn act(&mut self, obs: &[f32]) -> Result<[f32; ACT_DIM]> {
        if self.variant != MpcVariant::Measured {
            return Err(Error::InvalidState(
                "mpc_oracle acts on the env's true state: use act_true(env)".into(),
            ));
        }
        if self.estimator.is_none() {
            self.adopt_observed_job(obs);
        }
        let tuned = self.tuned.act(obs);
        let mut m = measured_from_obs(&self.config, obs);
        let delay = self.config.measurement_delay as usize;
        let eta = self.filtered_rates([m.dtheta_r, m.dtheta_l], delay);
        let c = &self.config;
        (m.dtheta_r, m.dtheta_l) = (eta[0], eta[1]);
        let first = self.layout.first_seam_heading;
        let est = self.estimator.get_or_insert_with(|| {
            let prior = self.layout.turning_point.unwrap_or([0.0, 0.0]);
            Estimator::new(prior, m.heading + first)
        });
        est.step(
            &c.nominal,
            &self.layout.cell,
            &Reading {
                m: &m,
                first_seam_heading: first,
            },
            c.control_dt,
        );
        let z = [
            est.mean[0],
            est.mean[1],
            est.mean[2],
            self.nominal.yaw_rate(eta),
            self.nominal.forward_speed(eta),
            m.x_ts,
            m.dx_ts,
        ];
        // Where the robot starts is its turning point (it is placed there).
        let tp = *self.turning_point.get_or_insert([z[0], z[1]]);
        let (z, eta) = match delay {
            0 => (z, eta),
            _ => self.predicted_past_delay(z, delay),
        };
        let layout = Arc::clone(&self.layout);
        let action = self.decide(
            &Situation {
                z,
                eta,
                layout: &layout,
                v_ref: m.v_ref,
                turning_point: Some(tp),
            },
            tuned,
        );
        self.applied.push_back(self.current_block());
        if self.applied.len() > delay + 1 {
            self.applied.pop_front();
        }
        Ok(action)
    }

    /// Wheel speeds filtered against the model: the last estimate advanced by the input that
    /// changed them between the last two measurements (applied `delay + 1` control steps
    /// ago), corrected towards `measured`.
    fn filtered_rates(&mut self, measured: [f64; 2], delay: usize) -> [f64; 2] {
        let u_max = self.model.wheel_accel_max;
        let u_seen = match self.applied.len().checked_sub(delay + 1) {
            Some(k) => [self.applied[k][0] * u_max, self.applied[k][1] * u_max],
            None => [0.0; 2],
        };
        let dt = self.config.control_dt;
        // Counting encoders report the mean speed over the last period (count differences),
        // not its end: the reading is compared with the predicted mean, half a period behind.
        let counting = self.config.encoder_counts > 0.0
            || self.config.draws.iter().any(|d| d.0 == "encoder_counts");
        let eta = match self.rates {
            Some(r) => std::array::from_fn(|i| {
                let predicted = r[i] + u_seen[i] * dt;
                let seen = if counting {
                    r[i] + 0.5 * u_seen[i] * dt
                } else {
                    predicted
                };
                predicted + RATE_FILTER_GAIN * (measured[i] - seen)
            }),
            None => measured,
        };
        self.rates = Some(eta);
        eta
    }

    /// The measurement shows the state `delay` control steps ago: the state predicted to
    /// now with the inputs applied since, on the nominal model, and its wheel speeds.
    fn predicted_past_delay(
        &self,
        mut z: [f64; model::Z_DIM],
        delay: usize,
    ) -> ([f64; model::Z_DIM], [f64; 2]) {
        let h = self.config.control_dt / SAMPLES_PER_BLOCK as f64;
        for a in self
            .applied
            .iter()
            .skip(self.applied.len().saturating_sub(delay))
        {
            for _ in 0..SAMPLES_PER_BLOCK {
                z = model::advance(&self.model, &z, a, h);
            }
        }
        // Wheel speeds from the predicted yaw rate and forward speed (eq 14 inverted).
        let (w, v) = (z[model::zi::OMEGA], z[model::zi::V]);
        let (r_w, k) = (self.config.nominal.r_w, self.model.c);
        (z, [v / r_w + w / (2.0 * k), v / r_w - w / (2.0 * k)])
    }
}
