//! The paper's two simulations of §4 (Table 2), reproduced on our plant with the paper's
//! controllers acting on noise-free measurements.

use std::f64::consts::FRAC_PI_2;

use crate::control::{AnalyticController, Gains, Phase, TurnDerivative, Variant};
use crate::error::{Error, Result};
use crate::geometry::{heading_dir, ray_readings, tip_geometry, Cell};
use crate::params::RobotParams;
use crate::plant::{idx, Plant, State};
use crate::sensors::{measure, read_sensors, SensorNoise};
use rand::SeedableRng;

/// Reference weld speed of §4: 7.5 mm/s.
pub const V_REF: f64 = 0.0075;

/// Columns of a run, SI units. The first twelve are the ones the issue asks for.
pub const COLUMNS: [&str; 19] = [
    "t",
    "x_c",
    "y_c",
    "phi",
    "phi_dot",
    "v_c",
    "v_weld",
    "x_s",
    "x_ts",
    "tau_r",
    "tau_l",
    "tau_s",
    "phi_dot_ref",
    "u_p_r",
    "u_p_l",
    "seam_error",
    "phase",
    "tip_x",
    "tip_y",
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scenario {
    Straight,
    Turning,
}

impl Scenario {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "straight" => Ok(Self::Straight),
            "turning" => Ok(Self::Turning),
            _ => Err(Error::invalid(
                "scenario",
                format!("'{name}'"),
                "'straight' or 'turning'",
            )),
        }
    }

    /// The paper's run length: 40 s straight (Fig. 5), 90 s turning (Fig. 6).
    pub fn default_duration(self) -> f64 {
        match self {
            Self::Straight => 40.0,
            Self::Turning => 90.0,
        }
    }
}

/// The longest run `simulate` accepts, in samples (the run is allocated up front).
pub const MAX_SAMPLES: f64 = 1.0e7;

/// Initial state and cell of a scenario.
///
/// Straight (Table 2): Pc = (257 mm, 0), φ = 80°, x_ts = 175 mm, at rest; the wall is X = 0.
/// Turning: Pc = (255 mm, 0) with φ = 90° (Table 2 prints 80°, which contradicts its own
/// x_s = 80 mm; 90° makes x_s = 80 mm hold exactly), the North wall 255 mm ahead of P0.
pub fn scenario_setup(p: &RobotParams, scenario: Scenario) -> (State, Cell, Phase) {
    let mut x = [0.0; 9];
    match scenario {
        Scenario::Straight => {
            x[idx::X_C] = 0.257;
            x[idx::PHI] = 80f64.to_radians();
            x[idx::X_TS] = 0.175;
            (x, Cell::new(0.0, 2.0, -1.0, 3.0).unwrap(), Phase::Straight)
        }
        Scenario::Turning => {
            x[idx::X_C] = 0.255;
            x[idx::PHI] = FRAC_PI_2;
            x[idx::X_TS] = 0.175;
            let p0_y = -p.d * heading_dir(FRAC_PI_2)[1];
            (
                x,
                Cell::new(0.0, 2.0, -1.0, p0_y + 0.255).unwrap(),
                Phase::Turning,
            )
        }
    }
}

/// One run: rows of `COLUMNS`, one per control step.
#[derive(Clone, Debug)]
pub struct Run {
    pub rows: Vec<[f64; 19]>,
}

impl Run {
    pub fn column(&self, name: &str) -> Vec<f64> {
        let j = COLUMNS
            .iter()
            .position(|c| *c == name)
            .expect("known column");
        self.rows.iter().map(|r| r[j]).collect()
    }
}

/// Simulates a scenario for `duration` s with control period and RK4 step `dt`.
pub fn simulate(
    scenario: Scenario,
    variant: Variant,
    turn_derivative: TurnDerivative,
    duration: f64,
    dt: f64,
) -> Result<Run> {
    crate::plant::check_dt(dt)?;
    if !(duration.is_finite() && duration > 0.0 && duration <= 3600.0) {
        return Err(Error::invalid("duration", duration, "(0, 3600] s"));
    }
    if duration / dt > MAX_SAMPLES {
        return Err(Error::invalid(
            "dt",
            dt,
            &format!(
                "at least duration / {MAX_SAMPLES:e} = {:e} s (the run is stored sample by sample)",
                duration / MAX_SAMPLES
            ),
        ));
    }
    let params = RobotParams::default();
    let plant = Plant::new(params.clone())?;
    let (mut x, cell, phase) = scenario_setup(&params, scenario);
    let gains = Gains {
        turn_derivative,
        ..Gains::default()
    };
    let mut ctrl = AnalyticController::new(variant, gains, params.clone(), dt, phase)?;
    let mut rng = crate::rng::Xoshiro256PlusPlus::seed_from_u64(0);
    let noise = SensorNoise::default();
    let steps = (duration / dt).round() as usize;
    let mut rows = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let readings = read_sensors(&params, &cell, &x, &noise, &mut rng);
        let m = measure(&params, &readings, FRAC_PI_2, V_REF);
        let cmd = ctrl.act(&m);
        let eta = [x[idx::DTH_R], x[idx::DTH_L]];
        let geo = tip_geometry(&params, &cell, &x);
        let rays = ray_readings(&params, &cell, &x);
        rows.push([
            k as f64 * dt,
            x[idx::X_C],
            x[idx::Y_C],
            x[idx::PHI],
            plant.yaw_rate(eta),
            plant.forward_speed(eta),
            geo.weld_speed,
            rays.x_s_raw.clamp(0.0, params.l_s),
            x[idx::X_TS],
            cmd.tau[0],
            cmd.tau[1],
            cmd.tau[2],
            cmd.phi_dot_ref,
            cmd.u_p[0],
            cmd.u_p[1],
            geo.seam_error,
            cmd.phase as u8 as f64,
            geo.tip[0],
            geo.tip[1],
        ]);
        if k < steps {
            plant.rk4_step(&mut x, &cmd.tau, dt);
            if x.iter().any(|v| !v.is_finite()) {
                break;
            }
        }
    }
    Ok(Run { rows })
}

