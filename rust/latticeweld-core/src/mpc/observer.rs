//! The robot's observer, from its own measurements and commands: the wheel speeds filtered
//! against the nominal model, the EKF pose estimate ([`super::estimator`]), and the state
//! predicted past the measurement delay. The filter and the prediction pass the commanded
//! inputs through the configured actuator lag, as the robot's actuators do. The measured
//! MPC plans from it; [`super::predictor`] turns it into a predicted observation for a
//! learned policy.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::estimator::{Estimator, Reading};
use super::model::{self, ModelConstants, A_DIM, SAMPLES_PER_BLOCK, Z};
use crate::env::observation::measured_from_obs;
use crate::env::{EnvConfig, Layout, ACT_DIM};
use crate::error::{check_len, Error, Result};
use crate::plant::Plant;
use crate::sensors::Measured;

/// One control step's input: the block commanded and what the actuators held at its start.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct Applied {
    block: [f64; A_DIM],
    held: [f64; A_DIM],
}

/// What the observer makes of one observation.
#[derive(Clone, Debug)]
pub struct Observed {
    /// The measurement, its wheel speeds replaced by the filtered ones.
    pub measured: Measured,
    /// The state when the observation was measured (`delay` control steps ago).
    pub z_measured: Z,
    /// The state predicted to now, and its wheel speeds [θ̇_r, θ̇_l].
    pub z: Z,
    pub eta: [f64; 2],
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Observer {
    /// The wheel-speed filter's gain per control step: predicted from the commanded wheel
    /// accelerations (exact on the nominal plant under (25)), corrected towards the encoders.
    rate_gain: f64,
    estimator: Option<Estimator>,
    /// The filtered wheel speeds [θ̇_r, θ̇_l].
    rates: Option<[f64; 2]>,
    /// The input blocks applied at the last control steps, newest last.
    applied: VecDeque<Applied>,
    /// What the actuators hold at the start of the next control step (normalised inputs),
    /// behind the commanded blocks by the configured actuator lag.
    held: [f64; A_DIM],
}

impl Observer {
    pub fn new(rate_gain: f64) -> Self {
        Self {
            rate_gain,
            estimator: None,
            rates: None,
            applied: VecDeque::new(),
            held: [0.0; A_DIM],
        }
    }

    pub fn reset(&mut self) {
        self.estimator = None;
        self.rates = None;
        self.applied.clear();
        self.held = [0.0; A_DIM];
    }

    /// Whether an episode's first observation has been seen.
    pub fn started(&self) -> bool {
        self.estimator.is_some()
    }

    /// One observation: filter, estimate, predict past the delay.
    pub fn observe(
        &mut self,
        c: &EnvConfig,
        nominal: &Plant,
        k: &ModelConstants,
        layout: &Layout,
        obs: &[f32],
    ) -> Observed {
        let mut m = measured_from_obs(c, obs);
        let delay = c.measurement_delay as usize;
        let eta = self.filtered_rates(c, k, [m.dtheta_r, m.dtheta_l]);
        (m.dtheta_r, m.dtheta_l) = (eta[0], eta[1]);
        let first = layout.first_seam_heading;
        let est = self.estimator.get_or_insert_with(|| {
            let prior = layout.turning_point.unwrap_or([0.0, 0.0]);
            Estimator::new(prior, m.heading + first)
        });
        est.step(
            &c.nominal,
            &layout.cell,
            &Reading {
                m: &m,
                first_seam_heading: first,
            },
            c.control_dt,
        );
        let z_measured = [
            est.mean[0],
            est.mean[1],
            est.mean[2],
            nominal.yaw_rate(eta),
            nominal.forward_speed(eta),
            m.x_ts,
            m.dx_ts,
        ];
        let (z, eta) = match delay {
            0 => (z_measured, eta),
            _ => self.predicted_past_delay(c, k, z_measured, delay),
        };
        Observed {
            measured: m,
            z_measured,
            z,
            eta,
        }
    }

    /// The normalised input block of a computed-torque action as the env applies it (each
    /// component clipped to [−1, 1]); a wrong length or a non-finite value is refused.
    pub fn block_of_action(
        c: &EnvConfig,
        k: &ModelConstants,
        action: &[f32],
    ) -> Result<[f64; A_DIM]> {
        check_len(
            "action",
            action.len(),
            ACT_DIM,
            &format!("{ACT_DIM} values"),
        )?;
        if let Some(i) = action.iter().position(|a| !a.is_finite()) {
            return Err(Error::invalid(
                &format!("action[{i}]"),
                action[i],
                "finite numbers",
            ));
        }
        let a: [f64; ACT_DIM] = std::array::from_fn(|i| (action[i] as f64).clamp(-1.0, 1.0));
        let wheel = c.u_p_max / k.wheel_accel_max;
        let slider = c.tau_slider_max / k.tau_slider_max;
        Ok([a[0] * wheel, a[1] * wheel, a[2] * slider])
    }

