//! Per-step information and whole-episode metrics: the types, the accumulator the env
//! fills per physics substep, and the one table of metric names the binding, the Python
//! envs, the agents and the docs read.

use crate::geometry::Vec2;

use super::outcome::Outcome;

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

/// (key, unit, meaning) of every per-step info entry.
pub const STEP_INFO: [(&str, &str, &str); 8] = [
    (
        "seam_error_mm",
        "mm",
        "true seam error at the end of the step",
    ),
    (
        "weld_speed_mm_s",
        "mm/s",
        "true weld speed along the seam at the end of the step",
    ),
    ("tip_position", "m", "torch tip (x, y)"),
    (
        "phase",
        "-",
        "0 approach, 1 first seam, 2 second seam, 3 section done",
    ),
    (
        "progress_m",
        "m",
        "arc length welded along the seam section",
    ),
    (
        "p0_drift_mm",
        "mm",
        "distance of the true P0 from the turning point (0 without one)",
    ),
    (
        "torque",
        "N m",
        "applied torques [tau_r, tau_l, tau_s] this step",
    ),
    (
        "applied_action",
        "-",
        "the action the plant received, after residual and clipping",
    ),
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

/// Running sums of one episode, filled per physics substep.
#[derive(Clone, Debug, Default, PartialEq)]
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
    /// When the current start-up window began (the start or the last corner handover), s.
    pub window_start: f64,
    /// The section of the last sample.
    pub last_section: u64,
    /// Largest |seam error| within `weld::VERTEX_RADIUS` of arc of a corner's vertex.
    pub vertex_max: f64,
    /// Largest |seam error| once `weld::STARTUP_WINDOW_S` from the episode's start has passed.
    pub seam_max_settled: f64,
}

/// Snapshot words of an [`Accumulator`].
pub const ACC_WORDS: usize = 15;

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
        let window = super::weld::STARTUP_WINDOW_S;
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

    /// The accumulator as f64 words (integers bit-cast), for snapshots.
    pub fn to_words(&self) -> [f64; ACC_WORDS] {
        [
            self.seam_sq,
            self.seam_max,
            self.speed_sq,
            self.speed_max,
            f64::from_bits(self.samples),
            self.energy,
            self.violation,
            self.ret,
            self.p0_drift_max,
            self.speed_max_settled,
            self.time,
            self.window_start,
            f64::from_bits(self.last_section),
            self.vertex_max,
            self.seam_max_settled,
        ]
    }

    pub fn from_words(w: [f64; ACC_WORDS]) -> Self {
        Self {
            seam_sq: w[0],
            seam_max: w[1],
            speed_sq: w[2],
            speed_max: w[3],
            samples: w[4].to_bits(),
            energy: w[5],
            violation: w[6],
            ret: w[7],
            p0_drift_max: w[8],
            speed_max_settled: w[9],
            time: w[10],
            window_start: w[11],
            last_section: w[12].to_bits(),
            vertex_max: w[13],
            seam_max_settled: w[14],
        }
    }
}

/// The most sections of a seam: LatticeCell's five straight runs and four corners.
pub const MAX_SECTIONS: usize = 9;
/// Snapshot words per section.
pub const SECTION_WORDS: usize = 6;

/// Running sums of one section of the seam (a straight run or a corner's turning zone).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionAcc {
    pub seam_sq: f64,
    pub seam_max: f64,
    pub speed_sq: f64,
    pub samples: u64,
    pub p0_drift_max: f64,
    /// Actuator energy spent while the tip was in the section, J.
    pub energy: f64,
}

/// Per-section sums: section 2k is the straight run before corner k, 2k + 1 corner k's
/// turning zone, 2n the run after the last of n corners. No allocation: a fixed array.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sections {
    pub acc: [SectionAcc; MAX_SECTIONS],
}

/// Metrics of one section.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SectionMetrics {
    /// "straight" or "corner".
    pub kind: &'static str,
    /// 1-based number among its kind, in welding order.
    pub number: usize,
    pub seam_rms_mm: f64,
    pub seam_max_mm: f64,
    pub speed_rmse_mm_s: f64,
    pub time_s: f64,
    pub p0_drift_max_mm: f64,
    pub energy_j: f64,
}

/// (name, unit, meaning, accessor) of every per-section metric.
pub type SectionMetricSpec = (
    &'static str,
    &'static str,
    &'static str,
    fn(&SectionMetrics) -> f64,
);

