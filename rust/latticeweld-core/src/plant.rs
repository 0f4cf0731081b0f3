//! The plant of §2: Lagrange dynamics under the nonholonomic constraints (1)–(19),
//! the torch slider (21)–(22), and the augmented state (24), integrated by RK4.
//!
//! State order (the paper's x_1..x_9 of eq 24):
//! `[x_c, y_c, phi, theta_r, theta_l, dtheta_r, dtheta_l, x_ts, dx_ts]`, SI units.
//! x_s and v_weld (x_10, x_11 of eq 24) are algebraic functions of this state and the
//! cell geometry (see `geometry`), so they are computed, not integrated.

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use crate::error::{check_finite, Error, Result};
use crate::params::RobotParams;

pub const STATE_DIM: usize = 9;
pub type State = [f64; STATE_DIM];
pub type Matrix5 = SMatrix<f64, 5, 5>;
pub type Vector5 = SVector<f64, 5>;
pub type Matrix5x2 = SMatrix<f64, 5, 2>;
pub type Matrix3x5 = SMatrix<f64, 3, 5>;

/// Indices into [`State`].
pub mod idx {
    pub const X_C: usize = 0;
    pub const Y_C: usize = 1;
    pub const PHI: usize = 2;
    pub const TH_R: usize = 3;
    pub const TH_L: usize = 4;
    pub const DTH_R: usize = 5;
    pub const DTH_L: usize = 6;
    pub const X_TS: usize = 7;
    pub const DX_TS: usize = 8;
}

/// The robot's equations of motion for one parameter set. Cheap to copy.
#[derive(Clone, Debug)]
pub struct Plant {
    /// Read-only after [`Plant::new`]: the constants below are derived from it once.
    pub params: RobotParams,
    /// m = m_c + 2 m_w (eq 6).
    mass: f64,
    /// I = I_c + 2 m_w (b^2 + d^2) + 2 I_m (eq 6).
    inertia: f64,
    /// c = r_w / (2b) (eq 14).
    c: f64,
    /// (S^T M S)^-1, which does not depend on q (checked in tests).
    reduced_inertia_inv: Matrix2<f64>,
    /// c b (m_w d − m d) and c (m d − m_w d) of the closed-form bias, rounded as the
    /// per-call expressions were (so trajectories are unchanged).
    bias_yaw: f64,
    bias_cross: f64,
    /// D_m = (D + c_f r_p²)/J and C_m = r_p/J of eq (22): two divisions per RK4 stage saved.
    slider_damping: f64,
    slider_gain: f64,
}

/// Below this forward speed the magnet sticks, m/s (0.1 mm/s).
pub const MAGNET_STICK_SPEED: f64 = 1e-4;
/// Time constant with which a sticking magnet brings P0 to rest, s.
pub const MAGNET_STICK_TIME: f64 = 0.05;

impl Plant {
    pub fn new(params: RobotParams) -> Result<Self> {
        params.validate()?;
        let (mass, c) = (params.total_mass(), params.r_w / (2.0 * params.b));
        let (k, md) = (params.m_w * params.d, mass * params.d);
        let p = &params;
        let mut plant = Self {
            mass,
            inertia: params.total_inertia(),
            c,
            bias_yaw: c * p.b * (k - md),
            bias_cross: c * (md - k),
            slider_damping: (p.d_slider + p.slider_friction * p.r_p * p.r_p) / p.j_slider,
            slider_gain: p.r_p / p.j_slider,
            reduced_inertia_inv: Matrix2::identity(),
            params,
        };
        plant.reduced_inertia_inv = plant.reduced_inertia(0.0).try_inverse().ok_or_else(|| {
            Error::invalid(
                "params",
                "singular S^T M S",
                "parameters giving a positive-definite reduced inertia",
            )
        })?;
        Ok(plant)
    }

    pub fn c(&self) -> f64 {
        self.c
    }

    /// M(q) of eq (13), the Hessian of the kinetic energy (6) in q̇.
    pub fn mass_matrix(&self, phi: f64) -> Matrix5 {
        let (s, co) = phi.sin_cos();
        let k = self.params.m_w * self.params.d;
        let (m, i, iw) = (self.mass, self.inertia, self.params.i_w);
        #[rustfmt::skip]
        let mm = Matrix5::new(
            m,      0.0,     k * s,  0.0, 0.0,
            0.0,    m,      -k * co, 0.0, 0.0,
            k * s, -k * co,  i,      0.0, 0.0,
            0.0,    0.0,     0.0,    iw,  0.0,
            0.0,    0.0,     0.0,    0.0, iw,
        );
        mm
    }

