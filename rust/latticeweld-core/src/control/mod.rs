//! The paper's controllers (§3) and a tuned analytic baseline, acting on measured
//! signals only ([`Measured`]): the torch-slider PID (29)–(31), straight locomotion by
//! input–output decoupling (32)–(42) over the computed-torque law (25), turning by
//! angular velocity (43)–(47), and the Fig. 4 supervisor that switches between them.
//!
//! Controllers work in the "paper frame" of the current seam: the wall at X = 0, welding
//! towards +Y, so the heading there is φ_p = ψ_k + π/2 (ψ_k: heading relative to seam k).

use std::f64::consts::FRAC_PI_2;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::params::RobotParams;
use crate::plant::Plant;
use crate::sensors::{heading_to_seam, Measured};
use crate::supervisor::{Supervisor, Transition};

mod laws;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Phase {
    #[default]
    Straight = 0,
    Turning = 1,
}

crate::closed_set! {
    /// How the turning law's derivative K_D ė_a (eq 47) is realised.
    pub enum TurnDerivative("turn_derivative") {
        /// ė_a = φ̈_ref − φ̈ taken in continuous time; with η̇ = u_p the law is implicit in u_p
        /// and solved exactly: w = (K_P e_a + K_D φ̈_ref) / (1 + 2 c K_D). Our default reading.
        Implicit = "implicit",
        /// ė_a as a backward difference over the control period, as a sampled controller
        /// would compute it literally. Unstable with Table 2's K_D = 100 at ΔT = 0.01 s.
        BackwardDifference = "backward_difference",
    }
}

crate::closed_set! {
    /// Which analytic controller.
    pub enum Variant("variant") {
        /// The paper's laws and Table 2 gains, with the sign fixes documented in docs/model.md.
        Paper = "paper",
        /// Geometric slider feed-forward, measured turning radius, faster loops.
        Tuned = "tuned",
        /// Tuned, with the turning law on the turning offset measured at the start of the turn
        /// instead of the radius measured every step: the yaw rate that keeps the weld speed at
        /// v_ref (eq 44 and its second half), so the slider alone takes the apex.
        TunedBand = "tuned_band",
    }
}

/// What an [`AnalyticController`] changes while it runs (its gains and model are fixed).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerState {
    supervisor: Supervisor,
    slider_integral: f64,
    prev_slider_error: Option<f64>,
    prev_turn_error: Option<f64>,
    /// The turning offset the controller uses (a job setting: the env's prior is told it).
    x0: f64,
    line_offset: Option<f64>,
}

/// Gains and references (Table 2 defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct Gains {
    pub slider_kp: f64,
    pub slider_ki: f64,
    pub slider_kd: f64,
    pub straight_kp: f64,
    pub straight_kd: f64,
    pub turn_kp: f64,
    pub turn_kd: f64,
    /// x_s^d of Table 2, m.
    pub x_s_ref: f64,
    /// Distance of P0's path from the wall (the straight line x = 255 mm and the turning
    /// point), m.
    pub x0: f64,
    pub turn_derivative: TurnDerivative,
}

impl Default for Gains {
    fn default() -> Self {
        Self {
            slider_kp: 1700.0,
            slider_ki: 0.1,
            slider_kd: 690.0,
            straight_kp: 2.5,
            straight_kd: 2.95,
            turn_kp: 10.0,
            turn_kd: 100.0,
            x_s_ref: crate::params::table2::X_S_REF,
            x0: crate::params::table2::TURN_OFFSET,
            turn_derivative: TurnDerivative::Implicit,
        }
    }
}

/// Tuned-baseline constants: slider loop ω = 3 rad/s, ζ = 1; yaw-rate loop 3 s⁻¹;
/// speed loop 2 s⁻¹; forward-speed hold in the turn 1 s⁻¹.
const TUNED_SLIDER_OMEGA: f64 = 3.0;
/// The share of the slider's acceleration limit C_m τ_s,max (eq 22) the band-holding
/// variant plans its corner blend with; the rest is the feedback loop's.
const APEX_BLEND_ACCEL_SHARE: f64 = 0.45;
const TUNED_YAW_RATE_GAIN: f64 = 3.0;
const TUNED_SPEED_GAIN: f64 = 2.0;
const SPEED_HOLD_GAIN: f64 = 1.0;
/// After a turn the tuned straight law starts its line where Pc is and moves it to x0 with
/// this time constant, s: at walking speed the decoupling law could only correct a P0 offset
/// by spinning about P0 (Pc is d ahead of it), which sweeps the tip along the seam.
const TUNED_LINE_TIME: f64 = 10.0;

/// The slider's reference through the apex: how much shorter than the ray distance R, at
/// what rate and acceleration (m, m/s, m/s²).
#[derive(Clone, Copy, Debug)]
struct ApexBlend {
    offset: f64,
    rate: f64,
    accel: f64,
}

/// The slider input limit τ_s,max the envs apply by default (paper units of eq 21).
pub const SLIDER_INPUT_MAX: f64 = 400.0;

/// One control decision.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Command {
    /// [τ_r, τ_l, τ_s]: wheel torques (N m) from eq (25) and slider input τ_s = u_s (eq 26).
    pub tau: [f64; 3],
    /// u_p: commanded wheel accelerations [θ̈_r, θ̈_l], rad/s².
    pub u_p: [f64; 2],
    /// The supervisor's phase after this decision.
    pub phase: Phase,
    /// The yaw-rate reference in the turn (eq 44 and its second half), rad/s; 0 when straight.
    pub phi_dot_ref: f64,
}