pub const SECTION_METRICS: [SectionMetricSpec; 6] = [
    (
        "seam_rms_mm",
        "mm",
        "RMS seam error while welding the section",
        |m| m.seam_rms_mm,
    ),
    (
        "seam_max_mm",
        "mm",
        "largest |seam error| in the section",
        |m| m.seam_max_mm,
    ),
    (
        "speed_rmse_mm_s",
        "mm/s",
        "RMS weld-speed error in the section",
        |m| m.speed_rmse_mm_s,
    ),
    (
        "time_s",
        "s",
        "time the tip spent welding the section",
        |m| m.time_s,
    ),
    (
        "p0_drift_max_mm",
        "mm",
        "largest P0 distance from the turning point (corners)",
        |m| m.p0_drift_max_mm,
    ),
    (
        "energy_j",
        "J",
        "actuator energy while the tip was in the section",
        |m| m.energy_j,
    ),
];

impl Sections {
    pub fn add_energy(&mut self, section: usize, energy: f64) {
        self.acc[section].energy += energy;
    }

    pub fn add(&mut self, section: usize, seam_error: f64, speed_error: f64, drift: f64) {
        let a = &mut self.acc[section];
        a.seam_sq += seam_error * seam_error;
        a.seam_max = a.seam_max.max(seam_error.abs());
        a.speed_sq += speed_error * speed_error;
        a.samples += 1;
        a.p0_drift_max = a.p0_drift_max.max(drift);
    }

    /// The sections of a seam with `corners` corners, each with its metrics; `sample_dt` is
    /// the time one welding sample stands for (the physics or the control period).
    pub fn metrics(&self, corners: usize, sample_dt: f64) -> Vec<SectionMetrics> {
        (0..=2 * corners)
            .map(|i| {
                let a = &self.acc[i];
                let n = a.samples.max(1) as f64;
                SectionMetrics {
                    kind: if i % 2 == 0 { "straight" } else { "corner" },
                    number: i / 2 + 1,
                    seam_rms_mm: (a.seam_sq / n).sqrt() * 1e3,
                    seam_max_mm: a.seam_max * 1e3,
                    speed_rmse_mm_s: (a.speed_sq / n).sqrt() * 1e3,
                    time_s: a.samples as f64 * sample_dt,
                    p0_drift_max_mm: a.p0_drift_max * 1e3,
                    energy_j: a.energy,
                }
            })
            .collect()
    }

    /// Pooled RMS seam error of the straight runs and the largest corner seam error, m.
    pub fn straight_rms_and_apex_max(&self) -> (f64, f64) {
        let (mut sq, mut n, mut apex) = (0.0, 0u64, 0.0f64);
        for (i, a) in self.acc.iter().enumerate() {
            if i % 2 == 0 {
                sq += a.seam_sq;
                n += a.samples;
            } else {
                apex = apex.max(a.seam_max);
            }
        }
        ((sq / n.max(1) as f64).sqrt(), apex)
    }

    pub fn to_words(&self) -> [f64; SECTION_WORDS * MAX_SECTIONS] {
        let mut w = [0.0; SECTION_WORDS * MAX_SECTIONS];
        for (i, a) in self.acc.iter().enumerate() {
            w[SECTION_WORDS * i..SECTION_WORDS * (i + 1)].copy_from_slice(&[
                a.seam_sq,
                a.seam_max,
                a.speed_sq,
                f64::from_bits(a.samples),
                a.p0_drift_max,
                a.energy,
            ]);
        }
        w
    }

    pub fn from_words(w: &[f64]) -> Self {
        let mut s = Self::default();
        for (i, a) in s.acc.iter_mut().enumerate() {
            let w = &w[SECTION_WORDS * i..SECTION_WORDS * (i + 1)];
            *a = SectionAcc {
                seam_sq: w[0],
                seam_max: w[1],
                speed_sq: w[2],
                samples: w[3].to_bits(),
                p0_drift_max: w[4],
                energy: w[5],
            };
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_names_are_unique_and_accessors_read_their_field() {
        let mut names: Vec<_> = METRICS.iter().map(|m| m.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), METRICS.len());
        let mut acc = Accumulator::default();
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
        assert_eq!(Accumulator::from_words(acc.to_words()), acc);
    }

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
        assert_eq!(Accumulator::from_words(acc.to_words()), acc);
    }

    #[test]
    fn sections_split_straights_and_corners_and_round_trip() {
        let mut s = Sections::default();
        s.add(0, 0.001, 0.0, 0.0);
        s.add(0, -0.003, 0.0, 0.0);
        s.add(1, 0.002, 0.001, 0.004);
        s.add(2, 0.0, 0.0, 0.0);
        let (rms, apex) = s.straight_rms_and_apex_max();
        assert!((rms - (10e-6f64 / 3.0).sqrt()).abs() < 1e-15 && apex == 0.002);
        let m = s.metrics(1, 0.01);
        assert_eq!(m.len(), 3);
        assert_eq!((m[1].kind, m[1].number), ("corner", 1));
        assert!((m[1].p0_drift_max_mm - 4.0).abs() < 1e-12 && (m[0].time_s - 0.02).abs() < 1e-15);
        assert_eq!(Sections::from_words(&s.to_words()), s);
    }
}
