//! Per-step information and whole-episode metrics: the types and the one table of each
//! (names, units, meanings, accessors) that the binding, the Python envs, the agents and the
//! docs read. The running sums behind them are in `accumulator` and `sections`.

use crate::geometry::Vec2;

use super::outcome::Outcome;
use super::weld;

mod accumulator;
mod sections;

pub use accumulator::Accumulator;
pub use sections::{
    SectionAcc, SectionMetricSpec, SectionMetrics, Sections, MAX_SECTIONS, SECTION_METRICS,
};

/// Where the tip is along the task's seam section.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WeldPhase {
    #[default]
    Approach = 0,
    FirstSeam = 1,
    SecondSeam = 2,
    Done = 3,
}

/// Per-step information (true quantities, for logging; not observed by the policy).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepInfo {
    /// Seam error at the end of the step, mm.
    pub seam_error_mm: f64,
    /// True weld speed at the end of the step, mm/s.
    pub weld_speed_mm_s: f64,
    pub tip: Vec2,
    pub phase: WeldPhase,
    /// Seam progress along the task's section, m.
    pub progress: f64,
    /// Distance of the true P0 from the task's turning point, mm (0 without one).
    pub p0_drift_mm: f64,
    /// Actuator torques applied during the step [τ_r, τ_l, τ_s] (N m; τ_s in the paper's
    /// slider units).
    pub torque: [f64; 3],
    /// The action the plant received after the residual base was added and clipped.
    pub applied_action: [f32; 3],
}

/// How a step-info entry is shaped when it crosses into Python: its dtype and width (a
/// scalar, or a row of `width` values; a batch stacks them per env).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InfoShape {
    Float,
    Int,
    /// A point (x, y): a tuple for one env, an (n, 2) float64 array for a batch.
    Point,
    /// Three float64 values.
    Float3,
    /// Three float32 values (an action).
    Action3,
}

impl InfoShape {
    pub const fn width(self) -> usize {
        match self {
            Self::Float | Self::Int => 1,
            Self::Point => 2,
            Self::Float3 | Self::Action3 => 3,
        }
    }
}

/// One per-step info entry: key, unit, meaning, shape and accessor (its values as f64, the
/// first `shape.width()` of them used; f32 and small integers convert exactly).
#[derive(Clone, Copy, Debug)]
pub struct InfoField {
    pub name: &'static str,
    pub unit: &'static str,
    pub doc: &'static str,
    pub shape: InfoShape,
    pub get: fn(&StepInfo) -> [f64; 3],
}

/// Every per-step info entry, in the order the dicts list them.
pub const STEP_INFO: [InfoField; 8] = [
    InfoField {
        name: "seam_error_mm",
        unit: "mm",
        doc: "true seam error at the end of the step",
        shape: InfoShape::Float,
        get: |i| [i.seam_error_mm, 0.0, 0.0],
    },
    InfoField {
        name: "weld_speed_mm_s",
        unit: "mm/s",
        doc: "true weld speed along the seam at the end of the step",
        shape: InfoShape::Float,
        get: |i| [i.weld_speed_mm_s, 0.0, 0.0],
    },
    InfoField {
        name: "tip_position",
        unit: "m",
        doc: "torch tip (x, y)",
        shape: InfoShape::Point,
        get: |i| [i.tip[0], i.tip[1], 0.0],
    },
    InfoField {
        name: "phase",
        unit: "-",
        doc: "0 approach, 1 first seam, 2 second seam, 3 section done",
        shape: InfoShape::Int,
        get: |i| [i.phase as u8 as f64, 0.0, 0.0],
    },
    InfoField {
        name: "progress_m",
        unit: "m",
        doc: "arc length welded along the seam section",
        shape: InfoShape::Float,
        get: |i| [i.progress, 0.0, 0.0],
    },
    InfoField {
        name: "p0_drift_mm",
        unit: "mm",
        doc: "distance of the true P0 from the turning point (0 without one)",
        shape: InfoShape::Float,
        get: |i| [i.p0_drift_mm, 0.0, 0.0],
    },
    InfoField {
        name: "torque",
        unit: "N m",
        doc: "applied torques [tau_r, tau_l, tau_s] this step",
        shape: InfoShape::Float3,
        get: |i| i.torque,
    },
    InfoField {
        name: "applied_action",
        unit: "-",
        doc: "the action the plant received, after residual and clipping",
        shape: InfoShape::Action3,
        get: |i| i.applied_action.map(f64::from),
    },
];