/// The analytic controller with its internal state (integrator, previous errors, phase).
#[derive(Clone, Debug)]
pub struct AnalyticController {
    pub variant: Variant,
    pub gains: Gains,
    /// The nominal model the controller believes in (for eq 25 and the decoupling matrix).
    model: Plant,
    dt: f64,
    initial_phase: Phase,
    /// The Fig. 4 supervisor: the phase, and the seam being welded.
    supervisor: Supervisor,
    slider_integral: f64,
    prev_slider_error: Option<f64>,
    prev_turn_error: Option<f64>,
    /// The tuned straight law's line (Pc's distance from the wall) after a turn; None: x0.
    line_offset: Option<f64>,
    /// τ_s,max, for the band-holding variant's apex blend.
    pub slider_limit: f64,
}

impl AnalyticController {
    pub fn new(
        variant: Variant,
        gains: Gains,
        model: RobotParams,
        dt: f64,
        initial_phase: Phase,
    ) -> Result<Self> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::invalid("control_dt", dt, "(0, inf) s"));
        }
        Ok(Self {
            variant,
            gains,
            model: Plant::new(model)?,
            dt,
            initial_phase,
            supervisor: Supervisor::new(initial_phase == Phase::Turning),
            slider_integral: 0.0,
            prev_slider_error: None,
            prev_turn_error: None,
            line_offset: None,
            slider_limit: SLIDER_INPUT_MAX,
        })
    }

    pub fn paper(dt: f64, initial_phase: Phase) -> Self {
        Self::new(
            Variant::Paper,
            Gains::default(),
            RobotParams::default(),
            dt,
            initial_phase,
        )
        .expect("defaults are valid")
    }

    pub fn tuned(dt: f64, initial_phase: Phase) -> Self {
        Self::new(
            Variant::Tuned,
            Gains::default(),
            RobotParams::default(),
            dt,
            initial_phase,
        )
        .expect("defaults are valid")
    }

    pub fn reset(&mut self) {
        self.supervisor = Supervisor::new(self.initial_phase == Phase::Turning);
        self.slider_integral = 0.0;
        self.prev_slider_error = None;
        self.prev_turn_error = None;
        self.line_offset = None;
    }

    pub fn phase(&self) -> Phase {
        if self.supervisor.turning {
            Phase::Turning
        } else {
            Phase::Straight
        }
    }

    /// The controller's internal state, for snapshots.
    pub fn state(&self) -> ControllerState {
        ControllerState {
            supervisor: self.supervisor,
            slider_integral: self.slider_integral,
            prev_slider_error: self.prev_slider_error,
            prev_turn_error: self.prev_turn_error,
            x0: self.gains.x0,
            line_offset: self.line_offset,
        }
    }

    /// Restores [`AnalyticController::state`]; refused, with nothing changed, unless finite.
    pub fn set_state(&mut self, s: ControllerState) -> Result<()> {
        let optional = [s.prev_slider_error, s.prev_turn_error, s.line_offset];
        let values: Vec<f64> = [s.slider_integral, s.x0]
            .into_iter()
            .chain(optional.into_iter().flatten())
            .collect();
        crate::error::check_finite("controller state", &values)?;
        self.supervisor = s.supervisor;
        self.slider_integral = s.slider_integral;
        self.prev_slider_error = s.prev_slider_error;
        self.prev_turn_error = s.prev_turn_error;
        self.gains.x0 = s.x0;
        self.line_offset = s.line_offset;
        Ok(())
    }

    /// One control step from measurements.
    pub fn act(&mut self, m: &Measured) -> Command {
        let sensor_offset = self.model.params.a;
        let c = self.model.c();
        let eta = [m.dtheta_r, m.dtheta_l];
        let phi_dot = self.model.yaw_rate(eta);
        let v = self.model.forward_speed(eta);

        // Fig. 4 supervisor: the proximity sensor marks the turning point; the turn ends
        // when the heading has come round to the next seam.
        let mut phi_p = heading_to_seam(m.heading, self.supervisor.corners) + FRAC_PI_2;
        match self
            .supervisor
            .update(m.prox, m.heading, self.gains.x0 - sensor_offset)
        {
            Transition::TurnStarted => self.prev_turn_error = None,
            Transition::TurnEnded => {
                self.line_offset = None;
                phi_p += FRAC_PI_2;
            }
            Transition::Stay => {}
        }
        let phase = self.phase();
        // Heading relative to the seam the slider ray meets: the current seam, or in the
        // second half of a turn (φ_p < 45°) the next one.
        let psi = if phi_p >= std::f64::consts::FRAC_PI_4 {
            phi_p - FRAC_PI_2
        } else {
            phi_p
        };
        // Slider-axis distance to that wall and P0's distance from it, from the seam sensor.
        let ray = m.x_ts + m.x_s;
        let wall_distance = ray * psi.cos();

        let blend = match (self.variant, phase) {
            (Variant::TunedBand, Phase::Turning) => self.apex_blend(m.v_ref, phi_p, phi_dot),
            _ => None,
        };
        let u_s = self.slider_input(m, psi, ray, phi_dot, v, blend);
        let (u_p, phi_dot_ref) = match phase {
            Phase::Straight => (self.straight(m, phi_p, wall_distance, eta, phi_dot, v), 0.0),
            Phase::Turning => self.turning(m, phi_p, wall_distance, phi_dot, v, c),
        };
        let tau_p = self.model.computed_torque(phi_p, eta, u_p);
        Command {
            tau: [tau_p[0], tau_p[1], u_s],
            u_p,
            phase,
            phi_dot_ref,
        }
    }
}