    /// Records the normalised input block commanded at this control step.
    pub fn record(&mut self, c: &EnvConfig, block: [f64; A_DIM]) {
        self.applied.push_back(Applied {
            block,
            held: self.held,
        });
        let (lag, dt) = (actuator_lag(c), c.control_dt);
        self.held = std::array::from_fn(|i| lagged(self.held[i], block[i], dt, lag).0);
        if self.applied.len() > c.measurement_delay as usize + 1 {
            self.applied.pop_front();
        }
    }

    /// Replaces the block recorded at this control step by the one actually applied (when
    /// another controller acted on the observation): the actuator state is rewound first.
    pub fn replace_last(&mut self, c: &EnvConfig, block: [f64; A_DIM]) {
        if let Some(last) = self.applied.pop_back() {
            self.held = last.held;
        }
        self.record(c, block);
    }

    /// Wheel speeds filtered against the model: the last estimate advanced by the input that
    /// changed them between the last two measurements (applied `delay + 1` control steps
    /// ago), corrected towards `measured`.
    fn filtered_rates(
        &mut self,
        c: &EnvConfig,
        k: &ModelConstants,
        measured: [f64; 2],
    ) -> [f64; 2] {
        let u_max = k.wheel_accel_max;
        let (dt, lag) = (c.control_dt, actuator_lag(c));
        let delay = c.measurement_delay as usize;
        // The speed change over the step, at its end and as its mean over the step.
        let change: [(f64, f64); 2] = match self.applied.len().checked_sub(delay + 1) {
            Some(i) => {
                let a = self.applied[i];
                std::array::from_fn(|w| {
                    speed_change(a.held[w] * u_max, a.block[w] * u_max, dt, lag)
                })
            }
            None => [(0.0, 0.0); 2],
        };
        // Counting encoders report the mean speed over the last period (count differences),
        // not its end: the reading is compared with the predicted mean over the period.
        let counting = c.encoder_counts > 0.0 || c.draws.iter().any(|d| d.0 == "encoder_counts");
        let gain = self.rate_gain;
        let eta = match self.rates {
            Some(r) => std::array::from_fn(|w| {
                let predicted = r[w] + change[w].0;
                let seen = if counting {
                    r[w] + change[w].1
                } else {
                    predicted
                };
                predicted + gain * (measured[w] - seen)
            }),
            None => measured,
        };
        self.rates = Some(eta);
        eta
    }

    /// The measurement shows the state `delay` control steps ago: the state predicted to
    /// now with the inputs the actuators held since, on the nominal model, and its wheel
    /// speeds.
    fn predicted_past_delay(
        &self,
        c: &EnvConfig,
        k: &ModelConstants,
        mut z: Z,
        delay: usize,
    ) -> (Z, [f64; 2]) {
        let h = c.control_dt / SAMPLES_PER_BLOCK as f64;
        let lag = actuator_lag(c);
        for a in self
            .applied
            .iter()
            .skip(self.applied.len().saturating_sub(delay))
        {
            let mut held = a.held;
            for _ in 0..SAMPLES_PER_BLOCK {
                let over: [(f64, f64); A_DIM] =
                    std::array::from_fn(|i| lagged(held[i], a.block[i], h, lag));
                z = model::advance(k, &z, &over.map(|o| o.1), h);
                held = over.map(|o| o.0);
            }
        }
        // Wheel speeds from the predicted yaw rate and forward speed (eq 14 inverted).
        let (w, v) = (z[model::zi::OMEGA], z[model::zi::V]);
        let (r_w, kc) = (c.nominal.r_w, k.c);
        (z, [v / r_w + w / (2.0 * kc), v / r_w - w / (2.0 * kc)])
    }
}

/// The actuators' time constant the model assumes: the configured `actuator_lag`, or the
/// middle of its per-episode range.
fn actuator_lag(c: &EnvConfig) -> f64 {
    match c.draws.iter().find(|d| d.0 == "actuator_lag") {
        Some((_, r)) => 0.5 * (r.low + r.high),
        None => c.actuator_lag,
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