/// Metrics of a whole episode; the same for every policy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EpisodeMetrics {
    pub completed: bool,
    /// Completed, within the seam tolerance and the weld-speed band (`weld::acceptable`,
    /// default tolerances).
    pub acceptable_weld: bool,
    pub seam_rms_mm: f64,
    pub seam_max_mm: f64,
    /// Largest |seam error| after the start-up window from the episode's start, mm.
    pub seam_max_settled_mm: f64,
    pub speed_rmse_mm_s: f64,
    pub speed_max_err_mm_s: f64,
    /// Largest |weld-speed error| after the start-up window (`weld::STARTUP_WINDOW_S` from the
    /// start and from each corner handover), outside the corner exclusion, mm/s.
    pub speed_max_err_settled_mm_s: f64,
    pub duration_s: f64,
    /// ∫ Σ |τ_i ω_i| dt over both wheels and the slider rotor, J.
    pub energy_j: f64,
    /// Max |A(q) q̇| over the episode, m/s.
    pub constraint_violation: f64,
    /// Largest distance of the true P0 from the turning point, mm (0 without one).
    pub p0_drift_max_mm: f64,
    /// Seam left unwelded when the episode ended (LatticeCell: the gap where the bead
    /// should close; 0 when it closed), mm.
    pub closure_gap_mm: f64,
    /// RMS seam error on the straight runs, outside the corners' turning zones, mm.
    pub straight_seam_rms_mm: f64,
    /// Largest |seam error| inside the corners' turning zones (the apex), mm.
    pub apex_seam_max_mm: f64,
    /// Largest |seam error| within `weld::VERTEX_RADIUS` of arc of a corner's vertex: the apex
    /// itself, without the rest of the turning zone (in CornerTurn, whose whole seam is the
    /// zone, `apex_seam_max_mm` includes the start), mm.
    pub vertex_seam_max_mm: f64,
    /// `vertex_seam_max_mm` over the apex bound v_ref² / (8 a_max) (`weld::apex_bound`).
    pub apex_over_bound: f64,
    /// The episode's reference weld speed, mm/s.
    pub v_ref_mm_s: f64,
    /// Corners whose turning zone the bead front has passed.
    pub corners_done: u32,
    pub outcome: Outcome,
    pub episode_return: f64,
    pub steps: u32,
}

impl EpisodeMetrics {
    /// [`weld::acceptable`] on these metrics with the default tolerances.
    pub fn acceptable_at(&self, v_ref: f64) -> bool {
        weld::acceptable(
            self.completed,
            self.seam_max_settled_mm,
            self.speed_max_err_settled_mm_s,
            v_ref,
            &weld::DEFAULT_TOLERANCE,
        )
    }
}

/// How a metric is typed when it crosses into Python.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MetricKind {
    Bool,
    Int,
    Float,
}

/// One episode metric: name, unit, kind, meaning and accessor.
#[derive(Clone, Copy, Debug)]
pub struct MetricSpec {
    pub name: &'static str,
    pub unit: &'static str,
    pub kind: MetricKind,
    pub doc: &'static str,
    pub get: fn(&EpisodeMetrics) -> f64,
}

