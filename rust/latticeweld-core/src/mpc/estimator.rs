//! The `mpc` variant's state estimator: an extended Kalman filter on P0's position and the
//! heading [p0_x, p0_y, φ] in the job's frame, from the robot's measurements only.
//!
//! - Prediction: dead reckoning over the control period from the wheel encoders (the
//!   trapezoid of the last two readings of v and φ̇), with the nominal r_w and c.
//! - Updates, one scalar at a time: the heading sensor; and each range sensor inside its
//!   range (not saturated), predicted by casting its ray in the job's cell: the seam sensor
//!   x_s = R(P0, u) − x_ts (eq 23), the proximity sensor (from P0 + a h along h) and the rear
//!   sensor (from P0 − a h along u). Their Jacobians are central differences of the ray cast.
//! - Range readings more than 4 σ from their prediction are not used (innovation gate).
//! - Prior: P0 at the job's turning point, σ = 20 mm (the robot is placed there); the first
//!   measurements correct it, so a turning offset drawn per episode is measured, not assumed.
//!
//! The noise levels are design values, not the env's: the estimator does not know them.
//! Velocities (φ̇, v, ẋ_ts) and x_ts are the encoders' readings.

use serde::{Deserialize, Serialize};

use crate::geometry::{Cell, Vec2};
use crate::params::RobotParams;
use crate::sensors::Measured;

/// Design standard deviations: heading 2 mrad, seam sensor 0.1 mm, distance sensors 1 mm;
/// process noise per step 0.05 mm + 5% of the distance driven, heading 0.5 mrad.
const SIGMA_HEADING: f64 = 2e-3;
const SIGMA_SEAM: f64 = 1e-4;
const SIGMA_RANGE: f64 = 1e-3;
const SIGMA_PRIOR_P0: f64 = 0.02;
const PROCESS_P0: f64 = 5e-5;
const PROCESS_P0_PER_M: f64 = 0.05;
const PROCESS_HEADING: f64 = 5e-4;
/// Readings this close to a range's ends count as saturated.
const SATURATION_MARGIN: f64 = 1e-4;
const JACOBIAN_STEP: f64 = 1e-6;
/// A range reading whose innovation exceeds this many standard deviations of its predicted
/// spread is not used: the ray met a wall the job's map does not have where it has it (a
/// cell narrower than the map, a corner's far wall).
const GATE_SIGMAS: f64 = 4.0;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Estimator {
    /// [p0_x, p0_y, φ] (world frame of the job's cell).
    pub mean: [f64; 3],
    cov: [[f64; 3]; 3],
    /// The last encoder-derived (v, φ̇), for the trapezoid.
    last_rates: Option<(f64, f64)>,
}

/// What the estimator reads of one measurement, in the world frame.
pub struct Reading<'a> {
    pub m: &'a Measured,
    /// World heading of the job's first seam (the measured heading is relative to it).
    pub first_seam_heading: f64,
}

impl Estimator {
    pub fn new(prior_p0: Vec2, heading: f64) -> Self {
        let s2 = SIGMA_PRIOR_P0 * SIGMA_PRIOR_P0;
        Self {
            mean: [prior_p0[0], prior_p0[1], heading],
            cov: [[s2, 0.0, 0.0], [0.0, s2, 0.0], [0.0, 0.0, 0.1]],
            last_rates: None,
        }
    }

    /// One control step: predict over `dt` (not on the first reading), then update.
    pub fn step(&mut self, p: &RobotParams, cell: &Cell, r: &Reading<'_>, dt: f64) {
        let m = r.m;
        let c = p.r_w / (2.0 * p.b);
        let v = 0.5 * p.r_w * (m.dtheta_r + m.dtheta_l);
        let w = c * (m.dtheta_r - m.dtheta_l);
        if let Some((v0, w0)) = self.last_rates {
            let (v_bar, w_bar) = (0.5 * (v0 + v), 0.5 * (w0 + w));
            let phi_mid = self.mean[2] + 0.5 * w_bar * dt;
            let (s, co) = phi_mid.sin_cos();
            self.mean[0] += v_bar * co * dt;
            self.mean[1] += v_bar * s * dt;
            self.mean[2] += w_bar * dt;
            // F = ∂f/∂x: the position moves with the heading.
            let f = [
                [1.0, 0.0, -v_bar * s * dt],
                [0.0, 1.0, v_bar * co * dt],
                [0.0, 0.0, 1.0],
            ];
            self.cov = mat_mul_t(&mat_mul(&f, &self.cov), &f);
            let q_p = PROCESS_P0 + PROCESS_P0_PER_M * v_bar.abs() * dt;
            self.cov[0][0] += q_p * q_p;
            self.cov[1][1] += q_p * q_p;
            self.cov[2][2] += PROCESS_HEADING * PROCESS_HEADING;
        }
        self.last_rates = Some((v, w));

        let heading = m.heading + r.first_seam_heading;
        // The heading innovation, wrapped to (−π, π].
        let innov = crate::sensors::wrap_angle(heading - self.mean[2]);
        self.update_linear([0.0, 0.0, 1.0], innov, SIGMA_HEADING);
        let x_ts = m.x_ts;
        if inside(m.x_s, p.l_s) {
            self.update_ray(m.x_s, SIGMA_SEAM, |x| seam_reading(cell, x, x_ts));
        }
        if inside(m.prox, p.l_prox) {
            self.update_ray(m.prox, SIGMA_RANGE, |x| prox_reading(p, cell, x));
        }
        if inside(m.rear, p.l_rear) {
            self.update_ray(m.rear, SIGMA_RANGE, |x| rear_reading(p, cell, x));
        }
    }

