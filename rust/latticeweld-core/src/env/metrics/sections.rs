//! Per-section sums and metrics: the straight runs and the corners of a seam.

use serde::{Deserialize, Serialize};

/// The most sections of a seam: LatticeCell's five straight runs and four corners.
pub const MAX_SECTIONS: usize = 9;

/// Running sums of one section of the seam (a straight run or a corner's turning zone).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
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
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(
            crate::codec::decode::<Sections>("s", &crate::codec::encode(&s)).unwrap(),
            s
        );
    }
}