/// Every episode metric, in report order. `termination_reason` (string) and
/// `termination_code` (its [`Outcome`] code) come with them.
pub const METRICS: [MetricSpec; 22] = [
    MetricSpec {
        name: "completed",
        unit: "-",
        kind: MetricKind::Bool,
        doc: "the tip reached the end of the seam section",
        get: |m| m.completed as u8 as f64,
    },
    MetricSpec {
        name: "acceptable_weld",
        unit: "-",
        kind: MetricKind::Bool,
        doc: "completed, seam_max_settled_mm within 1.5 mm and speed_max_err_settled_mm_s within 10% of v_ref (the default weld tolerances)",
        get: |m| m.acceptable_weld as u8 as f64,
    },
    MetricSpec {
        name: "seam_rms_mm",
        unit: "mm",
        kind: MetricKind::Float,
        doc: "RMS seam error while welding",
        get: |m| m.seam_rms_mm,
    },
    MetricSpec {
        name: "seam_max_mm",
        unit: "mm",
        kind: MetricKind::Float,
        doc: "largest |seam error| while welding",
        get: |m| m.seam_max_mm,
    },
    MetricSpec {
        name: "seam_max_settled_mm",
        unit: "mm",
        kind: MetricKind::Float,
        doc: "largest |seam error| after the 5 s start-up window from the episode's start",
        get: |m| m.seam_max_settled_mm,
    },
    MetricSpec {
        name: "speed_rmse_mm_s",
        unit: "mm/s",
        kind: MetricKind::Float,
        doc: "RMS weld-speed error while welding (2 mm corner exclusion)",
        get: |m| m.speed_rmse_mm_s,
    },
    MetricSpec {
        name: "speed_max_err_mm_s",
        unit: "mm/s",
        kind: MetricKind::Float,
        doc: "largest |weld-speed error| while welding",
        get: |m| m.speed_max_err_mm_s,
    },
    MetricSpec {
        name: "speed_max_err_settled_mm_s",
        unit: "mm/s",
        kind: MetricKind::Float,
        doc: "largest |weld-speed error| after the start-up window (5 s from the start and from each corner handover; 2 mm corner exclusion)",
        get: |m| m.speed_max_err_settled_mm_s,
    },
    MetricSpec {
        name: "duration_s",
        unit: "s",
        kind: MetricKind::Float,
        doc: "episode length",
        get: |m| m.duration_s,
    },
    MetricSpec {
        name: "energy_j",
        unit: "J",
        kind: MetricKind::Float,
        doc: "integral of sum |tau_i omega_i| over wheels and slider rotor",
        get: |m| m.energy_j,
    },
    MetricSpec {
        name: "constraint_violation_m_s",
        unit: "m/s",
        kind: MetricKind::Float,
        doc: "largest |A(q) q_dot| (constraints (2)-(4))",
        get: |m| m.constraint_violation,
    },
    MetricSpec {
        name: "p0_drift_max_mm",
        unit: "mm",
        kind: MetricKind::Float,
        doc: "largest distance of the true P0 from the turning point",
        get: |m| m.p0_drift_max_mm,
    },
    MetricSpec {
        name: "closure_gap_mm",
        unit: "mm",
        kind: MetricKind::Float,
        doc: "seam left unwelded at the end (LatticeCell: the gap where the bead should close; 0 when closed)",
        get: |m| m.closure_gap_mm,
    },
    MetricSpec {
        name: "straight_seam_rms_mm",
        unit: "mm",
        kind: MetricKind::Float,
        doc: "RMS seam error on the straight runs, outside the turning zones",
        get: |m| m.straight_seam_rms_mm,
    },
    MetricSpec {
        name: "apex_seam_max_mm",
        unit: "mm",
        kind: MetricKind::Float,
        doc: "largest |seam error| in the corners' turning zones (the apex)",
        get: |m| m.apex_seam_max_mm,
    },
    MetricSpec {
        name: "vertex_seam_max_mm",
        unit: "mm",
        kind: MetricKind::Float,
        doc: "largest |seam error| while the tip is within 10 mm of arc of a corner's vertex (the apex alone)",
        get: |m| m.vertex_seam_max_mm,
    },
    MetricSpec {
        name: "apex_over_bound",
        unit: "-",
        kind: MetricKind::Float,
        doc: "vertex_seam_max_mm over the apex lower bound v_ref^2 / (8 a_max) (docs/model.md 8.4)",
        get: |m| m.apex_over_bound,
    },
    MetricSpec {
        name: "v_ref_mm_s",
        unit: "mm/s",
        kind: MetricKind::Float,
        doc: "the episode's reference weld speed",
        get: |m| m.v_ref_mm_s,
    },
    MetricSpec {
        name: "corners_done",
        unit: "-",
        kind: MetricKind::Int,
        doc: "corners whose turning zone the bead front has passed",
        get: |m| m.corners_done as f64,
    },
    MetricSpec {
        name: "episode_return",
        unit: "-",
        kind: MetricKind::Float,
        doc: "sum of rewards",
        get: |m| m.episode_return,
    },
    MetricSpec {
        name: "steps",
        unit: "-",
        kind: MetricKind::Int,
        doc: "control steps taken",
        get: |m| m.steps as f64,
    },
    MetricSpec {
        name: "termination_code",
        unit: "-",
        kind: MetricKind::Int,
        doc: "the Outcome code of termination_reason",
        get: |m| m.outcome.code() as f64,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_names_are_unique_and_accessors_read_their_field() {
        let mut names: Vec<_> = METRICS.iter().map(|m| m.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), METRICS.len());
        let mut acc = Accumulator::new(0.0075, 0.0, 0.0);
        acc.add_weld_sample(0.003, -0.004);
        acc.add_weld_sample(-0.001, 0.0);
        let m = acc.metrics(Outcome::Success, 7, 0.1);
        let get = |n: &str| (METRICS.iter().find(|s| s.name == n).unwrap().get)(&m);
        assert_eq!(get("completed"), 1.0);
        assert!((get("seam_rms_mm") - (5.0f64).sqrt()).abs() < 1e-12);
        assert!((get("seam_max_mm") - 3.0).abs() < 1e-12);
        assert!((get("speed_rmse_mm_s") - (8.0f64).sqrt()).abs() < 1e-12);
        assert_eq!(get("steps"), 7.0);
        assert_eq!(get("termination_code"), 1.0);
    }

    #[test]
    fn step_info_names_are_unique_and_accessors_read_their_field() {
        let mut names: Vec<_> = STEP_INFO.iter().map(|f| f.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), STEP_INFO.len());
        let info = StepInfo {
            seam_error_mm: 1.5,
            weld_speed_mm_s: 7.5,
            tip: [0.25, -0.125],
            phase: WeldPhase::SecondSeam,
            progress: 0.3,
            p0_drift_mm: 4.0,
            torque: [0.1, -0.2, 3.0],
            applied_action: [0.5, -1.0, 0.1],
        };
        let get = |n: &str| {
            let f = STEP_INFO.iter().find(|f| f.name == n).unwrap();
            (f.get)(&info)[..f.shape.width()].to_vec()
        };
        assert_eq!(get("seam_error_mm"), [1.5]);
        assert_eq!(get("weld_speed_mm_s"), [7.5]);
        assert_eq!(get("tip_position"), [0.25, -0.125]);
        assert_eq!(get("phase"), [2.0]);
        assert_eq!(get("progress_m"), [0.3]);
        assert_eq!(get("p0_drift_mm"), [4.0]);
        assert_eq!(get("torque"), [0.1, -0.2, 3.0]);
        assert_eq!(get("applied_action"), [0.5, -1.0, f64::from(0.1f32)]);
    }
}
