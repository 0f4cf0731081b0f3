//! The paper's §4 claims as data (what it states, in its words) beside the checks that
//! measure each on our plant, with the paper's controllers and with the tuned one.

use super::{scenario_setup, simulate, Run, Scenario, TURN_OFFSET, V_REF};
use crate::control::{TurnDerivative, Variant};
use crate::error::Result;
use crate::params::table2::X_S_REF;
use crate::params::RobotParams;

/// One §4 claim: key, what is measured, the paper's value in its words, unit.
#[derive(Clone, Copy, Debug)]
pub struct ClaimSpec {
    pub key: &'static str,
    pub claim: &'static str,
    pub paper_value: &'static str,
    pub unit: &'static str,
}

/// The claims, in report order: five of the straight run, five of the turn, and the
/// backward-difference turning law.
pub const CLAIMS: [ClaimSpec; 11] = [
    ClaimSpec {
        key: "straight_settle",
        claim: "Straight: reaches the line x = 255 mm (within 0.5 mm, for good)",
        paper_value: "about 5 s",
        unit: "s",
    },
    ClaimSpec {
        key: "straight_speed",
        claim: "Straight: forward speed error after 10 s, max",
        paper_value: "holds 7.5 mm/s",
        unit: "mm/s",
    },
    ClaimSpec {
        key: "straight_weld_speed",
        claim: "Straight: weld speed error after 10 s, max",
        paper_value: "holds 7.5 mm/s",
        unit: "mm/s",
    },
    ClaimSpec {
        key: "straight_weld_speed_5s",
        claim: "Straight: weld speed error after 5 s, max",
        paper_value: "holds 7.5 mm/s after about 5 s",
        unit: "mm/s",
    },
    ClaimSpec {
        key: "straight_seam_sensor",
        claim: "Straight: seam sensor error abs(x_s - 80 mm) after 10 s, max",
        paper_value: "\"well done\"",
        unit: "mm",
    },
    ClaimSpec {
        key: "turn_rate_after_10s",
        claim: "Turning: relative yaw-rate error vs eq 44 reference, t >= 10 s, max",
        paper_value: "follows the reference",
        unit: "-",
    },
    ClaimSpec {
        key: "turn_rate_first_10s",
        claim: "Turning: relative yaw-rate error, first 10 s, max",
        paper_value: "follows the reference",
        unit: "-",
    },
    ClaimSpec {
        key: "turn_weld_speed",
        claim: "Turning: weld speed error after 10 s (outside 2 mm of the corner), max",
        paper_value: "kept at 7.5 mm/s",
        unit: "mm/s",
    },
    ClaimSpec {
        key: "turn_seam_error",
        claim: "Turning: seam error (tip-to-seam distance), max over the turn",
        paper_value: "about 0.002 mm",
        unit: "mm",
    },
    ClaimSpec {
        key: "turn_duration",
        claim: "Turning: time to turn 90 deg (2 x 255 mm of seam at 7.5 mm/s = 68 s)",
        paper_value: "(not stated)",
        unit: "s",
    },
    ClaimSpec {
        key: "turn_backward_difference",
        claim: "Turning law (47) with K_D = 100 as a backward difference at 0.01 s: time to abs(phi_dot) > 1 rad/s",
        paper_value: "(implied stable)",
        unit: "s",
    },
];

/// One row of the reproduction table: a §4 claim and what our model gives.
#[derive(Clone, Debug)]
pub struct ClaimRow {
    pub key: &'static str,
    pub claim: &'static str,
    pub paper_value: &'static str,
    pub unit: &'static str,
    /// Our model with the paper's controllers.
    pub ours_paper: f64,
    /// Our model with the tuned analytic controller (NaN where the claim is the paper's law).
    pub ours_tuned: f64,
}

fn max_abs(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0, |m, v| m.max(v.abs()))
}

