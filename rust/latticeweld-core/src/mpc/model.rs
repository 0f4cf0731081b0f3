//! The MPC's prediction model and cost, with their exact gradient by the adjoint (reverse)
//! sweep. The model is the nominal robot under the computed-torque law (25), which makes the
//! wheel accelerations the inputs (η̇ = u_p on the nominal plant), and the slider (22):
//!
//! - P0 moves along the heading at v (constraint 2): ṗ0 = v h(φ);
//! - φ̈ = c (u_r − u_l), v̇ = r_w (u_r + u_l) / 2 (eq 14);
//! - ẍ_ts = C_m τ_s − D_m ẋ_ts (eq 22).
//!
//! State z = [p0_x, p0_y, φ, φ̇, v, x_ts, ẋ_ts]; input per block a = [a_r, a_l, a_s] in
//! [−1, 1]³ (u_r = a_r U, u_l = a_l U, τ_s = a_s τ_s,max). Each block is held over
//! `SAMPLES_PER_BLOCK` equal sub-intervals, integrated exactly for φ, φ̇, v and the slider
//! (constant accelerations) and by the midpoint rule for P0; the cost is sampled at the end
//! of every sub-interval.

use crate::geometry::Vec2;

pub const Z_DIM: usize = 7;
pub const A_DIM: usize = 3;
/// Cost samples (and integration sub-intervals) per input block.
pub const SAMPLES_PER_BLOCK: usize = 2;

pub type Z = [f64; Z_DIM];

/// Indices into the state z.
pub mod zi {
    pub const PX: usize = 0;
    pub const PY: usize = 1;
    pub const PHI: usize = 2;
    pub const OMEGA: usize = 3;
    pub const V: usize = 4;
    pub const XTS: usize = 5;
    pub const DXTS: usize = 6;
}

/// Constants of the nominal model the MPC believes in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelConstants {
    /// c = r_w / 2b (eq 14).
    pub c: f64,
    pub r_w: f64,
    /// C_m = r_p / J and D_m = D / J (eq 22).
    pub slider_gain: f64,
    pub slider_damping: f64,
    pub l_torch: f64,
    /// The wheel-acceleration box U (rad/s²) and the slider input limit τ_s,max.
    pub wheel_accel_max: f64,
    pub tau_slider_max: f64,
}

/// Cost weights, all dimensionless after scaling (errors in mm, speeds relative to v_ref).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// Tip error normal to the reference segment, per (mm)².
    pub normal: f64,
    /// Tip error along the reference segment (lag or lead), per (mm)².
    pub along: f64,
    /// Tip speed along the reference segment relative to v_ref, per (v/v_ref − 1)².
    pub speed: f64,
    /// P0's distance from the turning point, per (mm)².
    pub turning_point: f64,
    /// Inputs, per normalised input squared.
    pub effort: f64,
    /// Input changes between blocks, per normalised change squared.
    pub smoothness: f64,
    /// Slider outside its stroke margin, per (mm)².
    pub stroke: f64,
}

/// What one solve tracks: the reference along the seam at every cost sample.
#[derive(Clone, Debug, Default)]
pub struct Reference {
    /// Reference tip position, tangent and normal at every sample.
    pub point: Vec<Vec2>,
    pub tangent: Vec<Vec2>,
    pub normal: Vec<Vec2>,
    pub v_ref: f64,
    /// Where P0 must stay, if anywhere.
    pub turning_point: Option<Vec2>,
    /// The slider's allowed range [lo, hi] (the stroke less a margin), m.
    pub stroke: (f64, f64),
    /// The input applied before this solve's first block (for the smoothness term).
    pub previous_input: [f64; A_DIM],
}

const MM: f64 = 1e-3;

/// Accelerations of a normalised input, as (φ̈, v̇, τ_s).
fn accelerations(k: &ModelConstants, a: &[f64]) -> (f64, f64, f64) {
    let (ur, ul) = (a[0] * k.wheel_accel_max, a[1] * k.wheel_accel_max);
    (
        k.c * (ur - ul),
        0.5 * k.r_w * (ur + ul),
        a[2] * k.tau_slider_max,
    )
}

/// The torch tip of pose `z`: P0 + (x_ts + l_torch) u(φ) (eq 20's x_tss).
pub fn tip_of(z: &Z, l_torch: f64) -> Vec2 {
    let reach = z[zi::XTS] + l_torch;
    let (s, c) = z[zi::PHI].sin_cos();
    [z[zi::PX] - reach * s, z[zi::PY] + reach * c]
}