    /// V(q, q̇) of eq (13).
    pub fn velocity_terms(&self, phi: f64, phi_dot: f64) -> Vector5 {
        let (s, co) = phi.sin_cos();
        let k = self.params.m_w * self.params.d * phi_dot * phi_dot;
        Vector5::new(k * co, k * s, 0.0, 0.0, 0.0)
    }

    /// A(q) of eq (5): rows are constraints (2), (3), (4) written as A q̇ = 0, rows 2–3
    /// with the paper's sign (its printed last row is [−cos φ, −sin φ, −b, r_w]), which is
    /// the sign that gives the multiplier terms of eqs (8)–(12).
    pub fn constraint_matrix(&self, phi: f64) -> Matrix3x5 {
        self.constraint_matrix_of(phi.sin_cos())
    }

    fn constraint_matrix_of(&self, (s, co): (f64, f64)) -> Matrix3x5 {
        let RobotParams { b, d, r_w, .. } = self.params;
        #[rustfmt::skip]
        let a = Matrix3x5::new(
            -s,   co, -d,  0.0, 0.0,
            -co, -s,  -b,  r_w, 0.0,
            -co, -s,   b,  0.0, r_w,
        );
        a
    }

    /// S(q) of eq (14), the null space of A(q), with η = [θ̇_r, θ̇_l].
    pub fn null_space(&self, phi: f64) -> Matrix5x2 {
        self.null_space_of(phi.sin_cos())
    }

    fn null_space_of(&self, (s, co): (f64, f64)) -> Matrix5x2 {
        let RobotParams { b, d, .. } = self.params;
        let c = self.c;
        #[rustfmt::skip]
        let sm = Matrix5x2::new(
            c * (b * co - d * s), c * (b * co + d * s),
            c * (b * s + d * co), c * (b * s - d * co),
            c,                   -c,
            1.0,                  0.0,
            0.0,                  1.0,
        );
        sm
    }

    /// Ṡ(q) = ∂S/∂φ · φ̇ (the dot that the printed eq 18 drops).
    pub fn null_space_dot(&self, phi: f64, phi_dot: f64) -> Matrix5x2 {
        let (s, co) = phi.sin_cos();
        let RobotParams { b, d, .. } = self.params;
        let k = self.c * phi_dot;
        #[rustfmt::skip]
        let sd = Matrix5x2::new(
            k * (-b * s - d * co), k * (-b * s + d * co),
            k * (b * co - d * s),  k * (b * co + d * s),
            0.0, 0.0,
            0.0, 0.0,
            0.0, 0.0,
        );
        sd
    }

    /// φ̇ = c (θ̇_r − θ̇_l), from the third row of S.
    pub fn yaw_rate(&self, eta: [f64; 2]) -> f64 {
        self.c * (eta[0] - eta[1])
    }

    /// Forward speed v_c = r_w (θ̇_r + θ̇_l) / 2 (eq 34).
    pub fn forward_speed(&self, eta: [f64; 2]) -> f64 {
        0.5 * self.params.r_w * (eta[0] + eta[1])
    }

    /// Reduced inertia S^T M S of eq (18).
    pub fn reduced_inertia(&self, phi: f64) -> Matrix2<f64> {
        let s = self.null_space(phi);
        s.transpose() * self.mass_matrix(phi) * s
    }

    /// Reduced bias S^T M Ṡ η + S^T V of eqs (18)–(19).
    pub fn reduced_bias(&self, phi: f64, eta: [f64; 2]) -> Vector2<f64> {
        let eta_v = Vector2::new(eta[0], eta[1]);
        let phi_dot = self.yaw_rate(eta);
        let s = self.null_space(phi);
        let sd = self.null_space_dot(phi, phi_dot);
        s.transpose() * (self.mass_matrix(phi) * sd * eta_v + self.velocity_terms(phi, phi_dot))
    }

    /// S^T M Ṡ η + S^T V in closed form (derived in docs/model.md):
    /// c b (m_w d − m d) φ̇² [1, 1] + c (m d − m_w d) φ̇ v [1, −1]. Equal to
    /// [`Plant::reduced_bias`] (tested); this is the form the integrator uses.
    pub fn reduced_bias_closed_form(&self, eta: [f64; 2]) -> [f64; 2] {
        let phi_dot = self.yaw_rate(eta);
        let v = self.forward_speed(eta);
        let common = self.bias_yaw * phi_dot * phi_dot;
        let diff = self.bias_cross * phi_dot * v;
        [common + diff, common - diff]
    }

