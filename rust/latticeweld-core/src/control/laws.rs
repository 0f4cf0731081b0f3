//! The control laws the supervisor switches between: the torch slider (29)–(31), straight
//! locomotion by input–output decoupling (32)–(42), turning by angular velocity (43)–(47),
//! and the tuned variants' blend at the apex.

use super::*;

impl AnalyticController {
    /// Torch slider, eqs (29)–(31). The error is e_s = x_s − x_s^d: with the printed
    /// e_s = x_s^d − x_s and eqs (22)–(23) the loop has positive feedback.
    pub(super) fn slider_input(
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
    pub(super) fn apex_blend(&self, v_ref: f64, phi_p: f64, phi_dot: f64) -> Option<ApexBlend> {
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
    pub(super) fn straight(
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
            (Variant::Tuned | Variant::TunedBand, None) if self.supervisor.corners > 0 => {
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
    pub(super) fn turning(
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