/// One sub-interval of length h under constant input (the forward model).
pub fn advance(k: &ModelConstants, z: &Z, a: &[f64], h: f64) -> Z {
    let (alpha, beta, tau) = accelerations(k, a);
    let gamma = k.slider_gain * tau - k.slider_damping * z[zi::DXTS];
    let phi_m = z[zi::PHI] + 0.5 * z[zi::OMEGA] * h + 0.125 * alpha * h * h;
    let v_m = z[zi::V] + 0.5 * beta * h;
    let (s, c) = phi_m.sin_cos();
    [
        z[zi::PX] + h * v_m * c,
        z[zi::PY] + h * v_m * s,
        z[zi::PHI] + z[zi::OMEGA] * h + 0.5 * alpha * h * h,
        z[zi::OMEGA] + alpha * h,
        z[zi::V] + beta * h,
        z[zi::XTS] + z[zi::DXTS] * h + 0.5 * gamma * h * h,
        z[zi::DXTS] + gamma * h,
    ]
}

/// The adjoint of [`advance`]: given λ' = ∂J/∂z', returns ∂J/∂z (through z' only) and adds
/// ∂J/∂a to `grad_a`.
fn advance_adjoint(
    k: &ModelConstants,
    z: &Z,
    h: f64,
    lam_next: &Z,
    a: &[f64],
    grad_a: &mut [f64],
) -> Z {
    let (alpha, beta, _) = accelerations(k, a);
    let phi_m = z[zi::PHI] + 0.5 * z[zi::OMEGA] * h + 0.125 * alpha * h * h;
    let v_m = z[zi::V] + 0.5 * beta * h;
    let (s, c) = phi_m.sin_cos();
    let l = lam_next;
    // ∂(px', py')/∂φ_m and /∂v_m.
    let d_phi_m = l[zi::PX] * (-h * v_m * s) + l[zi::PY] * (h * v_m * c);
    let d_v_m = l[zi::PX] * (h * c) + l[zi::PY] * (h * s);
    let d_alpha = d_phi_m * 0.125 * h * h + l[zi::PHI] * 0.5 * h * h + l[zi::OMEGA] * h;
    let d_beta = d_v_m * 0.5 * h + l[zi::V] * h;
    let d_gamma = l[zi::XTS] * 0.5 * h * h + l[zi::DXTS] * h;
    let d_tau = d_gamma * k.slider_gain;
    // α = c U (a_r − a_l), β = r_w U (a_r + a_l) / 2, τ = a_s τ_max.
    let u = k.wheel_accel_max;
    grad_a[0] += d_alpha * k.c * u + d_beta * 0.5 * k.r_w * u;
    grad_a[1] += -d_alpha * k.c * u + d_beta * 0.5 * k.r_w * u;
    grad_a[2] += d_tau * k.tau_slider_max;
    [
        l[zi::PX],
        l[zi::PY],
        d_phi_m + l[zi::PHI],
        d_phi_m * 0.5 * h + l[zi::PHI] * h + l[zi::OMEGA],
        d_v_m + l[zi::V],
        l[zi::XTS],
        l[zi::XTS] * (h - 0.5 * k.slider_damping * h * h)
            + l[zi::DXTS] * (1.0 - k.slider_damping * h),
    ]
}

/// The stage cost at one sample and its gradient in z (added to `grad`).
fn stage(
    k: &ModelConstants,
    w: &Weights,
    r: &Reference,
    j: usize,
    z: &Z,
    grad: Option<&mut Z>,
) -> f64 {
    let (s, c) = z[zi::PHI].sin_cos();
    let (h, u) = ([c, s], [-s, c]);
    let reach = z[zi::XTS] + k.l_torch;
    let tip = [z[zi::PX] + reach * u[0], z[zi::PY] + reach * u[1]];
    let (p, t, n) = (r.point[j], r.tangent[j], r.normal[j]);
    let e = [(tip[0] - p[0]) / MM, (tip[1] - p[1]) / MM];
    let e_n = e[0] * n[0] + e[1] * n[1];
    let e_t = e[0] * t[0] + e[1] * t[1];
    let along = z[zi::V] - reach * z[zi::OMEGA];
    let (ht, ut) = (h[0] * t[0] + h[1] * t[1], u[0] * t[0] + u[1] * t[1]);
    let speed = along * ht + z[zi::DXTS] * ut;
    let e_v = speed / r.v_ref - 1.0;
    let mut cost = w.normal * e_n * e_n + w.along * e_t * e_t + w.speed * e_v * e_v;
    let (lo, hi) = r.stroke;
    let over = (z[zi::XTS] - hi).max(0.0) / MM;
    let under = (lo - z[zi::XTS]).max(0.0) / MM;
    cost += w.stroke * (over * over + under * under);
    let drift = r
        .turning_point
        .map(|tp| [(z[zi::PX] - tp[0]) / MM, (z[zi::PY] - tp[1]) / MM]);
    if let Some(d) = drift {
        cost += w.turning_point * (d[0] * d[0] + d[1] * d[1]);
    }
    if let Some(g) = grad {
        // ∂cost/∂tip (per m) and ∂cost/∂speed.
        let g_tip = [
            (2.0 * w.normal * e_n * n[0] + 2.0 * w.along * e_t * t[0]) / MM,
            (2.0 * w.normal * e_n * n[1] + 2.0 * w.along * e_t * t[1]) / MM,
        ];
        let g_speed = 2.0 * w.speed * e_v / r.v_ref;
        // tip = p0 + reach u(φ), du/dφ = −h; speed = along (h·T) + ẋ_ts (u·T), dh/dφ = u.
        g[zi::PX] += g_tip[0];
        g[zi::PY] += g_tip[1];
        g[zi::PHI] += -reach * (g_tip[0] * h[0] + g_tip[1] * h[1])
            + g_speed * (along * ut - z[zi::DXTS] * ht);
        g[zi::XTS] += g_tip[0] * u[0] + g_tip[1] * u[1] - g_speed * z[zi::OMEGA] * ht;
        g[zi::OMEGA] += -g_speed * reach * ht;
        g[zi::V] += g_speed * ht;
        g[zi::DXTS] += g_speed * ut;
        g[zi::XTS] += 2.0 * w.stroke * (over - under) / MM;
        if let Some(d) = drift {
            g[zi::PX] += 2.0 * w.turning_point * d[0] / MM;
            g[zi::PY] += 2.0 * w.turning_point * d[1] / MM;
        }
    }
    cost
}