/// One row of the reproduction table: a §4 claim and what our model gives.
#[derive(Clone, Debug)]
pub struct ClaimRow {
    pub key: &'static str,
    pub claim: &'static str,
    pub paper_value: &'static str,
    pub unit: &'static str,
    /// Our model with the paper's controllers.
    pub ours_paper: f64,
    /// Our model with the tuned analytic controller.
    pub ours_tuned: f64,
}

fn max_abs(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0, |m, v| m.max(v.abs()))
}

/// Measures every §4 claim on both controllers (noise-free, 0.01 s).
pub fn claims() -> Result<Vec<ClaimRow>> {
    let mut cols: Vec<[f64; 10]> = Vec::new();
    for variant in [Variant::Paper, Variant::Tuned] {
        let s = simulate(
            Scenario::Straight,
            variant,
            TurnDerivative::Implicit,
            40.0,
            0.01,
        )?;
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
            .find(|(_, x)| (**x - 0.255).abs() >= 0.0005)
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
        let straight = [
            settle,
            after(10.0, &vc, V_REF),
            after(10.0, &vw, V_REF),
            after(5.0, &vw, V_REF),
            after(10.0, &xs, 0.08),
        ];

        let r = simulate(
            Scenario::Turning,
            variant,
            TurnDerivative::Implicit,
            90.0,
            0.01,
        )?;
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
        let away_from_corner =
            |k: usize| (tx[k].powi(2) + (ty[k] - corner_y).powi(2)).sqrt() >= 0.002;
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
        cols.push([
            straight[0],
            straight[1],
            straight[2],
            straight[3],
            straight[4],
            rel(10.0, 1e9),
            rel(0.0, 10.0),
            weld_after(10.0),
            seam_max,
            turn_time,
        ]);
    }
    let diverge = simulate(
        Scenario::Turning,
        Variant::Paper,
        TurnDerivative::BackwardDifference,
        5.0,
        0.01,
    )?;
    let diverged_at = diverge
        .rows
        .iter()
        .find(|r| !r[4].is_finite() || r[4].abs() > 1.0)
        .map(|r| r[0])
        .unwrap_or(f64::INFINITY);
    let spec: [(&str, &str, &str, &str); 10] = [
        (
            "straight_settle",
            "Straight: reaches the line x = 255 mm (within 0.5 mm, for good)",
            "about 5 s",
            "s",
        ),
        (
            "straight_speed",
            "Straight: forward speed error after 10 s, max",
            "holds 7.5 mm/s",
            "mm/s",
        ),
        (
            "straight_weld_speed",
            "Straight: weld speed error after 10 s, max",
            "holds 7.5 mm/s",
            "mm/s",
        ),
        (
            "straight_weld_speed_5s",
            "Straight: weld speed error after 5 s, max",
            "holds 7.5 mm/s after about 5 s",
            "mm/s",
        ),
        (
            "straight_seam_sensor",
            "Straight: seam sensor error abs(x_s - 80 mm) after 10 s, max",
            "\"well done\"",
            "mm",
        ),
        (
            "turn_rate_after_10s",
            "Turning: relative yaw-rate error vs eq 44 reference, t >= 10 s, max",
            "follows the reference",
            "-",
        ),
        (
            "turn_rate_first_10s",
            "Turning: relative yaw-rate error, first 10 s, max",
            "follows the reference",
            "-",
        ),
        (
            "turn_weld_speed",
            "Turning: weld speed error after 10 s (outside 2 mm of the corner), max",
            "kept at 7.5 mm/s",
            "mm/s",
        ),
        (
            "turn_seam_error",
            "Turning: seam error (tip-to-seam distance), max over the turn",
            "about 0.002 mm",
            "mm",
        ),
        (
            "turn_duration",
            "Turning: time to turn 90 deg (2 x 255 mm of seam at 7.5 mm/s = 68 s)",
            "(not stated)",
            "s",
        ),
    ];
    let mut rows: Vec<ClaimRow> = spec
        .iter()
        .enumerate()
        .map(|(i, (key, claim, paper_value, unit))| ClaimRow {
            key,
            claim,
            paper_value,
            unit,
            ours_paper: cols[0][i],
            ours_tuned: cols[1][i],
        })
        .collect();
    rows.push(ClaimRow {
        key: "turn_backward_difference",
        claim: "Turning law (47) with K_D = 100 as a backward difference at 0.01 s: time to abs(phi_dot) > 1 rad/s",
        paper_value: "(implied stable)",
        unit: "s",
        ours_paper: diverged_at,
        ours_tuned: f64::NAN,
    });
    Ok(rows)
}
