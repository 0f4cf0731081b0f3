//! The paper's controllers (§3) and a tuned analytic baseline, acting on measured
//! signals only ([`Measured`]): the torch-slider PID (29)–(31), straight locomotion by
//! input–output decoupling (32)–(42) over the computed-torque law (25), turning by
//! angular velocity (43)–(47), and the Fig. 4 supervisor that switches between them.
//!
//! Controllers work in the "paper frame" of the current seam: the wall at X = 0, welding
//! towards +Y, so the heading there is φ_p = ψ_k + π/2 (ψ_k: heading relative to seam k).

use std::f64::consts::FRAC_PI_2;

use crate::error::{Error, Result};
use crate::params::RobotParams;
use crate::plant::Plant;
use crate::sensors::{heading_to_seam, Measured};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Phase {
    #[default]
    Straight = 0,
    Turning = 1,
}

/// How the turning law's derivative K_D ė_a (eq 47) is realised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TurnDerivative {
    /// ė_a = φ̈_ref − φ̈ taken in continuous time; with η̇ = u_p the law is implicit in u_p
    /// and solved exactly: w = (K_P e_a + K_D φ̈_ref) / (1 + 2 c K_D). Our default reading.
    Implicit,
    /// ė_a as a backward difference over the control period, as a sampled controller
    /// would compute it literally. Unstable with Table 2's K_D = 100 at ΔT = 0.01 s.
    BackwardDifference,
}

impl TurnDerivative {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "implicit" => Ok(Self::Implicit),
            "backward_difference" => Ok(Self::BackwardDifference),
            _ => Err(Error::invalid(
                "turn_derivative",
                format!("'{name}'"),
                "'implicit' or 'backward_difference'",
            )),
        }
    }
}

/// Which analytic controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// The paper's laws and Table 2 gains, with the sign fixes documented in docs/model.md.
    Paper,
    /// Geometric slider feed-forward, measured turning radius, faster loops.
    Tuned,
    /// Tuned, with the turning law on the turning offset measured at the start of the turn
    /// instead of the radius measured every step: the yaw rate that keeps the weld speed at
    /// v_ref (eq 44 and its second half), so the slider alone takes the apex.
    TunedBand,
}

impl Variant {
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "paper" => Ok(Self::Paper),
            "tuned" => Ok(Self::Tuned),
            "tuned_band" => Ok(Self::TunedBand),
            _ => Err(Error::invalid(
                "variant",
                format!("'{name}'"),
                "'paper', 'tuned' or 'tuned_band'",
            )),
        }
    }
}

