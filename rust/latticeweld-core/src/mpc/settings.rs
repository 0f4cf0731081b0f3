//! The MPC's settings (one table: name, valid range, unit, meaning, getter and setter) and
//! its solver statistics.

use crate::env::config::Valid;
use crate::error::{Error, Result};

use super::model::Weights;

/// Every MPC setting, with its default.
#[derive(Clone, Debug, PartialEq)]
pub struct MpcSettings {
    pub horizon_blocks: usize,
    pub block_s: f64,
    pub weights: Weights,
    pub max_iter: usize,
    pub tolerance: f64,
    pub lbfgs_memory: usize,
    pub stroke_margin: f64,
}

impl Default for MpcSettings {
    fn default() -> Self {
        Self {
            horizon_blocks: 10,
            block_s: 0.1,
            weights: Weights {
                normal: 1.0,
                along: 0.02,
                speed: 6.0,
                turning_point: 1e-3,
                effort: 1e-4,
                smoothness: 1e-3,
                stroke: 10.0,
            },
            max_iter: 100,
            tolerance: 1e-5,
            lbfgs_memory: 10,
            stroke_margin: 0.005,
        }
    }
}

/// One MPC setting: name, valid range, meaning, and how it is read and set. The one table
/// the constructor, the binding and the docs read.
pub struct MpcSettingSpec {
    pub name: &'static str,
    pub valid: Valid,
    pub unit: &'static str,
    pub doc: &'static str,
    pub get: fn(&MpcSettings) -> f64,
    set: fn(&mut MpcSettings, f64),
}

const WEIGHT: Valid = Valid::Interval {
    lo: 0.0,
    hi: f64::INFINITY,
    closed_low: true,
};

pub const MPC_SETTINGS: [MpcSettingSpec; 13] = [
    MpcSettingSpec {
        name: "horizon_blocks",
        valid: Valid::Whole { lo: 1.0, hi: 101.0 },
        unit: "blocks",
        doc: "input blocks in the horizon",
        get: |s| s.horizon_blocks as f64,
        set: |s, v| s.horizon_blocks = v as usize,
    },
    MpcSettingSpec {
        name: "block_s",
        valid: Valid::Interval {
            lo: 0.0,
            hi: 1.0,
            closed_low: false,
        },
        unit: "s",
        doc:
            "length of one input block and the replanning period; a whole number of control periods",
        get: |s| s.block_s,
        set: |s, v| s.block_s = v,
    },
    MpcSettingSpec {
        name: "w_normal",
        valid: WEIGHT,
        unit: "1/mm^2",
        doc: "weight of the tip error normal to the seam",
        get: |s| s.weights.normal,
        set: |s, v| s.weights.normal = v,
    },
    MpcSettingSpec {
        name: "w_along",
        valid: WEIGHT,
        unit: "1/mm^2",
        doc: "weight of the tip's lag or lead along the seam against the v_ref schedule",
        get: |s| s.weights.along,
        set: |s, v| s.weights.along = v,
    },
    MpcSettingSpec {
        name: "w_speed",
        valid: WEIGHT,
        unit: "-",
        doc: "weight of the tip speed along the seam, per (v / v_ref - 1)^2",
        get: |s| s.weights.speed,
        set: |s, v| s.weights.speed = v,
    },
    MpcSettingSpec {
        name: "w_turning_point",
        valid: WEIGHT,
        unit: "1/mm^2",
        doc: "weight of P0's distance from the turning point",
        get: |s| s.weights.turning_point,
        set: |s, v| s.weights.turning_point = v,
    },
    MpcSettingSpec {
        name: "w_effort",
        valid: WEIGHT,
        unit: "-",
        doc: "weight of the normalised inputs squared",
        get: |s| s.weights.effort,
        set: |s, v| s.weights.effort = v,
    },
    MpcSettingSpec {
        name: "w_smoothness",
        valid: WEIGHT,
        unit: "-",
        doc: "weight of the normalised input changes between blocks squared",
        get: |s| s.weights.smoothness,
        set: |s, v| s.weights.smoothness = v,
    },
    MpcSettingSpec {
        name: "w_stroke",
        valid: WEIGHT,
        unit: "1/mm^2",
        doc: "penalty on the slider outside its stroke less the margin",
        get: |s| s.weights.stroke,
        set: |s, v| s.weights.stroke = v,
    },
    MpcSettingSpec {
        name: "max_iter",
        valid: Valid::Whole {
            lo: 1.0,
            hi: 10001.0,
        },
        unit: "-",
        doc: "PANOC iterations per solve",
        get: |s| s.max_iter as f64,
        set: |s, v| s.max_iter = v as usize,
    },
    MpcSettingSpec {
        name: "tolerance",
        valid: Valid::Interval {
            lo: 0.0,
            hi: 1.0,
            closed_low: false,
        },
        unit: "-",
        doc: "PANOC's tolerance on the fixed-point residual (normalised inputs)",
        get: |s| s.tolerance,
        set: |s, v| s.tolerance = v,
    },
    MpcSettingSpec {
        name: "lbfgs_memory",
        valid: Valid::Whole { lo: 1.0, hi: 101.0 },
        unit: "-",
        doc: "L-BFGS memory of PANOC",
        get: |s| s.lbfgs_memory as f64,
        set: |s, v| s.lbfgs_memory = v as usize,
    },
    MpcSettingSpec {
        name: "stroke_margin",
        valid: Valid::Interval {
            lo: 0.0,
            hi: 0.05,
            closed_low: true,
        },
        unit: "m",
        doc: "margin kept from both ends of the slider stroke",
        get: |s| s.stroke_margin,
        set: |s, v| s.stroke_margin = v,
    },
];