    /// η̇ from the reduced dynamics (19) for wheel torques τ_p, with the optional
    /// viscous axle friction of the disturbance option and the magnet's hold.
    pub fn wheel_acceleration(&self, _phi: f64, eta: [f64; 2], tau_p: [f64; 2]) -> [f64; 2] {
        let f = self.params.wheel_friction;
        let bias = self.reduced_bias_closed_form(eta);
        let rhs = Vector2::new(
            tau_p[0] - f * eta[0] - bias[0],
            tau_p[1] - f * eta[1] - bias[1],
        );
        let acc = self.reduced_inertia_inv * rhs;
        if self.params.magnet_hold > 0.0 {
            let hold = self.magnet_force(eta, [acc[0], acc[1]]);
            // A force F along the heading at P0 does work F δv, v = r_w (θ̇_r + θ̇_l)/2: the
            // generalised force is r_w/2 F on each wheel.
            let g = self.reduced_inertia_inv
                * Vector2::new(0.5 * self.params.r_w, 0.5 * self.params.r_w);
            return [acc[0] + g[0] * hold, acc[1] + g[1] * hold];
        }
        [acc[0], acc[1]]
    }

    /// The magnet's force on P0 along the heading, N (Karnopp's stick–slip friction): inside
    /// the stick band |v| < MAGNET_STICK_SPEED it is the force that stops P0 (bringing v to 0
    /// with time constant MAGNET_STICK_TIME), capped at ±magnet_hold and never along v (so it
    /// only dissipates); outside it slides at −magnet_hold sign(v). `acc_free` is η̇ without
    /// the magnet.
    pub fn magnet_force(&self, eta: [f64; 2], acc_free: [f64; 2]) -> f64 {
        let p = &self.params;
        let v = self.forward_speed(eta);
        if v.abs() >= MAGNET_STICK_SPEED {
            return -p.magnet_hold * v.signum();
        }
        let half = 0.5 * p.r_w;
        let v_dot_free = half * (acc_free[0] + acc_free[1]);
        // dv̇/dF = (r_w/2)² 1ᵀ (SᵀMS)⁻¹ 1: the common-mode mobility.
        let m = &self.reduced_inertia_inv;
        let mobility = half * half * (m[(0, 0)] + m[(0, 1)] + m[(1, 0)] + m[(1, 1)]);
        let needed = -(v_dot_free + v / MAGNET_STICK_TIME) / mobility;
        if needed * v > 0.0 {
            // Friction never pushes P0 along its motion: the free dynamics slow it already.
            return 0.0;
        }
        needed.clamp(-p.magnet_hold, p.magnet_hold)
    }

    /// ẍ_ts of eq (22): ẍ_ts = −D_m ẋ_ts + C_m τ_s, D_m = D/J, C_m = r_p/J, with the optional
    /// rack friction (force c_f ẋ_ts at the pinion radius) of the disturbance option.
    pub fn slider_acceleration(&self, dx_ts: f64, tau_s: f64) -> f64 {
        -self.slider_damping * dx_ts + self.slider_gain * tau_s
    }

    /// Time derivative of the augmented state (eq 24) under torques τ = [τ_r, τ_l, τ_s].
    pub fn derivative(&self, x: &State, tau: &[f64; 3]) -> State {
        self.derivative_at(x, tau, x[idx::PHI].sin_cos())
    }

    /// [`Plant::derivative`] with (sin φ, cos φ) of `x` already known.
    fn derivative_at(&self, x: &State, tau: &[f64; 3], (s, co): (f64, f64)) -> State {
        let phi = x[idx::PHI];
        let eta = [x[idx::DTH_R], x[idx::DTH_L]];
        // q̇ = S(q) η (eq 15), written out: Pc moves with v along h and d φ̇ across it.
        let v = self.forward_speed(eta);
        let phi_dot = self.yaw_rate(eta);
        let d = self.params.d;
        let eta_dot = self.wheel_acceleration(phi, eta, [tau[0], tau[1]]);
        [
            v * co - d * phi_dot * s,
            v * s + d * phi_dot * co,
            phi_dot,
            eta[0],
            eta[1],
            eta_dot[0],
            eta_dot[1],
            x[idx::DX_TS],
            self.slider_acceleration(x[idx::DX_TS], tau[2]),
        ]
    }

    /// One classical RK4 step of length `dt` with τ held constant (zero-order hold).
    pub fn rk4_step(&self, x: &mut State, tau: &[f64; 3], dt: f64) {
        self.rk4_step_at(x, tau, dt, x[idx::PHI].sin_cos());
    }