/// Words of [`AnalyticController::state_words`].
pub const CONTROLLER_WORDS: usize = 10;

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
            x_s_ref: 0.08,
            x0: 0.255,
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
    phase: Phase,
    seam: i32,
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
            phase: initial_phase,
            seam: 0,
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
        self.phase = self.initial_phase;
        self.seam = 0;
        self.slider_integral = 0.0;
        self.prev_slider_error = None;
        self.prev_turn_error = None;
        self.line_offset = None;
    }

    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The controller's internal state as finite f64 words, for snapshots: each optional
    /// value as a presence flag (0 or 1) and the value (0 when absent).
    pub fn state_words(&self) -> [f64; CONTROLLER_WORDS] {
        let opt = |v: Option<f64>| [v.is_some() as u8 as f64, v.unwrap_or(0.0)];
        let [a, b] = opt(self.prev_slider_error);
        let [c, d] = opt(self.prev_turn_error);
        let [e, f] = opt(self.line_offset);
        [
            self.phase as u8 as f64,
            self.seam as f64,
            self.slider_integral,
            a,
            b,
            c,
            d,
            self.gains.x0,
            e,
            f,
        ]
    }

    pub fn set_state_words(&mut self, w: &[f64]) -> Result<()> {
        let flag = |v: f64| v == 0.0 || v == 1.0;
        if w.len() != CONTROLLER_WORDS
            || !flag(w[0])
            || !flag(w[3])
            || !flag(w[5])
            || !flag(w[8])
            || w.iter().any(|v| !v.is_finite())
        {
            return Err(Error::shape(
                "controller state",
                format!("{CONTROLLER_WORDS} finite words with 0/1 flags"),
                format!("{} words", w.len()),
            ));
        }
        let opt = |present: f64, v: f64| (present == 1.0).then_some(v);
        self.phase = if w[0] == 0.0 {
            Phase::Straight
        } else {
            Phase::Turning
        };
        self.seam = w[1] as i32;
        self.slider_integral = w[2];
        self.prev_slider_error = opt(w[3], w[4]);
        self.prev_turn_error = opt(w[5], w[6]);
        self.gains.x0 = w[7];
        self.line_offset = opt(w[8], w[9]);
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
        let mut phi_p = heading_to_seam(m.heading, self.seam) + FRAC_PI_2;
        match self.phase {
            Phase::Straight if m.prox <= self.gains.x0 - sensor_offset => {
                self.phase = Phase::Turning;
                self.prev_turn_error = None;
            }
            Phase::Turning if phi_p <= 0.0 => {
                self.phase = Phase::Straight;
                self.seam += 1;
                self.line_offset = None;
                phi_p += FRAC_PI_2;
            }
            _ => {}
        }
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

        let blend = match (self.variant, self.phase) {
            (Variant::TunedBand, Phase::Turning) => self.apex_blend(m.v_ref, phi_p, phi_dot),
            _ => None,
        };
        let u_s = self.slider_input(m, psi, ray, phi_dot, v, blend);
        let (u_p, phi_dot_ref) = match self.phase {
            Phase::Straight => (self.straight(m, phi_p, wall_distance, eta, phi_dot, v), 0.0),
            Phase::Turning => self.turning(m, phi_p, wall_distance, phi_dot, v, c),
        };
        let tau_p = self.model.computed_torque(phi_p, eta, u_p);
        Command {
            tau: [tau_p[0], tau_p[1], u_s],
            u_p,
            phase: self.phase,
            phi_dot_ref,
        }
    }

    /// Torch slider, eqs (29)–(31). The error is e_s = x_s − x_s^d: with the printed
    /// e_s = x_s^d − x_s and eqs (22)–(23) the loop has positive feedback.
    fn slider_input(
        &mut self,
        m: &Measured,
        psi: f64,
        ray: f64,
        phi_dot: f64,
        v: f64,
        blend: Option<ApexBlend>,
    ) -> f64 {
        let g = &self.gains;
        let e = m.x_s - g.x_s_ref;
        let de = match self.prev_slider_error {
            Some(prev) => (e - prev) / self.dt,
            None => 0.0,
        };
        self.prev_slider_error = Some(e);
        self.slider_integral += e * self.dt;
        match self.variant {
            Variant::Paper => {
                g.slider_kp * e + g.slider_ki * self.slider_integral + g.slider_kd * de
            }
            Variant::Tuned | Variant::TunedBand => {
                // Geometric feed-forward: the slider-axis wall distance R = D / cos ψ changes
                // at Ṙ = tan ψ (R φ̇ − v); track it with a critically damped loop on the
                // nominal slider model (22), inverted.
                let p = &self.model.params;
                let ray_rate = psi.tan() * (ray * phi_dot - v);
                let w = TUNED_SLIDER_OMEGA;
                let accel = match blend {
                    // Track the blend instead of R: shorter by its offset, at its rate, with
                    // its acceleration fed forward.
                    Some(b) => w * w * (e - b.offset) + 2.0 * w * (b.rate - m.dx_ts) + b.accel,
                    None => w * w * e + 2.0 * w * (ray_rate - m.dx_ts),
                };
                let d_m = p.d_slider / p.j_slider;
                let c_m = p.r_p / p.j_slider;
                (accel + d_m * m.dx_ts) / c_m
            }
        }
    }

    /// The band-holding variant's way through the apex (docs/model.md §8.4): with the yaw
    /// rate of constant weld speed, R(φ) has a kink at the diagonal where Ṙ jumps from +v/√2
    /// to −v/√2. Within ±T/2 of it (T = √2 v / a, a a share of the slider's acceleration
    /// limit), the slider follows a parabola instead, R − (v/√2)(|τ| − T/2)² / T, with τ the
    /// time to the diagonal from the measured heading and yaw rate: the bound's manoeuvre.
    fn apex_blend(&self, v_ref: f64, phi_p: f64, phi_dot: f64) -> Option<ApexBlend> {
        if phi_dot > -1e-4 {
            return None;
        }
        let p = &self.model.params;
        let a = APEX_BLEND_ACCEL_SHARE * p.r_p / p.j_slider * self.slider_limit;
        let half = std::f64::consts::FRAC_1_SQRT_2 * v_ref / a;
        let tau = (phi_p - std::f64::consts::FRAC_PI_4) / -phi_dot;
        if tau.abs() >= half {
            return None;
        }
        let k = std::f64::consts::FRAC_1_SQRT_2 * v_ref;
        let t = 2.0 * half;
        Some(ApexBlend {
            offset: k * (tau.abs() - half).powi(2) / t,
            rate: k * 2.0 * tau / t,
            accel: -k * 2.0 / t,
        })
    }

    /// Straight locomotion by input–output decoupling, eqs (32)–(42), in the paper frame:
    /// y1 = Pc's distance from the line at x0, y2 = forward speed.
    fn straight(
        &mut self,
        m: &Measured,
        phi_p: f64,
        wall_distance: f64,
        eta: [f64; 2],
        phi_dot: f64,
        v: f64,
    ) -> [f64; 2] {
        let p = &self.model.params;
        let c = self.model.c();
        let (s, co) = phi_p.sin_cos();
        let (b, d, r) = (p.b, p.d, p.r_w);
        let line = match (self.variant, self.line_offset) {
            (Variant::Tuned | Variant::TunedBand, Some(line)) => {
                let next = line + (self.gains.x0 - line) * self.dt / TUNED_LINE_TIME;
                self.line_offset = Some(next);
                next
            }
            (Variant::Tuned | Variant::TunedBand, None) if self.seam > 0 => {
                // The first straight step after a turn (the switch clears the line): start it at Pc.
                let here = wall_distance + d * co;
                self.line_offset = Some(here);
                here
            }
            _ => self.gains.x0,
        };
        let y1 = wall_distance + d * co - line;
        // J_hp1 S and d/dt(J_hp1 S) η (eqs 35–37) with P = 1, Q = 0.
        let j1 = [c * (b * co - d * s), c * (b * co + d * s)];
        let y1_dot = j1[0] * eta[0] + j1[1] * eta[1];
        let j1_dot_eta = phi_dot * c * ((-b * s - d * co) * eta[0] + (-b * s + d * co) * eta[1]);
        let e_p = -y1;
        let e_p_dot = -y1_dot;
        let e_v = m.v_ref - v;
        let v1 = self.gains.straight_kp * e_p + self.gains.straight_kd * e_p_dot;
        let v2 = match self.variant {
            Variant::Paper => e_v,
            Variant::Tuned | Variant::TunedBand => TUNED_SPEED_GAIN * e_v,
        };
        // Φ of eq (40) and u_p = Φ⁻¹ (v_p − Φ̇ η), eq (41).
        let phi_m = [[j1[0], j1[1]], [0.5 * r, 0.5 * r]];
        let rhs = [v1 - j1_dot_eta, v2];
        let det = phi_m[0][0] * phi_m[1][1] - phi_m[0][1] * phi_m[1][0];
        [
            (phi_m[1][1] * rhs[0] - phi_m[0][1] * rhs[1]) / det,
            (-phi_m[1][0] * rhs[0] + phi_m[0][0] * rhs[1]) / det,
        ]
    }

    /// Turning by angular velocity, eqs (43)–(47), both halves of the corner:
    /// φ̇_ref = −v_ref max(sin²φ_p, cos²φ_p) / x0 (eq 44 on the first wall, cos² on the
    /// second). u_p = w [1, −1] (right, left): the printed [−1, 1] has positive feedback.
    fn turning(
        &mut self,
        m: &Measured,
        phi_p: f64,
        wall_distance: f64,
        phi_dot: f64,
        v: f64,
        c: f64,
    ) -> ([f64; 2], f64) {
        let (s, co) = phi_p.sin_cos();
        let first_half = s * s >= co * co;
        let shape = if first_half { s * s } else { co * co };
        // d(shape)/dt: ±2 sin φ cos φ φ̇.
        let shape_rate = if first_half {
            2.0 * s * co * phi_dot
        } else {
            -2.0 * s * co * phi_dot
        };
        let x0 = match self.variant {
            Variant::Paper | Variant::TunedBand => self.gains.x0,
            Variant::Tuned if m.x_s < self.model.params.l_s => wall_distance.max(0.05),
            Variant::Tuned => self.gains.x0,
        };
        let phi_dot_ref = -m.v_ref * shape / x0;
        let phi_ddot_ref = -m.v_ref * shape_rate / x0;
        let e_a = phi_dot_ref - phi_dot;
        let w = match self.variant {
            Variant::Paper => match self.gains.turn_derivative {
                TurnDerivative::Implicit => {
                    (self.gains.turn_kp * e_a + self.gains.turn_kd * phi_ddot_ref)
                        / (1.0 + 2.0 * c * self.gains.turn_kd)
                }
                TurnDerivative::BackwardDifference => {
                    let de = match self.prev_turn_error {
                        Some(prev) => (e_a - prev) / self.dt,
                        None => 0.0,
                    };
                    self.gains.turn_kp * e_a + self.gains.turn_kd * de
                }
            },
            Variant::Tuned | Variant::TunedBand => {
                (phi_ddot_ref + TUNED_YAW_RATE_GAIN * e_a) / (2.0 * c)
            }
        };
        self.prev_turn_error = Some(e_a);
        // Hold the turning point: the paper assumes v = 0 (the magnet); we add a common-mode
        // term that is zero when v = 0, so the paper's turning run is unaffected.
        let hold = -SPEED_HOLD_GAIN * v / self.model.params.r_w;
        ([w + hold, -w + hold], phi_dot_ref)
    }
}