/// Measures every §4 claim on both controllers (noise-free, 0.01 s).
pub fn claims() -> Result<Vec<ClaimRow>> {
    let mut measured = Vec::new();
    for variant in [Variant::Paper, Variant::Tuned] {
        let run = |scenario, duration| {
            simulate(scenario, variant, TurnDerivative::Implicit, duration, 0.01)
        };
        let straight = straight_claims(&run(Scenario::Straight, 40.0)?);
        let turning = turning_claims(&run(Scenario::Turning, 90.0)?);
        measured.push([&straight[..], &turning[..], &[f64::NAN]].concat());
    }
    measured[0][10] = backward_difference_divergence()?;
    Ok(CLAIMS
        .iter()
        .enumerate()
        .map(|(i, c)| ClaimRow {
            key: c.key,
            claim: c.claim,
            paper_value: c.paper_value,
            unit: c.unit,
            ours_paper: measured[0][i],
            ours_tuned: measured[1][i],
        })
        .collect())
}

/// The straight run's claims: settling time, then the speed, weld-speed and slider errors.
fn straight_claims(s: &Run) -> [f64; 5] {
    let (t, xc, vc, vw, xs) = (
        s.column("t"),
        s.column("x_c"),
        s.column("v_c"),
        s.column("v_weld"),
        s.column("x_s"),
    );
    let settle = t
        .iter()
        .zip(&xc)
        .rev()
        .find(|(_, x)| (**x - TURN_OFFSET).abs() >= 0.0005)
        .map(|(t, _)| *t + 0.01)
        .unwrap_or(0.0);
    let after = |from: f64, v: &[f64], target: f64| {
        max_abs(
            t.iter()
                .zip(v)
                .filter(|(tt, _)| **tt >= from)
                .map(|(_, v)| (v - target) * 1e3),
        )
    };
    [
        settle,
        after(10.0, &vc, V_REF),
        after(10.0, &vw, V_REF),
        after(5.0, &vw, V_REF),
        after(10.0, &xs, X_S_REF),
    ]
}

/// The turn's claims: yaw-rate errors after and during the first 10 s, the weld-speed and
/// seam errors, and the turn's duration.
fn turning_claims(r: &Run) -> [f64; 5] {
    let (t, ph, rate, rate_ref, vw, se, tx, ty) = (
        r.column("t"),
        r.column("phase"),
        r.column("phi_dot"),
        r.column("phi_dot_ref"),
        r.column("v_weld"),
        r.column("seam_error"),
        r.column("tip_x"),
        r.column("tip_y"),
    );
    let corner_y = scenario_setup(&RobotParams::default(), Scenario::Turning)
        .1
        .y_max;
    let turning: Vec<usize> = (0..t.len()).filter(|&k| ph[k] == 1.0).collect();
    let rel = |from: f64, to: f64| {
        turning
            .iter()
            .filter(|&&k| t[k] >= from && t[k] < to)
            .fold(0f64, |m, &k| {
                m.max((rate[k] - rate_ref[k]).abs() / rate_ref[k].abs())
            })
    };
    let away_from_corner = |k: usize| (tx[k].powi(2) + (ty[k] - corner_y).powi(2)).sqrt() >= 0.002;
    let weld_after = |from: f64| {
        max_abs(
            turning
                .iter()
                .filter(|&&k| t[k] >= from && away_from_corner(k))
                .map(|&k| (vw[k] - V_REF) * 1e3),
        )
    };
    let seam_max = max_abs(turning.iter().map(|&k| se[k] * 1e3));
    let turn_time = turning.last().map(|&k| t[k] + 0.01).unwrap_or(0.0);
    [
        rel(10.0, 1e9),
        rel(0.0, 10.0),
        weld_after(10.0),
        seam_max,
        turn_time,
    ]
}

/// When the paper's turning law (47) as a backward difference first exceeds 1 rad/s of yaw
/// rate, s (infinity if it never does within 5 s).
fn backward_difference_divergence() -> Result<f64> {
    let run = simulate(
        Scenario::Turning,
        Variant::Paper,
        TurnDerivative::BackwardDifference,
        5.0,
        0.01,
    )?;
    Ok(run
        .rows
        .iter()
        .find(|r| !r[4].is_finite() || r[4].abs() > 1.0)
        .map(|r| r[0])
        .unwrap_or(f64::INFINITY))
}
