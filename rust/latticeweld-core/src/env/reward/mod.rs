//! The reward as a pure function of what one control step did, one function per version
//! (v0-v3; each task version names its reward, docs/envs.md "Rewards" compares them). The
//! properties each version promises are unit tests (`tests.rs`) on this function alone.

use super::outcome::Outcome;

/// Reward weights (documented in docs/envs.md and the env docstrings).
pub const W_PROGRESS: f64 = 1.0;
pub const W_SPEED: f64 = 0.5;
pub const W_SEAM: f64 = 0.5;
/// v0 only: v1 has no effort term (it could make a slow weld score below standing still).
pub const W_EFFORT_V0: f64 = 0.05;
pub const FAILURE_PENALTY: f64 = 50.0;
/// v1: what a success earns for every step left of the time limit. Large enough that
/// finishing at the reference speed beats welding slowly until the limit, small enough
/// that welding faster than the reference does not pay (both are tests below).
pub const SUCCESS_PER_STEP_LEFT: f64 = 0.5;
/// v0 only: radius around an inside corner where weld-speed errors are not scored, m (2 mm).
pub const CORNER_EXCLUSION: f64 = 0.002;
/// v2: what a success earns, once: as much as a failure costs, and independent of when it
/// comes, so that finishing sooner pays nothing beyond the discount.
pub const SUCCESS_REWARD_V2: f64 = 50.0;
/// Seam-error scale of the v0 reward, m (1 mm).
pub const SEAM_SCALE: f64 = 0.001;
/// Seam-error scale of the v1 reward, m (0.5 mm): the log penalty is steep below it.
pub const SEAM_SCALE_V1: f64 = 0.0005;
/// Which reward.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RewardVersion {
    V0,
    V1,
    V2,
    /// v2's form with the penalties scaled by the welding tolerance (`speed_penalty_v3`,
    /// `seam_penalty_v3`); CornerTurn-v3 ends the episode where a tolerance breaks.
    V3,
}

impl RewardVersion {
    /// Whether the reward reads the bead-front sums (v1 and v2) rather than v0's.
    pub fn uses_front(self) -> bool {
        self != RewardVersion::V0
    }
}

/// What the reward reads of one control step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepSummary {
    /// Arc length gained along the seam section this step, m (negative when going back).
    pub progress_delta: f64,
    /// How far the bead front (the largest progress so far) advanced this step, m (≥ 0).
    pub front_delta: f64,
    /// Welding substeps this step and their sums: Σ e², Σ ev² (v0, corner-excluded weld-speed
    /// errors), Σ seam_penalty_v1(e) (v1).
    pub weld_samples: u32,
    pub seam_sq_sum: f64,
    pub speed_sq_sum: f64,
    pub seam_log_sum: f64,
    /// Physics substeps this step, and Σ speed_penalty_v1(ṡ) over them (v1), with ṡ the
    /// rate at which the bead front advanced over each substep.
    pub substeps: u32,
    pub front_rate_err_sum: f64,
    /// Mean square of the clipped action.
    pub effort: f64,
    pub outcome: Outcome,
    /// Control steps taken, this one included, and the episode limit.
    pub steps: u32,
    pub max_episode_steps: u32,
}

/// Constants of the reward that come from the config.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardScales {
    pub v_ref: f64,
    pub control_dt: f64,
    pub seam_lost_bound: f64,
}

/// v1 speed penalty of one physics substep with bead-front rate `rate`, in [0, 1]:
/// min(((rate − v_ref)/v_ref)², 1). Capped at its standstill value, so no speed scores below
/// standing still; strictly increasing in |rate − v_ref| up to v_ref.
pub fn speed_penalty_v1(rate: f64, v_ref: f64) -> f64 {
    ((rate - v_ref) / v_ref).powi(2).min(1.0)
}

/// v1 seam penalty of one sample, in [0, 1]: ln(1 + e²/s²) / ln(1 + e_lost²/s²) with
/// s = 0.5 mm: steep near the seam, strictly increasing up to the seam-lost bound e_lost
/// (where it is 1) without saturating, so a 5 mm error still scores worse than a 2 mm one.
pub fn seam_penalty_v1(seam_error: f64, seam_lost_bound: f64) -> f64 {
    let s2 = SEAM_SCALE_V1 * SEAM_SCALE_V1;
    let e2 = (seam_error * seam_error).min(seam_lost_bound * seam_lost_bound);
    (e2 / s2).ln_1p() / (seam_lost_bound * seam_lost_bound / s2).ln_1p()
}

/// v3 speed penalty of one physics substep, in [0, 1]: min(((rate − v_ref)/(band v_ref))², 1)
/// with the welding band (10%): 1 at the band's edge and beyond, so any speed outside the band
/// scores as standing still, and strictly increasing in |rate − v_ref| inside it.
pub fn speed_penalty_v3(rate: f64, v_ref: f64) -> f64 {
    let band = super::weld::DEFAULT_TOLERANCE.speed_band * v_ref;
    ((rate - v_ref) / band).powi(2).min(1.0)
}

