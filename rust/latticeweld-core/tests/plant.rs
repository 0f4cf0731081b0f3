//! Independent checks of the plant: the constraints, energy under zero torque, a second
//! formulation of the same equations (the full constrained system solved for q̈ and λ),
//! the Lagrangian (6) against M and V of (13), and the slider's closed form.

use latticeweld_core::plant::{idx, kinetic_energy_eq6, Plant, State, Vector5};
use latticeweld_core::RobotParams;
use nalgebra::{SMatrix, SVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn plant() -> Plant {
    Plant::new(RobotParams::default()).unwrap()
}

fn random_state(rng: &mut StdRng) -> State {
    let mut x = [0.0; 9];
    x[idx::X_C] = rng.random_range(-1.0..1.0);
    x[idx::Y_C] = rng.random_range(-1.0..1.0);
    x[idx::PHI] = rng.random_range(-4.0..4.0);
    x[idx::TH_R] = rng.random_range(-10.0..10.0);
    x[idx::TH_L] = rng.random_range(-10.0..10.0);
    x[idx::DTH_R] = rng.random_range(-3.0..3.0);
    x[idx::DTH_L] = rng.random_range(-3.0..3.0);
    x[idx::X_TS] = rng.random_range(0.0..0.3);
    x[idx::DX_TS] = rng.random_range(-0.01..0.01);
    x
}

/// Constraint rows (2)–(4) written directly from the paper's scalar equations, not from
/// `Plant::constraint_matrix`.
fn constraint_residuals(p: &RobotParams, phi: f64, qd: &Vector5) -> [f64; 3] {
    let (s, c) = phi.sin_cos();
    let (xd, yd, phid, thr, thl) = (qd[0], qd[1], qd[2], qd[3], qd[4]);
    [
        yd * c - xd * s - phid * p.d,
        xd * c + yd * s + p.b * phid - p.r_w * thr,
        xd * c + yd * s - p.b * phid - p.r_w * thl,
    ]
}

/// Second formulation: solve [M Aᵀ; A 0] [q̈; λ] = [Eτ − V; −Ȧ q̇] (eq 13 with Ȧq̇ + Aq̈ = 0).
fn full_constrained_acceleration(
    pl: &Plant,
    phi: f64,
    qd: &Vector5,
    tau: [f64; 2],
) -> (Vector5, SVector<f64, 3>) {
    let m = pl.mass_matrix(phi);
    let v = pl.velocity_terms(phi, qd[2]);
    let a = pl.constraint_matrix(phi);
    let (s, c) = phi.sin_cos();
    let phid = qd[2];
    // Ȧ = ∂A/∂φ φ̇.
    #[rustfmt::skip]
    let a_dot = SMatrix::<f64, 3, 5>::new(
        -c * phid, -s * phid, 0.0, 0.0, 0.0,
         s * phid, -c * phid, 0.0, 0.0, 0.0,
         s * phid, -c * phid, 0.0, 0.0, 0.0,
    );
    let mut kkt = SMatrix::<f64, 8, 8>::zeros();
    kkt.fixed_view_mut::<5, 5>(0, 0).copy_from(&m);
    kkt.fixed_view_mut::<5, 3>(0, 5).copy_from(&a.transpose());
    kkt.fixed_view_mut::<3, 5>(5, 0).copy_from(&a);
    let mut rhs = SVector::<f64, 8>::zeros();
    let e_tau = Vector5::new(0.0, 0.0, 0.0, tau[0], tau[1]);
    rhs.fixed_rows_mut::<5>(0).copy_from(&(e_tau - v));
    rhs.fixed_rows_mut::<3>(5).copy_from(&(-(a_dot * qd)));
    let sol = kkt.lu().solve(&rhs).unwrap();
    (
        sol.fixed_rows::<5>(0).into_owned(),
        sol.fixed_rows::<3>(5).into_owned(),
    )
}

#[test]
fn constraints_hold_along_random_torque_sequences() {
    let pl = plant();
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..20 {
        let mut x = random_state(&mut rng);
        for _ in 0..500 {
            let tau = [
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.2..0.2),
                rng.random_range(-50.0..50.0),
            ];
            pl.rk4_step(&mut x, &tau, 0.01);
            let r = constraint_residuals(&pl.params, x[idx::PHI], &pl.q_dot(&x));
            for ri in r {
                assert!(ri.abs() < 1e-9, "constraint residual {ri} m/s");
            }
        }
    }
}

