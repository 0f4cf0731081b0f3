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

mod claims;

pub use claims::{claims, ClaimRow, ClaimSpec, CLAIMS};

pub use crate::params::table2::{TURN_OFFSET, V_REF};

/// Columns of a run, SI units: the state and inputs first, then the seam quantities.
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

crate::closed_set! {
    /// The paper's two simulations (§4).
    pub enum Scenario("scenario") {
        Straight = "straight",
        Turning = "turning",
    }
}

impl Scenario {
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
            x[idx::X_C] = TURN_OFFSET;
            x[idx::PHI] = FRAC_PI_2;
            x[idx::X_TS] = 0.175;
            let p0_y = -p.d * heading_dir(FRAC_PI_2)[1];
            (
                x,
                Cell::new(0.0, 2.0, -1.0, p0_y + TURN_OFFSET).unwrap(),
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