impl MpcSettings {
    /// Sets one setting by name; an unknown name or a value out of range is refused with
    /// the valid range, and nothing changes.
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let spec = MPC_SETTINGS
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| {
                let known: Vec<&str> = MPC_SETTINGS.iter().map(|s| s.name).collect();
                Error::unknown(name, &known)
            })?;
        if !spec.valid.holds(value) {
            return Err(Error::invalid(
                name,
                value,
                &format!("{} {}", spec.valid, spec.unit),
            ));
        }
        (spec.set)(self, value);
        Ok(())
    }

    pub fn from_pairs(pairs: &[(String, f64)]) -> Result<Self> {
        let mut s = Self::default();
        for (name, value) in pairs {
            s.set(name, *value)?;
        }
        Ok(s)
    }

    /// Control steps per block for an env's control period; refused unless whole.
    pub(super) fn block_steps(&self, control_dt: f64) -> Result<usize> {
        let k = (self.block_s / control_dt).round();
        if k < 1.0 || (k * control_dt - self.block_s).abs() > 1e-9 * self.block_s.max(1.0) {
            return Err(Error::invalid(
                "block_s",
                self.block_s,
                &format!("(0, 1] s, a whole number of control periods ({control_dt} s)"),
            ));
        }
        Ok(k as usize)
    }
}

/// Solver counts and solve times of one policy (or a batch, merged).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MpcStats {
    pub solves: u64,
    /// Solves whose plan was not applied (the shifted previous plan or the tuned action was).
    pub fallbacks: u64,
    /// Solves that stopped at `max_iter` before the tolerance.
    pub unconverged: u64,
    pub iterations: u64,
    /// Wall time of every solve, µs (for the median and p99; does not affect any action).
    pub solve_us: Vec<f32>,
}

impl MpcStats {
    pub fn merge(&mut self, other: &MpcStats) {
        self.solves += other.solves;
        self.fallbacks += other.fallbacks;
        self.unconverged += other.unconverged;
        self.iterations += other.iterations;
        self.solve_us.extend_from_slice(&other.solve_us);
    }
}
