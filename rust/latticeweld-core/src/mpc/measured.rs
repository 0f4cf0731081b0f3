//! The measured variant's step: the job read from the observation, the wheel speeds filtered
//! against the model, the EKF pose estimate, and the state predicted past the measurement
//! delay, then the plan. The filter and the prediction pass the commanded inputs through
//! the configured actuator lag, as the robot's actuators do.

use std::sync::Arc;

use super::estimator::{Estimator, Reading};
use super::model::{self, SAMPLES_PER_BLOCK};
use super::{Applied, MpcPolicy, MpcVariant, Situation, RATE_FILTER_GAIN};
use crate::env::observation::measured_from_obs;
use crate::env::ACT_DIM;
use crate::error::{Error, Result};
use model::A_DIM;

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
        let block = self.current_block();
        self.applied.push_back(Applied {
            block,
            held: self.held,
        });
        let (lag, dt) = (self.actuator_lag(), self.config.control_dt);
        self.held = std::array::from_fn(|i| lagged(self.held[i], block[i], dt, lag).0);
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
        let (dt, lag) = (self.config.control_dt, self.actuator_lag());
        // The speed change over the step, at its end and as its mean over the step.
        let change: [(f64, f64); 2] = match self.applied.len().checked_sub(delay + 1) {
            Some(k) => {
                let a = self.applied[k];
                std::array::from_fn(|i| {
                    speed_change(a.held[i] * u_max, a.block[i] * u_max, dt, lag)
                })
            }
            None => [(0.0, 0.0); 2],
        };
        // Counting encoders report the mean speed over the last period (count differences),
        // not its end: the reading is compared with the predicted mean over the period.
        let counting = self.config.encoder_counts > 0.0
            || self.config.draws.iter().any(|d| d.0 == "encoder_counts");
        let eta = match self.rates {
            Some(r) => std::array::from_fn(|i| {
                let predicted = r[i] + change[i].0;
                let seen = if counting {
                    r[i] + change[i].1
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

    /// The actuators' time constant the model assumes: the configured `actuator_lag`, or the
    /// middle of its per-episode range.
    fn actuator_lag(&self) -> f64 {
        match self.config.draws.iter().find(|d| d.0 == "actuator_lag") {
            Some((_, r)) => 0.5 * (r.low + r.high),
            None => self.config.actuator_lag,
        }
    }

    /// The measurement shows the state `delay` control steps ago: the state predicted to
    /// now with the inputs the actuators held since, on the nominal model, and its wheel
    /// speeds.
    fn predicted_past_delay(
        &self,
        mut z: [f64; model::Z_DIM],
        delay: usize,
    ) -> ([f64; model::Z_DIM], [f64; 2]) {
        let h = self.config.control_dt / SAMPLES_PER_BLOCK as f64;
        let lag = self.actuator_lag();
        for a in self
            .applied
            .iter()
            .skip(self.applied.len().saturating_sub(delay))
        {
            let mut held = a.held;
            for _ in 0..SAMPLES_PER_BLOCK {
                let over: [(f64, f64); A_DIM] =
                    std::array::from_fn(|i| lagged(held[i], a.block[i], h, lag));
                z = model::advance(&self.model, &z, &over.map(|o| o.1), h);
                held = over.map(|o| o.0);
            }
        }
        // Wheel speeds from the predicted yaw rate and forward speed (eq 14 inverted).
        let (w, v) = (z[model::zi::OMEGA], z[model::zi::V]);
        let (r_w, k) = (self.config.nominal.r_w, self.model.c);
        (z, [v / r_w + w / (2.0 * k), v / r_w - w / (2.0 * k)])
    }
}

/// A first-order actuator (time constant `lag`; 0 follows at once) holding `held`, commanded
/// `command` for `t`: what it holds at the end, and its mean over `t`.
fn lagged(held: f64, command: f64, t: f64, lag: f64) -> (f64, f64) {
    if lag <= 0.0 {
        return (command, command);
    }
    let decay = (-t / lag).exp();
    let gap = held - command;
    (
        command + gap * decay,
        command + gap * lag / t * (1.0 - decay),
    )
}

/// The speed change over `t` of an acceleration through [`lagged`]: at the end, and its mean
/// over `t` (what a count difference over `t` sees).
fn speed_change(held: f64, command: f64, t: f64, lag: f64) -> (f64, f64) {
    let gap = held - command;
    if lag <= 0.0 {
        return (command * t, 0.5 * command * t);
    }
    let decay = (-t / lag).exp();
    let end = command * t + gap * lag * (1.0 - decay);
    let mean = 0.5 * command * t + gap * lag * (1.0 - lag / t * (1.0 - decay));
    (end, mean)
}

#[cfg(test)]
mod tests {
    use super::{lagged, speed_change};

    /// Against a fine Euler integration of the lag and of the speed it drives.
    #[test]
    fn the_lag_and_the_speed_change_match_a_fine_integration() {
        let (held, command, t) = (-0.4, 0.9, 0.1);
        for lag in [0.0, 0.002, 0.01, 0.05] {
            let n = 200_000;
            let h = t / n as f64;
            let (mut u, mut v, mut u_sum, mut v_sum) = (held, 0.0, 0.0, 0.0);
            for _ in 0..n {
                if lag > 0.0 {
                    u += (command - u) * (1.0 - (-h / lag).exp());
                } else {
                    u = command;
                }
                u_sum += u * h;
                v += u * h;
                v_sum += v * h;
            }
            let (end, mean) = lagged(held, command, t, lag);
            assert!(
                (end - u).abs() < 1e-4 && (mean - u_sum / t).abs() < 1e-4,
                "lag {lag}"
            );
            let (dv_end, dv_mean) = speed_change(held, command, t, lag);
            assert!(
                (dv_end - v).abs() < 1e-5 && (dv_mean - v_sum / t).abs() < 1e-5,
                "lag {lag}"
            );
        }
    }
}