/// The input terms (effort and smoothness) and their gradient.
fn input_cost(w: &Weights, r: &Reference, a: &[f64], grad: Option<&mut [f64]>) -> f64 {
    let blocks = a.len() / A_DIM;
    let mut cost = 0.0;
    let mut g = grad;
    for b in 0..blocks {
        for i in 0..A_DIM {
            let x = a[b * A_DIM + i];
            let prev = if b == 0 {
                r.previous_input[i]
            } else {
                a[(b - 1) * A_DIM + i]
            };
            let d = x - prev;
            cost += w.effort * x * x + w.smoothness * d * d;
            if let Some(g) = g.as_deref_mut() {
                g[b * A_DIM + i] += 2.0 * w.effort * x + 2.0 * w.smoothness * d;
                if b > 0 {
                    g[(b - 1) * A_DIM + i] -= 2.0 * w.smoothness * d;
                }
            }
        }
    }
    cost
}

/// A horizon's problem: the model, weights, reference and the sample interval.
pub struct Problem<'a> {
    pub model: &'a ModelConstants,
    pub weights: &'a Weights,
    pub reference: &'a Reference,
    pub z0: Z,
    /// Length of one sub-interval (a block is `SAMPLES_PER_BLOCK` of them), s.
    pub h: f64,
}