/// v3 seam penalty of one sample, in [0, 1]: min((e / tolerance)², 1) with the welding
/// tolerance (1.5 mm); beyond it after the start-up window the episode ends.
pub fn seam_penalty_v3(seam_error: f64) -> f64 {
    let tol = super::weld::DEFAULT_TOLERANCE.seam_mm * 1e-3;
    (seam_error / tol).powi(2).min(1.0)
}

/// The speed and seam penalties a reward version sums over samples (v1's for v1 and v2).
pub fn speed_penalty(version: RewardVersion, rate: f64, v_ref: f64) -> f64 {
    match version {
        RewardVersion::V3 => speed_penalty_v3(rate, v_ref),
        _ => speed_penalty_v1(rate, v_ref),
    }
}

pub fn seam_penalty(version: RewardVersion, seam_error: f64, seam_lost_bound: f64) -> f64 {
    match version {
        RewardVersion::V3 => seam_penalty_v3(seam_error),
        _ => seam_penalty_v1(seam_error, seam_lost_bound),
    }
}

/// The largest loss one v1 step can score: progress ≥ 0 (going back scores as standing
/// still, through the speed term), speed term ≤ 1, seam term ≤ 1 (its value at the bound).
pub fn max_step_loss_v1() -> f64 {
    W_SPEED + W_SEAM
}

pub fn reward(version: RewardVersion, k: &RewardScales, s: &StepSummary) -> f64 {
    match version {
        RewardVersion::V0 => reward_v0(k, s),
        RewardVersion::V1 => reward_v1(k, s, SUCCESS_PER_STEP_LEFT * steps_left(s)),
        RewardVersion::V2 | RewardVersion::V3 => reward_v1(k, s, SUCCESS_REWARD_V2),
    }
}

fn steps_left(s: &StepSummary) -> f64 {
    s.max_episode_steps.saturating_sub(s.steps) as f64
}

/// v0: progress − 0.5 min(ev²/v_ref², 4) − 0.5 min(e²/(1 mm)², 4) − 0.05 |a|²/3, failure
/// 50 + 0.5 × (steps left − 1). Faults (kept for reproducibility): parking at the corner is
/// free, failing early can pay, the seam term is flat beyond 2 mm, the count is off by one.
fn reward_v0(k: &RewardScales, s: &StepSummary) -> f64 {
    let progress_term = (s.progress_delta / (k.v_ref * k.control_dt)).clamp(-1.0, 1.0);
    let n = s.weld_samples.max(1) as f64;
    let (speed_term, seam_term) = if s.weld_samples > 0 {
        (
            (s.speed_sq_sum / n / k.v_ref.powi(2)).min(4.0),
            (s.seam_sq_sum / n / SEAM_SCALE.powi(2)).min(4.0),
        )
    } else {
        (0.0, 0.0)
    };
    let failure_cost = if s.outcome.is_failure() {
        let remaining = s.max_episode_steps.saturating_sub(s.steps + 1) as f64;
        FAILURE_PENALTY + W_SPEED * remaining
    } else {
        0.0
    };
    W_PROGRESS * progress_term
        - W_SPEED * speed_term
        - W_SEAM * seam_term
        - W_EFFORT_V0 * s.effort
        - failure_cost
}

/// v1: front − 0.5 mean speed_penalty_v1(ṡ) − 0.5 mean seam_penalty_v1(e), with `front` the
/// advance of the bead front (the largest progress so far) over v_ref·Δt, clipped to
/// [0, 1], and ṡ the front's rate over each physics substep. So standing still, going back
/// and re-welding all pay the full speed term, everywhere (the corner included); failure 50 + the largest step loss × every step left; success
/// earns the best step reward for every step left, so that finishing at the reference speed
/// beats welding slowly until the time limit. Every step scores in [−1, 1], so a failure
/// costs 50 + 1 × steps left. v2 is the same with `success` = 50 once.
fn reward_v1(k: &RewardScales, s: &StepSummary, success: f64) -> f64 {
    let progress_term = (s.front_delta / (k.v_ref * k.control_dt)).clamp(0.0, 1.0);
    let speed_term = if s.substeps > 0 {
        s.front_rate_err_sum / s.substeps as f64
    } else {
        1.0
    };
    let seam_term = if s.weld_samples > 0 {
        s.seam_log_sum / s.weld_samples as f64
    } else {
        0.0
    };
    let end_term = match s.outcome {
        o if o.is_failure() => -(FAILURE_PENALTY + max_step_loss_v1() * steps_left(s)),
        Outcome::Success => success,
        _ => 0.0,
    };
    W_PROGRESS * progress_term - W_SPEED * speed_term - W_SEAM * seam_term + end_term
}

#[cfg(test)]
mod tests;
