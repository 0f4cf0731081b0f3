//! What a real robot adds between the controller and the plant (all off by default, so every
//! default trajectory is unchanged): a measurement delay of whole control periods, a
//! first-order lag of the actuators on the commanded torques, and wheel encoders that count
//! (the wheel speeds become count differences over the control period).

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::observation::Obs;
use crate::plant::{idx, State};
use crate::sensors::SensorReadings;

/// The state these effects keep between control steps.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Realism {
    /// Torques the actuators apply now (the lag's state).
    pub applied: [f64; 3],
    /// Each wheel's count at the last measurement, as an angle (rad), once one was taken.
    pub last_count: Option<[f64; 2]>,
    /// Observations not yet shown, oldest first.
    pub pending: VecDeque<Obs>,
}

impl Realism {
    pub fn reset(&mut self) {
        self.applied = [0.0; 3];
        self.last_count = None;
        self.pending.clear();
    }

    /// The torque the actuators apply over one substep of `dt` under a command held over the
    /// control step: exactly the command without a lag, else the exact first-order response
    /// at the substep's start (zero-order hold within a substep).
    pub fn actuate(&mut self, command: &[f64; 3], lag: f64, dt: f64) -> [f64; 3] {
        if lag <= 0.0 {
            return *command;
        }
        let applied = self.applied;
        let k = 1.0 - (-dt / lag).exp();
        for (a, c) in self.applied.iter_mut().zip(command) {
            *a += k * (c - *a);
        }
        applied
    }

    /// Replaces the wheel-speed readings by count differences over `dt` of encoders with
    /// `counts` per revolution, keeping each reading's noise (so the RNG stream is the same).
    /// `rolling` is the wheel speed the robot was driving at before the episode's start (a
    /// rolling start's, rad/s; 0 from rest), which the first reading counts.
    pub fn count_wheels(
        &mut self,
        r: &mut SensorReadings,
        x: &State,
        counts: f64,
        dt: f64,
        rolling: f64,
    ) {
        if counts <= 0.0 {
            return;
        }
        let step = std::f64::consts::TAU / counts;
        let now = [
            (x[idx::TH_R] / step).floor() * step,
            (x[idx::TH_L] / step).floor() * step,
        ];
        let noise = [r.dtheta_r - x[idx::DTH_R], r.dtheta_l - x[idx::DTH_L]];
        // The episode's first reading: the encoders counted the period before it, driven at
        // `rolling` (from rest: no count, 0, exactly; a rolling start, a cell's handover: its
        // speed, to one count per period). The start spread is the pose at the start itself.
        let last = self.last_count.unwrap_or_else(|| {
            [
                ((x[idx::TH_R] - rolling * dt) / step).floor() * step,
                ((x[idx::TH_L] - rolling * dt) / step).floor() * step,
            ]
        });
        let speed = [(now[0] - last[0]) / dt, (now[1] - last[1]) / dt];
        self.last_count = Some(now);
        r.dtheta_r = speed[0] + noise[0];
        r.dtheta_l = speed[1] + noise[1];
    }

    /// The observation shown now: `obs` itself without a delay, else the one measured `delay`
    /// control periods ago (at the start of an episode, its first).
    pub fn delay(&mut self, obs: Obs, delay: u32) -> Obs {
        if delay == 0 {
            return obs;
        }
        if self.pending.is_empty() {
            self.pending
                .extend(std::iter::repeat_n(obs, delay as usize));
        }
        self.pending.push_back(obs);
        self.pending
            .pop_front()
            .expect("delay > 0 keeps one pending")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::observation::MAX_OBS_DIM;

    #[test]
    fn the_lag_is_exact_first_order_and_absent_at_zero() {
        let mut r = Realism::default();
        assert_eq!(r.actuate(&[1.0, 2.0, 3.0], 0.0, 0.01), [1.0, 2.0, 3.0]);
        let mut applied = [0.0; 3];
        for _ in 0..100 {
            applied = r.actuate(&[1.0, 0.0, 0.0], 0.2, 0.01);
        }
        // After 1 s (less one substep) a 0.2 s lag reaches 1 − e^(−0.99/0.2).
        assert!(
            (applied[0] - (1.0 - (-0.99f64 / 0.2).exp())).abs() < 1e-12,
            "{applied:?}"
        );
    }

    #[test]
    fn a_first_reading_counts_the_speed_the_wheels_already_turn_at() {
        let reading = |x: &[f64; 9], rolling: f64| {
            let mut s = SensorReadings {
                x_s: 0.0,
                rear: 0.0,
                prox: 0.0,
                heading: 0.0,
                dtheta_r: x[idx::DTH_R],
                dtheta_l: x[idx::DTH_L],
                theta_r: 0.0,
                theta_l: 0.0,
                x_ts: 0.0,
                dx_ts: 0.0,
            };
            Realism::default().count_wheels(&mut s, x, 20000.0, 0.1, rolling);
            [s.dtheta_r, s.dtheta_l]
        };
        let mut x = [0.0; 9];
        x[idx::TH_R] = 0.37;
        x[idx::TH_L] = -1.2;
        // From rest a first reading is exactly 0, whatever speed the start spread gave.
        x[idx::DTH_R] = 0.01;
        assert_eq!(reading(&x, 0.0), [0.0, 0.0]);
        x[idx::DTH_R] = 0.3;
        x[idx::DTH_L] = 0.29;
        let count = std::f64::consts::TAU / 20000.0 / 0.1; // one count per period, rad/s
        let got = reading(&x, 0.3);
        assert!(
            (got[0] - 0.3).abs() <= count && (got[1] - 0.3).abs() <= count,
            "{got:?}"
        );
    }

    #[test]
    fn counted_wheel_speeds_are_count_differences() {
        let mut r = Realism::default();
        let mut x = [0.0; 9];
        let mut s = SensorReadings {
            x_s: 0.0,
            rear: 0.0,
            prox: 0.0,
            heading: 0.0,
            dtheta_r: 0.0,
            dtheta_l: 0.0,
            theta_r: 0.0,
            theta_l: 0.0,
            x_ts: 0.0,
            dx_ts: 0.0,
        };
        r.count_wheels(&mut s, &x, 100.0, 0.1, 0.0);
        x[idx::TH_R] = 0.1; // 1.59 counts of 2π/100: one count in 0.1 s
        x[idx::DTH_R] = 1.0;
        s.dtheta_r = 1.0 + 0.5; // a noise of 0.5 rad/s kept
        r.count_wheels(&mut s, &x, 100.0, 0.1, 0.0);
        let one_count = std::f64::consts::TAU / 100.0 / 0.1;
        assert!(
            (s.dtheta_r - (one_count + 0.5)).abs() < 1e-12,
            "{}",
            s.dtheta_r
        );
        assert_eq!(s.dtheta_l, 0.0);
    }

    #[test]
    fn a_delay_shows_the_observation_of_k_periods_ago() {
        let mut r = Realism::default();
        let o = |v: f32| [v; MAX_OBS_DIM];
        assert_eq!(r.delay(o(1.0), 0), o(1.0));
        let shown: Vec<f32> = (0..5).map(|k| r.delay(o(k as f32), 2)[0]).collect();
        assert_eq!(shown, vec![0.0, 0.0, 0.0, 1.0, 2.0]);
        let back: Realism = crate::codec::decode("r", &crate::codec::encode(&r)).unwrap();
        assert_eq!(back, r);
    }
}