impl Problem<'_> {
    /// The states at the end of every sub-interval (the cost samples).
    pub fn rollout(&self, a: &[f64], traj: &mut Vec<Z>) {
        traj.clear();
        let mut z = self.z0;
        for b in 0..a.len() / A_DIM {
            let ab = &a[b * A_DIM..(b + 1) * A_DIM];
            for _ in 0..SAMPLES_PER_BLOCK {
                z = advance(self.model, &z, ab, self.h);
                traj.push(z);
            }
        }
    }

    pub fn cost(&self, a: &[f64], traj: &mut Vec<Z>) -> f64 {
        self.rollout(a, traj);
        let mut cost = input_cost(self.weights, self.reference, a, None);
        for (j, z) in traj.iter().enumerate() {
            cost += stage(self.model, self.weights, self.reference, j, z, None);
        }
        cost
    }

    /// ∂cost/∂a by one forward rollout and one adjoint sweep.
    pub fn gradient(&self, a: &[f64], grad: &mut [f64], traj: &mut Vec<Z>) {
        self.rollout(a, traj);
        grad.iter_mut().for_each(|g| *g = 0.0);
        input_cost(self.weights, self.reference, a, Some(grad));
        let mut lam = [0.0; Z_DIM];
        for j in (0..traj.len()).rev() {
            stage(
                self.model,
                self.weights,
                self.reference,
                j,
                &traj[j],
                Some(&mut lam),
            );
            let z_before = if j == 0 { self.z0 } else { traj[j - 1] };
            let b = j / SAMPLES_PER_BLOCK;
            let ab = &a[b * A_DIM..(b + 1) * A_DIM];
            lam = advance_adjoint(
                self.model,
                &z_before,
                self.h,
                &lam,
                ab,
                &mut grad[b * A_DIM..(b + 1) * A_DIM],
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::RobotParams;
    use crate::plant::{idx, Plant};

    fn constants() -> ModelConstants {
        let p = RobotParams::default();
        ModelConstants {
            c: p.r_w / (2.0 * p.b),
            r_w: p.r_w,
            slider_gain: p.r_p / p.j_slider,
            slider_damping: p.d_slider / p.j_slider,
            l_torch: p.l_torch,
            wheel_accel_max: 5.0,
            tau_slider_max: 400.0,
        }
    }

    fn problem_parts(blocks: usize) -> (Weights, Reference) {
        let n = blocks * SAMPLES_PER_BLOCK;
        let w = Weights {
            normal: 1.0,
            along: 0.3,
            speed: 0.7,
            turning_point: 0.02,
            effort: 0.01,
            smoothness: 0.05,
            stroke: 3.0,
        };
        let r = Reference {
            point: (0..n)
                .map(|j| [0.001 * j as f64, 0.5 - 0.002 * j as f64])
                .collect(),
            tangent: (0..n)
                .map(|j| if j < n / 2 { [0.0, 1.0] } else { [1.0, 0.0] })
                .collect(),
            normal: (0..n)
                .map(|j| if j < n / 2 { [1.0, 0.0] } else { [0.0, 1.0] })
                .collect(),
            v_ref: 0.0075,
            turning_point: Some([0.255, 0.245]),
            stroke: (0.005, 0.18),
            previous_input: [0.1, -0.2, 0.3],
        };
        (w, r)
    }

    #[test]
    fn the_adjoint_gradient_matches_central_differences() {
        let k = constants();
        let blocks = 5;
        let (w, r) = problem_parts(blocks);
        let prob = Problem {
            model: &k,
            weights: &w,
            reference: &r,
            // Slider beyond its upper margin, so that the stroke term is active.
            z0: [0.26, 0.24, 1.2, -0.03, 0.004, 0.185, 0.003],
            h: 0.05,
        };
        let a: Vec<f64> = (0..blocks * A_DIM)
            .map(|i| ((i as f64) * 0.77).sin() * 0.6)
            .collect();
        let mut g = vec![0.0; a.len()];
        let mut traj = Vec::new();
        prob.gradient(&a, &mut g, &mut traj);
        for i in 0..a.len() {
            let eps = 1e-6;
            let (mut up, mut down) = (a.clone(), a.clone());
            up[i] += eps;
            down[i] -= eps;
            let fd = (prob.cost(&up, &mut traj) - prob.cost(&down, &mut traj)) / (2.0 * eps);
            let tol = 1e-5 * fd.abs().max(1.0);
            assert!(
                (g[i] - fd).abs() < tol,
                "input {i}: adjoint {} fd {fd}",
                g[i]
            );
        }
    }

    #[test]
    fn the_model_agrees_with_the_full_plant_under_computed_torque() {
        // A second formulation: the full reduced dynamics (19) with RK4 at 1 ms under the
        // computed torque (25) for the same wheel accelerations, and the slider (22).
        let p = RobotParams::default();
        let plant = Plant::new(p.clone()).unwrap();
        let k = constants();
        let a = [0.3, -0.5, 0.2];
        let mut x = [0.0; 9];
        x[idx::PHI] = 1.3;
        x[idx::X_C] = 0.255 + p.d * 1.3f64.cos();
        x[idx::Y_C] = 0.245 + p.d * 1.3f64.sin();
        x[idx::DTH_R] = 0.2;
        x[idx::DTH_L] = 0.1;
        x[idx::X_TS] = 0.17;
        x[idx::DX_TS] = 0.002;
        let eta = [x[idx::DTH_R], x[idx::DTH_L]];
        let mut z = [
            0.255,
            0.245,
            1.3,
            plant.yaw_rate(eta),
            plant.forward_speed(eta),
            0.17,
            0.002,
        ];
        let u_p = [a[0] * k.wheel_accel_max, a[1] * k.wheel_accel_max];
        for _ in 0..100 {
            let eta = [x[idx::DTH_R], x[idx::DTH_L]];
            let t = plant.computed_torque(x[idx::PHI], eta, u_p);
            plant.rk4_step(&mut x, &[t[0], t[1], a[2] * k.tau_slider_max], 0.001);
        }
        for _ in 0..2 {
            z = advance(&k, &z, &a, 0.05);
        }
        let p0 = crate::geometry::p0(&p, &x);
        let eta = [x[idx::DTH_R], x[idx::DTH_L]];
        let full = [
            p0[0],
            p0[1],
            x[idx::PHI],
            plant.yaw_rate(eta),
            plant.forward_speed(eta),
            x[idx::X_TS],
            x[idx::DX_TS],
        ];
        for i in 0..Z_DIM {
            assert!(
                (z[i] - full[i]).abs() < 2e-6,
                "z[{i}]: model {} plant {}",
                z[i],
                full[i]
            );
        }
    }
}
