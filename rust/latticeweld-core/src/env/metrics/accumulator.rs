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
    /// The bead front where the current weld-speed window began, m (behind the start for a
    /// rolling start).
    pub window_front: f64,
    /// The bead front at the episode's start, where the seam's window began, m.
    pub start_front: f64,
    /// The most seam a start-up window excuses: v_ref × `weld::STARTUP_WINDOW_S`, m.
    pub window_length: f64,
    /// The section of the last sample.
    pub last_section: u64,
    /// Largest |seam error| within `weld::VERTEX_RADIUS` of arc of a corner's vertex.
    pub vertex_max: f64,
    /// Largest |seam error| once `weld::STARTUP_WINDOW_S` from the episode's start has passed.
    pub seam_max_settled: f64,
}

impl Accumulator {
    /// An episode's sums at its start, with the bead front at `front` (m): the start-up
    /// windows excuse at most `weld::STARTUP_WINDOW_S` and v_ref × that much seam, and a
    /// rolling start at `start_speed` × v_ref has (1 − start_speed) of both left for its
    /// weld speed.
    pub fn new(v_ref: f64, start_speed: f64, front: f64) -> Self {
        let rolled = start_speed.clamp(0.0, 1.0);
        let window_length = v_ref * crate::env::weld::STARTUP_WINDOW_S;
        Self {
            window_start: -rolled * crate::env::weld::STARTUP_WINDOW_S,
            window_front: front - rolled * window_length,
            start_front: front,
            window_length,
            ..Self::default()
        }
    }

    /// One welding sample: seam error and scored weld-speed error, m and m/s.
    pub fn add_weld_sample(&mut self, seam_error: f64, speed_error: f64) {
        self.seam_sq += seam_error * seam_error;
        self.seam_max = self.seam_max.max(seam_error.abs());
        self.speed_sq += speed_error * speed_error;
        self.speed_max = self.speed_max.max(speed_error.abs());
        self.samples += 1;
    }

    /// Advances the clock by one sample of `dt` in `section`, the bead front now at `front`
    /// (m); a corner handover (a corner's zone left for a straight run) starts a new
    /// start-up window there.
    pub fn tick(&mut self, dt: f64, section: usize, front: f64) {
        self.time += dt;
        if section % 2 == 0 && self.last_section % 2 == 1 {
            self.window_start = self.time;
            self.window_front = front;
        }
        self.last_section = section as u64;
    }

    /// A welding sample's seam and scored weld-speed errors, held to the tolerances once
    /// the start-up window is over: the seam from the episode's start (where the arc is
    /// struck), the speed also from each corner handover.
    pub fn add_settled(&mut self, seam_error: f64, speed_error: f64, front: f64) {
        let (seam, speed) = self.settled(front);
        if seam {
            self.seam_max_settled = self.seam_max_settled.max(seam_error.abs());
        }
        if speed {
            self.speed_max_settled = self.speed_max_settled.max(speed_error.abs());
        }
    }

    /// Whether the seam, and the weld speed, are held to their tolerances now: after the
    /// start-up window from the start, and for the speed also from the last corner handover.
    /// A window ends after `weld::STARTUP_WINDOW_S` or once the bead front (`front`, m) has
    /// advanced v_ref × that since it began, whichever is first: it excuses a start, never a
    /// fast weld.
    pub fn settled(&self, front: f64) -> (bool, bool) {
        let window = crate::env::weld::STARTUP_WINDOW_S;
        let length = self.window_length;
        (
            self.time >= window || front - self.start_front >= length,
            self.time >= self.window_start + window || front - self.window_front >= length,
        )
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
        let mut acc = Accumulator::new(0.0075, 0.0, 0.0);
        acc.tick(window - 0.5, 1, 0.03);
        acc.add_settled(0.005, 0.004, 0.03);
        assert_eq!(acc.speed_max_settled, 0.0, "inside the start-up window");
        assert_eq!(acc.seam_max_settled, 0.0, "the arc is being struck");
        acc.tick(1.0, 1, 0.035);
        acc.add_settled(-0.001, -0.002, 0.035);
        assert_eq!(
            (acc.seam_max_settled, acc.speed_max_settled),
            (0.001, 0.002)
        );
        // The tip leaves corner 1's zone (section 1) for the straight run after it.
        acc.tick(0.01, 2, 0.036);
        acc.add_settled(0.002, 0.009, 0.036);
        assert_eq!(
            acc.speed_max_settled, 0.002,
            "a handover opens a new speed window"
        );
        assert_eq!(
            acc.seam_max_settled, 0.002,
            "but not for the seam: the bead goes on"
        );
        acc.tick(window, 2, 0.06);
        acc.add_settled(0.0, 0.003, 0.06);
        assert_eq!(acc.speed_max_settled, 0.003);
        assert_eq!(
            crate::codec::decode::<Accumulator>("acc", &crate::codec::encode(&acc)).unwrap(),
            acc
        );
    }

    #[test]
    fn a_window_ends_early_once_the_bead_has_covered_what_v_ref_welds_in_it() {
        // 37.5 mm at 7.5 mm/s: a tip racing along the seam is held to the band after that
        // much seam, not after 5 s (a whole corner could be welded inside the window).
        let mut acc = Accumulator::new(0.0075, 0.0, 0.01);
        acc.tick(1.0, 0, 0.01 + 0.0374);
        assert_eq!(acc.settled(0.01 + 0.0374), (false, false));
        acc.tick(0.01, 0, 0.01 + 0.0375);
        assert_eq!(acc.settled(0.01 + 0.0375), (true, true));
        // A handover restarts the speed's window, by time and by length.
        acc.tick(0.01, 1, 0.05);
        acc.tick(0.01, 2, 0.06);
        assert_eq!(acc.settled(0.06), (true, false));
        acc.tick(0.01, 2, 0.06 + 0.0375);
        assert_eq!(acc.settled(0.06 + 0.0375), (true, true));
        // A rolling start at v_ref has no speed window left, and the seam's full window.
        let rolling = Accumulator::new(0.0075, 1.0, 0.02);
        assert_eq!(rolling.settled(0.02), (false, true));
        let half = Accumulator::new(0.0075, 0.5, 0.02);
        assert_eq!(half.window_front, 0.02 - 0.01875);
    }
}