#[test]
fn integrated_positions_respect_the_rolling_constraints() {
    // Finite differences of the integrated positions (not the model's velocities): over a
    // small step the displacement of x_c, y_c, φ, θ must satisfy (2)–(4) to O(h²).
    let pl = plant();
    let mut rng = StdRng::seed_from_u64(2);
    let h = 1e-4;
    for _ in 0..20 {
        let prev = random_state(&mut rng);
        let tau = [
            rng.random_range(-0.1..0.1),
            rng.random_range(-0.1..0.1),
            0.0,
        ];
        let mut x = prev;
        pl.rk4_step(&mut x, &tau, h);
        let mut next = x;
        pl.rk4_step(&mut next, &tau, h);
        let fd = Vector5::from_fn(|i, _| (next[i] - prev[i]) / (2.0 * h));
        let r = constraint_residuals(&pl.params, x[idx::PHI], &fd);
        for ri in r {
            assert!(ri.abs() < 1e-7, "finite-difference residual {ri}");
        }
    }
}

#[test]
fn kinetic_energy_is_conserved_under_zero_torque() {
    // Without the slider's viscous friction D the system is conservative: the energy (6)
    // plus the slider rotor's ½ J θ̇_sm² must stay constant.
    let pl = Plant::new(RobotParams {
        d_slider: 0.0,
        ..RobotParams::default()
    })
    .unwrap();
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..5 {
        let mut x = random_state(&mut rng);
        let e0 = pl.kinetic_energy(&x);
        for _ in 0..10_000 {
            pl.rk4_step(&mut x, &[0.0; 3], 0.01);
        }
        let drift = (pl.kinetic_energy(&x) - e0).abs() / e0;
        assert!(drift < 1e-9, "relative energy drift {drift} over 100 s");
    }
}

#[test]
fn viscous_slider_friction_only_dissipates() {
    let pl = plant();
    let mut rng = StdRng::seed_from_u64(7);
    let mut x = random_state(&mut rng);
    let mut e = pl.kinetic_energy(&x);
    for _ in 0..1000 {
        pl.rk4_step(&mut x, &[0.0; 3], 0.01);
        let e1 = pl.kinetic_energy(&x);
        assert!(e1 <= e * (1.0 + 1e-12));
        e = e1;
    }
}

#[test]
fn reduced_dynamics_match_the_full_constrained_equations() {
    let pl = plant();
    let mut rng = StdRng::seed_from_u64(4);
    for _ in 0..200 {
        let x = random_state(&mut rng);
        let tau = [rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)];
        let phi = x[idx::PHI];
        let eta = [x[idx::DTH_R], x[idx::DTH_L]];
        let qd = pl.q_dot(&x);
        // Reduced: q̈ = S η̇ + Ṡ η (eq 16) with η̇ from (19).
        let eta_dot = pl.wheel_acceleration(phi, eta, tau);
        let qdd_reduced = pl.null_space(phi) * nalgebra::Vector2::new(eta_dot[0], eta_dot[1])
            + pl.null_space_dot(phi, qd[2]) * nalgebra::Vector2::new(eta[0], eta[1]);
        let (qdd_full, lambda) = full_constrained_acceleration(&pl, phi, &qd, tau);
        let err = (qdd_reduced - qdd_full).amax();
        assert!(err < 1e-9 * (1.0 + qdd_full.amax()), "q̈ mismatch {err}");
        // Wheel equations (11)–(12): I_w θ̈ = τ − λ r_w.
        let p = &pl.params;
        assert!((p.i_w * qdd_full[3] - (tau[0] - lambda[1] * p.r_w)).abs() < 1e-9);
        assert!((p.i_w * qdd_full[4] - (tau[1] - lambda[2] * p.r_w)).abs() < 1e-9);
    }
}

