//! The end of an episode: termination and truncation, and the episode's metrics (available
//! at any step).

use super::metrics::{EpisodeMetrics, SectionMetrics};
use super::observation::Obs;
use super::outcome::Outcome;
use super::{weld, Env, StepResult};

impl Env {
    /// Ends the episode on a terminal outcome or the time limit.
    pub(super) fn finish(&mut self, outcome: Outcome, obs: Obs, reward: f64) -> StepResult {
        let terminated = outcome != Outcome::Running;
        let truncated = !terminated && self.at_step_limit();
        let outcome = if truncated {
            Outcome::TimeLimit
        } else {
            outcome
        };
        let metrics = if terminated || truncated {
            self.done = true;
            self.needs_reset = true;
            self.outcome = outcome;
            Some(self.episode_metrics())
        } else {
            None
        };
        StepResult {
            obs,
            reward,
            terminated,
            truncated,
            info: self.info(),
            metrics,
        }
    }

    /// Metrics of the current (or just finished) episode, available at any step.
    pub fn episode_metrics(&self) -> EpisodeMetrics {
        let mut m = self
            .acc
            .metrics(self.outcome, self.steps, self.config.control_dt);
        let (straight, apex) = self.sections.straight_rms_and_apex_max();
        m.closure_gap_mm = if m.completed {
            0.0
        } else {
            (self.path_length - self.front).max(0.0) * 1e3
        };
        m.straight_seam_rms_mm = straight * 1e3;
        m.apex_seam_max_mm = apex * 1e3;
        let e = &self.episode;
        m.apex_over_bound =
            m.vertex_seam_max_mm * 1e-3 / weld::apex_bound(&e.nominal, e.tau_slider_max, e.v_ref);
        m.v_ref_mm_s = e.v_ref * 1e3;
        m.acceptable_weld = m.acceptable_at(e.v_ref);
        m.corners_done = self.layout.corners_behind(self.front);
        m
    }

    /// Metrics of every section of the seam (straight runs and corners, in welding order).
    pub fn section_metrics(&self) -> Vec<SectionMetrics> {
        self.sections
            .metrics(self.layout.corners.len(), self.config.sample_dt())
    }
}