    /// [`Plant::rk4_step`] with (sin φ, cos φ) of the start state already known: the env
    /// computes them after every substep for its geometry, and the next substep starts there.
    pub fn rk4_step_at(&self, x: &mut State, tau: &[f64; 3], dt: f64, sin_cos: (f64, f64)) {
        let k1 = self.derivative_at(x, tau, sin_cos);
        let k2 = self.derivative(&axpy(x, 0.5 * dt, &k1), tau);
        let k3 = self.derivative(&axpy(x, 0.5 * dt, &k2), tau);
        let k4 = self.derivative(&axpy(x, dt, &k3), tau);
        for i in 0..STATE_DIM {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }

    /// Generalised velocity q̇ = S(q) η (eq 15).
    pub fn q_dot(&self, x: &State) -> Vector5 {
        self.null_space(x[idx::PHI]) * Vector2::new(x[idx::DTH_R], x[idx::DTH_L])
    }

    /// Kinetic energy (6) of the platform plus the slider rotor's ½ J θ̇_sm², J.
    pub fn kinetic_energy(&self, x: &State) -> f64 {
        let qd = self.q_dot(x);
        let platform = kinetic_energy_eq6(&self.params, x[idx::PHI], &qd);
        let omega_sm = x[idx::DX_TS] / self.params.r_p;
        platform + 0.5 * self.params.j_slider * omega_sm * omega_sm
    }

    /// The computed-torque law (25): τ_p = S^T M Ṡ η + S^T V + (S^T M S) u_p, which makes
    /// η̇ = u_p on this plant (S^T E = I).
    pub fn computed_torque(&self, phi: f64, eta: [f64; 2], u_p: [f64; 2]) -> [f64; 2] {
        let t =
            self.reduced_bias(phi, eta) + self.reduced_inertia(phi) * Vector2::new(u_p[0], u_p[1]);
        [t[0], t[1]]
    }

    /// Max |A(q) q̇| over the three constraints (2)–(4), in m/s.
    pub fn constraint_residual(&self, x: &State) -> f64 {
        self.constraint_residual_at(x, x[idx::PHI].sin_cos())
    }

    /// [`Plant::constraint_residual`] with (sin φ, cos φ) of `x` already known.
    pub fn constraint_residual_at(&self, x: &State, sin_cos: (f64, f64)) -> f64 {
        let q_dot = self.null_space_of(sin_cos) * Vector2::new(x[idx::DTH_R], x[idx::DTH_L]);
        (self.constraint_matrix_of(sin_cos) * q_dot).amax()
    }
}

/// The kinetic energy exactly as printed in eq (6), for q̇ = [ẋ_c, ẏ_c, φ̇, θ̇_r, θ̇_l].
/// Written out term by term, independent of M(q), so tests can check (13) against (6).
pub fn kinetic_energy_eq6(p: &RobotParams, phi: f64, qd: &Vector5) -> f64 {
    let (xd, yd, phid, thr, thl) = (qd[0], qd[1], qd[2], qd[3], qd[4]);
    let (s, c) = phi.sin_cos();
    0.5 * p.total_mass() * (xd * xd + yd * yd)
        + p.m_w * p.d * phid * (xd * s - yd * c)
        + 0.5 * p.i_w * (thr * thr + thl * thl)
        + 0.5 * p.total_inertia() * phid * phid
}

fn axpy(x: &State, h: f64, k: &State) -> State {
    let mut out = *x;
    for i in 0..STATE_DIM {
        out[i] += h * k[i];
    }
    out
}

/// Checks a state vector supplied by a user: length 9 and finite entries.
pub fn state_from_slice(values: &[f64]) -> Result<State> {
    if values.len() != STATE_DIM {
        return Err(Error::shape(
            "state",
            "9 values [x_c, y_c, phi, th_r, th_l, dth_r, dth_l, x_ts, dx_ts]",
            format!("{} values", values.len()),
        ));
    }
    check_finite("state", values)?;
    let mut x = [0.0; STATE_DIM];
    x.copy_from_slice(values);
    Ok(x)
}

/// Checks a torque vector supplied by a user: length 3 and finite entries.
pub fn torque_from_slice(values: &[f64]) -> Result<[f64; 3]> {
    if values.len() != 3 {
        return Err(Error::shape(
            "tau",
            "3 values [tau_r, tau_l, tau_s]",
            format!("{} values", values.len()),
        ));
    }
    check_finite("tau", values)?;
    Ok([values[0], values[1], values[2]])
}

/// Checks an integration step: finite and in (0, 1] s.
pub fn check_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 && dt <= 1.0 {
        Ok(())
    } else {
        Err(Error::invalid("dt", dt, "(0, 1] s"))
    }
}