#[test]
fn trajectories_of_both_formulations_agree() {
    // Integrate the full 10-state (q, q̇) with the KKT accelerations and compare.
    let pl = plant();
    let mut rng = StdRng::seed_from_u64(5);
    let mut x = random_state(&mut rng);
    let mut q = SVector::<f64, 5>::from_fn(|i, _| x[i]);
    let mut qd = pl.q_dot(&x);
    let tau = [0.05, -0.03];
    let f = |q: &Vector5, qd: &Vector5| full_constrained_acceleration(&pl, q[2], qd, tau).0;
    // A small step so that both RK4 truncation errors are far below the tolerance.
    let dt = 0.001;
    for _ in 0..3000 {
        let (k1q, k1v) = (qd, f(&q, &qd));
        let (k2q, k2v) = (
            qd + 0.5 * dt * k1v,
            f(&(q + 0.5 * dt * k1q), &(qd + 0.5 * dt * k1v)),
        );
        let (k3q, k3v) = (
            qd + 0.5 * dt * k2v,
            f(&(q + 0.5 * dt * k2q), &(qd + 0.5 * dt * k2v)),
        );
        let (k4q, k4v) = (qd + dt * k3v, f(&(q + dt * k3q), &(qd + dt * k3v)));
        q += dt / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
        qd += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        pl.rk4_step(&mut x, &[tau[0], tau[1], 0.0], dt);
    }
    for i in 0..5 {
        assert!(
            (q[i] - x[i]).abs() < 1e-9,
            "coordinate {i}: {} vs {}",
            q[i],
            x[i]
        );
    }
    assert!((qd[3] - x[idx::DTH_R]).abs() < 1e-9 && (qd[4] - x[idx::DTH_L]).abs() < 1e-9);
}

#[test]
fn mass_matrix_and_velocity_terms_follow_from_eq6() {
    let pl = plant();
    let p = pl.params.clone();
    let mut rng = StdRng::seed_from_u64(6);
    for _ in 0..50 {
        let phi: f64 = rng.random_range(-3.0..3.0);
        let qd = Vector5::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let qdd = Vector5::from_fn(|_, _| rng.random_range(-1.0..1.0));
        // T = ½ q̇ᵀ M q̇ for any q̇ (constraint-free), so M is T's Hessian.
        let t = kinetic_energy_eq6(&p, phi, &qd);
        assert!((t - 0.5 * (qd.transpose() * pl.mass_matrix(phi) * qd)[0]).abs() < 1e-12);
        // Euler–Lagrange by central differences along the path q(t), q̇(t):
        // d/dt ∂T/∂q̇ − ∂T/∂q = M q̈ + V.
        let h = 1e-4;
        let dt_dqd = |phi: f64, qd: &Vector5| {
            Vector5::from_fn(|i, _| {
                let mut a = *qd;
                let mut b = *qd;
                a[i] += h;
                b[i] -= h;
                (kinetic_energy_eq6(&p, phi, &a) - kinetic_energy_eq6(&p, phi, &b)) / (2.0 * h)
            })
        };
        let dtdt = (dt_dqd(phi + h * qd[2], &(qd + h * qdd))
            - dt_dqd(phi - h * qd[2], &(qd - h * qdd)))
            / (2.0 * h);
        let dt_dphi = (kinetic_energy_eq6(&p, phi + h, &qd) - kinetic_energy_eq6(&p, phi - h, &qd))
            / (2.0 * h);
        let mut lhs = dtdt;
        lhs[2] -= dt_dphi;
        let rhs = pl.mass_matrix(phi) * qdd + pl.velocity_terms(phi, qd[2]);
        // Finite-difference noise is ~1e-7 here; a wrong sign or factor in M or V gives > 1e-3.
        assert!(
            (lhs - rhs).amax() < 1e-5 * (1.0 + rhs.amax()),
            "{lhs} vs {rhs}"
        );
    }
}

#[test]
fn reduced_inertia_is_heading_invariant_and_positive_definite() {
    let pl = plant();
    let m0 = pl.reduced_inertia(0.0);
    for k in 0..16 {
        let m = pl.reduced_inertia(k as f64 * 0.4);
        assert!((m - m0).amax() < 1e-15);
    }
    assert!(m0[(0, 0)] > 0.0 && m0.determinant() > 0.0);
}

#[test]
fn slider_matches_closed_form_under_constant_torque() {
    let pl = plant();
    let p = &pl.params;
    let (d_m, c_m) = (p.d_slider / p.j_slider, p.r_p / p.j_slider);
    let tau_s = 37.0;
    let (x0, v0) = (0.1, 0.004);
    let mut x = [0.0; 9];
    x[idx::PHI] = 1.0;
    x[idx::X_TS] = x0;
    x[idx::DX_TS] = v0;
    let dt = 0.01;
    for k in 1..=5000 {
        pl.rk4_step(&mut x, &[0.0, 0.0, tau_s], dt);
        let t = k as f64 * dt;
        let v_inf = c_m * tau_s / d_m;
        let decay = (-d_m * t).exp();
        let v = v_inf + (v0 - v_inf) * decay;
        let pos = x0 + v_inf * t + (v0 - v_inf) * (1.0 - decay) / d_m;
        assert!((x[idx::DX_TS] - v).abs() < 1e-12, "speed at t = {t}");
        assert!((x[idx::X_TS] - pos).abs() < 1e-9, "position at t = {t}");
    }
}

