//! The running sums of one episode, filled per physics substep, and the episode metrics
//! they give.

use serde::{Deserialize, Serialize};

use super::EpisodeMetrics;
use crate::env::outcome::Outcome;

/// Running sums of one episode, filled per physics substep.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Accumulator {
    pub seam_sq: f64,
    pub seam_max: f64,
    pub speed_sq: f64,
    pub speed_max: f64,
    pub samples: u64,
    pub energy: f64,
    pub violation: f64,
    pub ret: f64,
    pub p0_drift_max: f64,
    /// Largest |weld-speed error| once the start-up window has passed.
    pub speed_max_settled: f64,
    /// Time of the samples so far, s.
    pub time: f64,
    /// When the current start-up window began (the start or the last corner handover), s;
    /// before 0 for a rolling start (CornerTurn's `start_speed`).
    pub window_start: f64,
    /// The section of the last sample.
    pub last_section: u64,
    /// Largest |seam error| within `weld::VERTEX_RADIUS` of arc of a corner's vertex.
    pub vertex_max: f64,
    /// Largest |seam error| once `weld::STARTUP_WINDOW_S` from the episode's start has passed.
    pub seam_max_settled: f64,
}

impl Accumulator {
    /// One welding sample: seam error and scored weld-speed error, m and m/s.
    pub fn add_weld_sample(&mut self, seam_error: f64, speed_error: f64) {
        self.seam_sq += seam_error * seam_error;
        self.seam_max = self.seam_max.max(seam_error.abs());
        self.speed_sq += speed_error * speed_error;
        self.speed_max = self.speed_max.max(speed_error.abs());
        self.samples += 1;
    }

    /// Advances the clock by one sample of `dt` in `section`; a corner handover (a corner's
    /// zone left for a straight run) starts a new start-up window.
    pub fn tick(&mut self, dt: f64, section: usize) {
        self.time += dt;
        if section % 2 == 0 && self.last_section % 2 == 1 {
            self.window_start = self.time;
        }
        self.last_section = section as u64;
    }

    /// A welding sample's seam and scored weld-speed errors, held to the tolerances once
    /// the start-up window is over: the seam from the episode's start (where the arc is
    /// struck), the speed also from each corner handover.
    pub fn add_settled(&mut self, seam_error: f64, speed_error: f64) {
        let (seam, speed) = self.settled();
        if seam {
            self.seam_max_settled = self.seam_max_settled.max(seam_error.abs());
        }
        if speed {
            self.speed_max_settled = self.speed_max_settled.max(speed_error.abs());
        }
    }

    /// Whether the seam, and the weld speed, are held to their tolerances now: after the
    /// start-up window from the start, and for the speed also from the last corner handover.
    pub fn settled(&self) -> (bool, bool) {
        let window = crate::env::weld::STARTUP_WINDOW_S;
        (self.time >= window, self.time >= self.window_start + window)
    }

    pub fn metrics(&self, outcome: Outcome, steps: u32, control_dt: f64) -> EpisodeMetrics {
        let n = self.samples.max(1) as f64;
        EpisodeMetrics {
            completed: outcome == Outcome::Success,
            acceptable_weld: false,
            seam_rms_mm: (self.seam_sq / n).sqrt() * 1e3,
            seam_max_mm: self.seam_max * 1e3,
            seam_max_settled_mm: self.seam_max_settled * 1e3,
            speed_rmse_mm_s: (self.speed_sq / n).sqrt() * 1e3,
            speed_max_err_mm_s: self.speed_max * 1e3,
            speed_max_err_settled_mm_s: self.speed_max_settled * 1e3,
            duration_s: steps as f64 * control_dt,
            energy_j: self.energy,
            constraint_violation: self.violation,
            p0_drift_max_mm: self.p0_drift_max * 1e3,
            closure_gap_mm: 0.0,
            straight_seam_rms_mm: 0.0,
            apex_seam_max_mm: 0.0,
            vertex_seam_max_mm: self.vertex_max * 1e3,
            apex_over_bound: 0.0,
            v_ref_mm_s: 0.0,
            corners_done: 0,
            outcome,
            episode_return: self.ret,
            steps,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_settled_errors_wait_for_the_window_after_the_start_and_each_handover() {
        let window = crate::env::weld::STARTUP_WINDOW_S;
        let mut acc = Accumulator::default();
        acc.tick(window - 0.5, 1);
        acc.add_settled(0.005, 0.004);
        assert_eq!(acc.speed_max_settled, 0.0, "inside the start-up window");
        assert_eq!(acc.seam_max_settled, 0.0, "the arc is being struck");
        acc.tick(1.0, 1);
        acc.add_settled(-0.001, -0.002);
        assert_eq!(
            (acc.seam_max_settled, acc.speed_max_settled),
            (0.001, 0.002)
        );
        // The tip leaves corner 1's zone (section 1) for the straight run after it.
        acc.tick(0.01, 2);
        acc.add_settled(0.002, 0.009);
        assert_eq!(
            acc.speed_max_settled, 0.002,
            "a handover opens a new speed window"
        );
        assert_eq!(
            acc.seam_max_settled, 0.002,
            "but not for the seam: the bead goes on"
        );
        acc.tick(window, 2);
        acc.add_settled(0.0, 0.003);
        assert_eq!(acc.speed_max_settled, 0.003);
        assert_eq!(
            crate::codec::decode::<Accumulator>("acc", &crate::codec::encode(&acc)).unwrap(),
            acc
        );
    }
}