    fn update_ray(&mut self, z: f64, sigma: f64, predict: impl Fn(&[f64; 3]) -> f64) {
        let x = self.mean;
        let mut jac = [0.0; 3];
        for (i, j) in jac.iter_mut().enumerate() {
            let (mut up, mut down) = (x, x);
            up[i] += JACOBIAN_STEP;
            down[i] -= JACOBIAN_STEP;
            *j = (predict(&up) - predict(&down)) / (2.0 * JACOBIAN_STEP);
        }
        let innov = z - predict(&x);
        let spread: f64 = (0..3)
            .map(|i| {
                (0..3)
                    .map(|j| jac[i] * self.cov[i][j] * jac[j])
                    .sum::<f64>()
            })
            .sum::<f64>()
            + sigma * sigma;
        let gated = innov * innov > GATE_SIGMAS * GATE_SIGMAS * spread;
        if innov.is_finite() && jac.iter().all(|j| j.is_finite()) && !gated {
            self.update_linear(jac, innov, sigma);
        }
    }

    /// A scalar Kalman update with measurement row `hrow` and innovation `innov`.
    fn update_linear(&mut self, hrow: [f64; 3], innov: f64, sigma: f64) {
        let ph: [f64; 3] = std::array::from_fn(|i| (0..3).map(|j| self.cov[i][j] * hrow[j]).sum());
        let s = (0..3).map(|i| hrow[i] * ph[i]).sum::<f64>() + sigma * sigma;
        let k = ph.map(|v| v / s);
        for (m, ki) in self.mean.iter_mut().zip(k) {
            *m += ki * innov;
        }
        for (row, ki) in self.cov.iter_mut().zip(k) {
            for (c, phj) in row.iter_mut().zip(ph) {
                *c -= ki * phj;
            }
        }
        // Keep the covariance symmetric against rounding.
        for i in 0..3 {
            for j in 0..i {
                let avg = 0.5 * (self.cov[i][j] + self.cov[j][i]);
                self.cov[i][j] = avg;
                self.cov[j][i] = avg;
            }
        }
    }
}

/// The seam sensor's reading from the pose x = [p0_x, p0_y, φ] and the slider position:
/// x_s = R(P0, u) − x_ts (eq 23), the ray cast in the job's cell (not clipped to its range).
pub fn seam_reading(cell: &Cell, x: &[f64; 3], x_ts: f64) -> f64 {
    let u = [-x[2].sin(), x[2].cos()];
    cell.ray_distance([x[0], x[1]], u) - x_ts
}

/// The front proximity sensor's reading: from P0 + a h along h.
pub fn prox_reading(p: &RobotParams, cell: &Cell, x: &[f64; 3]) -> f64 {
    let h = [x[2].cos(), x[2].sin()];
    cell.ray_distance([x[0] + p.a * h[0], x[1] + p.a * h[1]], h)
}

/// The rear compensating sensor's reading: from P0 − a h along u.
pub fn rear_reading(p: &RobotParams, cell: &Cell, x: &[f64; 3]) -> f64 {
    let (h, u) = ([x[2].cos(), x[2].sin()], [-x[2].sin(), x[2].cos()]);
    cell.ray_distance([x[0] - p.a * h[0], x[1] - p.a * h[1]], u)
}

fn inside(reading: f64, range: f64) -> bool {
    reading > SATURATION_MARGIN && reading < range - SATURATION_MARGIN
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

/// a bᵀ.
fn mat_mul_t(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[j][k]).sum()))
}