#[test]
fn closed_form_bias_and_velocities_match_the_matrix_form() {
    let pl = plant();
    let mut rng = StdRng::seed_from_u64(8);
    for _ in 0..200 {
        let x = random_state(&mut rng);
        let eta = [x[idx::DTH_R], x[idx::DTH_L]];
        let m = pl.reduced_bias(x[idx::PHI], eta);
        let c = pl.reduced_bias_closed_form(eta);
        assert!(
            (m[0] - c[0]).abs() < 1e-12 && (m[1] - c[1]).abs() < 1e-12,
            "{m} vs {c:?}"
        );
        let qd = pl.q_dot(&x);
        let dx = pl.derivative(&x, &[0.0; 3]);
        for i in 0..3 {
            assert!((qd[i] - dx[i]).abs() < 1e-14);
        }
    }
}

fn magnet_plant(hold: f64) -> Plant {
    Plant::new(RobotParams {
        magnet_hold: hold,
        ..RobotParams::default()
    })
    .unwrap()
}

fn p0_travel(plant: &Plant, tau: [f64; 3], seconds: f64) -> (f64, State) {
    let mut x = [0.0; 9];
    x[idx::PHI] = std::f64::consts::FRAC_PI_2;
    x[idx::X_TS] = 0.175;
    let p0 = |x: &State| {
        let (s, c) = x[idx::PHI].sin_cos();
        [
            x[idx::X_C] - plant.params.d * c,
            x[idx::Y_C] - plant.params.d * s,
        ]
    };
    let start = p0(&x);
    for _ in 0..(seconds / 0.01) as usize {
        plant.rk4_step(&mut x, &tau, 0.01);
    }
    let end = p0(&x);
    (
        ((end[0] - start[0]).powi(2) + (end[1] - start[1]).powi(2)).sqrt(),
        x,
    )
}

#[test]
fn magnet_holds_p0_below_its_force_and_lets_go_above_it() {
    // Both wheels push forward with τ each: a force 2τ/r_w on P0 (4 N at 0.05 N m).
    let held = magnet_plant(5.0);
    let (d, _) = p0_travel(&held, [0.05, 0.05, 0.0], 5.0);
    assert!(
        d < 1e-4,
        "P0 moved {d} m under a 4 N push against a 5 N hold"
    );
    let (d_free, _) = p0_travel(&magnet_plant(0.0), [0.05, 0.05, 0.0], 5.0);
    assert!(d_free > 0.1, "without the magnet P0 moves ({d_free} m)");
    let (d_slip, _) = p0_travel(&magnet_plant(3.0), [0.05, 0.05, 0.0], 5.0);
    assert!(
        d_slip > 0.01 && d_slip < d_free,
        "a 3 N hold slips under a 4 N push: {d_slip} m"
    );
}

#[test]
fn magnet_holds_the_turning_point_and_barely_changes_the_turn() {
    // Opposite wheel torques turn about P0; the offset mass centre (d) makes P0 drift
    // without the magnet. With it P0 stays put, and the heading turned is nearly the same.
    let tau = [0.004, -0.004, 0.0];
    let (d_with, with) = p0_travel(&magnet_plant(5.0), tau, 3.0);
    let (d_without, without) = p0_travel(&magnet_plant(0.0), tau, 3.0);
    let turned = |x: &State| x[idx::PHI] - std::f64::consts::FRAC_PI_2;
    assert!(
        d_with < 1e-4 && d_with < d_without,
        "held {d_with} m vs free {d_without} m"
    );
    assert!(
        (turned(&with) - turned(&without)).abs() < 0.02 * turned(&without).abs(),
        "{} vs {}",
        turned(&with),
        turned(&without)
    );
}

#[test]
fn magnet_only_dissipates_energy() {
    let plant = magnet_plant(2.0);
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..20 {
        let mut x = random_state(&mut rng);
        let mut e = plant.kinetic_energy(&x);
        for _ in 0..300 {
            plant.rk4_step(&mut x, &[0.0, 0.0, 0.0], 0.01);
            let e2 = plant.kinetic_energy(&x);
            assert!(
                e2 <= e + 1e-9 * e.max(1e-9),
                "energy grew under zero torque: {e} -> {e2}"
            );
            e = e2;
        }
    }
}
