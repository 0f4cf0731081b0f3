//! The MPC: the corners it welds (against the acceptable-weld rule and the apex bound), its
//! estimator against the true state, determinism across thread counts, fallbacks, and bad
//! settings.

use latticeweld_core::control::Variant;
use latticeweld_core::env::observation::measured_from_obs;
use latticeweld_core::env::tasks::{CORNER_TURN_V2, STRAIGHT_SEAM_V0};
use latticeweld_core::env::weld::{apex_bound, DEFAULT_TOLERANCE};
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, EpisodeMetrics, ACT_DIM};
use latticeweld_core::geometry::p0;
use latticeweld_core::mpc::estimator::{Estimator, Reading};
use latticeweld_core::mpc::{BatchMpc, MpcPolicy, MpcSettings, MpcVariant};
use latticeweld_core::policy::AnalyticPolicy;

fn corner(pairs: &[(&str, f64)]) -> EnvConfig {
    let pairs: Vec<(String, ConfigValue)> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), ConfigValue::Num(*v)))
        .collect();
    EnvConfig::from_pairs(&CORNER_TURN_V2, &pairs).unwrap()
}

/// One seeded episode of the MPC; returns its metrics.
fn episode(cfg: &EnvConfig, variant: MpcVariant, seed: u64) -> (EpisodeMetrics, MpcPolicy) {
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut mpc = MpcPolicy::new(variant, MpcSettings::default(), cfg).unwrap();
    let (mut obs, _) = env.reset(Some(seed)).unwrap();
    loop {
        let a = match variant {
            MpcVariant::Measured => mpc.act(&obs[..env.obs_dim()]).unwrap(),
            MpcVariant::Oracle => mpc.act_true(&env).unwrap(),
        };
        assert!(a.iter().all(|v| v.is_finite() && v.abs() <= 1.0));
        let r = env.step(&a).unwrap();
        obs = r.obs;
        if let Some(m) = r.metrics {
            return (m, mpc);
        }
    }
}

#[test]
fn the_mpc_welds_acceptable_corners_near_the_apex_bound_at_constant_speed() {
    let cfg = corner(&[]);
    let bound_mm = apex_bound(&cfg.nominal, cfg.tau_slider_max, cfg.v_ref) * 1e3;
    for variant in [MpcVariant::Measured, MpcVariant::Oracle] {
        for seed in [10_000, 10_001, 10_002] {
            let (m, mpc) = episode(&cfg, variant, seed);
            assert!(m.completed, "{variant:?} seed {seed}: {:?}", m.outcome);
            assert!(m.acceptable_weld, "{variant:?} seed {seed}: {m:?}");
            // The apex alone, at constant weld speed: within 3.5x the lower bound, never below it.
            assert!(
                m.vertex_seam_max_mm <= 3.5 * bound_mm && m.vertex_seam_max_mm >= bound_mm,
                "{variant:?} seed {seed}: vertex {} mm, bound {bound_mm} mm",
                m.vertex_seam_max_mm
            );
            assert!((m.apex_over_bound - m.vertex_seam_max_mm / bound_mm).abs() < 1e-9);
            assert!(m.speed_max_err_settled_mm_s <= DEFAULT_TOLERANCE.speed_band * 7.5);
            assert!(m.vertex_seam_max_mm <= m.seam_max_mm + 1e-12);
            assert_eq!(mpc.stats.fallbacks, 0);
            assert!(mpc.stats.solves >= m.steps as u64 - 1);
        }
    }
}

#[test]
fn the_tuned_controller_stops_at_the_apex_and_fails_the_band() {
    // The evidence the acceptable-weld rule was made for: tuned's corner is inside the seam
    // tolerance on seed 10000, but its weld speed leaves the band after the apex on others.
    let cfg = corner(&[]);
    let mut failed = 0;
    for seed in 10_000..10_006 {
        let mut env = Env::new(cfg.clone()).unwrap();
        let mut tuned = AnalyticPolicy::new(Variant::Tuned, &cfg).unwrap();
        let (mut obs, _) = env.reset(Some(seed)).unwrap();
        let m = loop {
            let r = env.step(&tuned.act(&obs[..env.obs_dim()])).unwrap();
            obs = r.obs;
            if let Some(m) = r.metrics {
                break m;
            }
        };
        assert!(m.completed);
        failed += !m.acceptable_weld as u32;
    }
    assert!(
        failed >= 3,
        "tuned failed the rule in {failed} of 6 corners"
    );
}

#[test]
fn the_estimator_tracks_the_true_p0_and_heading() {
    for (noise, tol_p0, tol_phi) in [(0.0, 2e-4, 1e-6), (1.0, 2e-3, 3e-3)] {
        let cfg = corner(&[("noise", noise)]);
        let mut env = Env::new(cfg.clone()).unwrap();
        let mut tuned = AnalyticPolicy::new(Variant::Tuned, &cfg).unwrap();
        let (mut obs, _) = env.reset(Some(7)).unwrap();
        let layout = env.layout().clone();
        let mut est: Option<Estimator> = None;
        let mut worst: (f64, f64) = (0.0, 0.0);
        for step in 0..600 {
            let m = measured_from_obs(&cfg, &obs[..env.obs_dim()]);
            let e = est.get_or_insert_with(|| {
                Estimator::new(
                    layout.turning_point.unwrap(),
                    m.heading + layout.first_seam_heading,
                )
            });
            e.step(
                &cfg.nominal,
                &layout.cell,
                &Reading {
                    m: &m,
                    first_seam_heading: layout.first_seam_heading,
                },
                cfg.control_dt,
            );
            let truth = p0(&env.plant().params, &env.state);
            if step >= 5 {
                let d = ((e.mean[0] - truth[0]).powi(2) + (e.mean[1] - truth[1]).powi(2)).sqrt();
                worst.0 = worst.0.max(d);
                worst.1 = worst.1.max((e.mean[2] - env.state[2]).abs());
            }
            let r = env.step(&tuned.act(&obs[..env.obs_dim()])).unwrap();
            obs = r.obs;
            if r.metrics.is_some() {
                break;
            }
        }
        assert!(
            worst.0 < tol_p0 && worst.1 < tol_phi,
            "noise {noise}: P0 error {} m, heading error {} rad",
            worst.0,
            worst.1
        );
    }
}

/// `n` envs stepped with a batch MPC on `threads` threads for `steps` steps; every
/// observation, bit for bit.
fn batch_trajectory(variant: MpcVariant, threads: usize, n: usize, steps: usize) -> Vec<u32> {
    let cfg = corner(&[("noise", 1.0)]);
    let mut envs: Vec<Env> = (0..n).map(|_| Env::new(cfg.clone()).unwrap()).collect();
    let mut obs = vec![0f32; n * cfg.obs_dim()];
    let d = cfg.obs_dim();
    for (i, e) in envs.iter_mut().enumerate() {
        let (o, _) = e.reset(Some(100 + i as u64)).unwrap();
        obs[i * d..(i + 1) * d].copy_from_slice(&o[..d]);
    }
    let mut mpc = BatchMpc::new(variant, MpcSettings::default(), &cfg, n, threads).unwrap();
    let mut actions = vec![0f32; n * ACT_DIM];
    let mut bits = Vec::new();
    for _ in 0..steps {
        match variant {
            MpcVariant::Measured => mpc.predict(&obs, None, None, &mut actions).unwrap(),
            MpcVariant::Oracle => mpc.predict_true(&envs, None, &mut actions).unwrap(),
        }
        for (i, e) in envs.iter_mut().enumerate() {
            let r = e.step(&actions[i * ACT_DIM..(i + 1) * ACT_DIM]).unwrap();
            obs[i * d..(i + 1) * d].copy_from_slice(&r.obs[..d]);
        }
        bits.extend(obs.iter().map(|v| v.to_bits()));
    }
    bits
}

#[test]
fn batched_mpc_actions_do_not_depend_on_the_thread_count() {
    for variant in [MpcVariant::Measured, MpcVariant::Oracle] {
        let one = batch_trajectory(variant, 1, 5, 80);
        assert_eq!(one, batch_trajectory(variant, 2, 5, 80), "{variant:?}");
        // And a batch of one env is the same env as the first of five.
        let single = batch_trajectory(variant, 1, 1, 80);
        let d = CORNER_TURN_V2.obs_dim;
        let first: Vec<u32> = one.chunks(5 * d).flat_map(|c| c[..d].to_vec()).collect();
        assert_eq!(single, first, "{variant:?}");
    }
}

#[test]
fn a_solver_stopped_early_still_acts_and_is_counted() {
    let cfg = corner(&[]);
    let mut settings = MpcSettings::default();
    settings.set("max_iter", 1.0).unwrap();
    settings.set("tolerance", 1e-12).unwrap();
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut mpc = MpcPolicy::new(MpcVariant::Measured, settings, &cfg).unwrap();
    let (mut obs, _) = env.reset(Some(3)).unwrap();
    for _ in 0..50 {
        let a = mpc.act(&obs[..env.obs_dim()]).unwrap();
        assert!(a.iter().all(|v| v.is_finite()));
        obs = env.step(&a).unwrap().obs;
    }
    assert_eq!(mpc.stats.solves, 50);
    assert_eq!(mpc.stats.unconverged, 50);
    assert!(mpc.stats.fallbacks <= mpc.stats.unconverged);
}

#[test]
fn the_plan_is_held_between_replans_at_shorter_control_periods() {
    let cfg = corner(&[("control_dt", 0.01)]);
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut mpc = MpcPolicy::new(MpcVariant::Oracle, MpcSettings::default(), &cfg).unwrap();
    env.reset(Some(1)).unwrap();
    for _ in 0..100 {
        let a = mpc.act_true(&env).unwrap();
        env.step(&a).unwrap();
    }
    // One solve per 0.1 s block: 10 in 1 s of 0.01 s steps.
    assert_eq!(mpc.stats.solves, 10);
}

#[test]
fn bad_settings_and_tasks_are_refused_by_name() {
    let cases: [(&str, f64, &str); 6] = [
        ("horizon_blocks", 0.0, "horizon_blocks"),
        ("horizon_blocks", 2.5, "horizon_blocks"),
        ("w_speed", -1.0, "w_speed"),
        ("tolerance", 0.0, "tolerance"),
        ("stroke_margin", f64::NAN, "stroke_margin"),
        ("w_nonsense", 1.0, "w_nonsense"),
    ];
    for (name, value, named) in cases {
        let mut s = MpcSettings::default();
        let err = s.set(name, value).unwrap_err().to_string();
        assert!(err.contains(named), "{name}={value}: {err}");
        assert_eq!(
            s,
            MpcSettings::default(),
            "a refused setting changes nothing"
        );
    }
    let mut s = MpcSettings::default();
    s.set("block_s", 0.15).unwrap();
    let err = MpcPolicy::new(MpcVariant::Measured, s, &corner(&[])).unwrap_err();
    assert!(err.to_string().contains("block_s"), "{err}");
    let straight = EnvConfig::new(&STRAIGHT_SEAM_V0);
    let err = MpcPolicy::new(MpcVariant::Measured, MpcSettings::default(), &straight).unwrap_err();
    assert!(err.to_string().contains("task"), "{err}");
    // The variants act only on what they are given.
    let cfg = corner(&[]);
    let mut env = Env::new(cfg.clone()).unwrap();
    let (obs, _) = env.reset(Some(0)).unwrap();
    let mut oracle = MpcPolicy::new(MpcVariant::Oracle, MpcSettings::default(), &cfg).unwrap();
    assert!(oracle.act(&obs[..env.obs_dim()]).is_err());
    let mut measured = MpcPolicy::new(MpcVariant::Measured, MpcSettings::default(), &cfg).unwrap();
    assert!(measured.act_true(&env).is_err());
}

#[test]
fn counting_encoders_and_a_delay_keep_the_weld_speed_inside_half_the_band() {
    // A count difference is the mean speed over the last period: the wheel-speed filter
    // compares it with its predicted mean, so accelerations are not read as speed errors.
    let cfg = corner(&[("measurement_delay", 1.0), ("encoder_counts", 20000.0)]);
    for seed in [10_000, 10_001, 10_002] {
        let (m, _) = episode(&cfg, MpcVariant::Measured, seed);
        assert!(m.acceptable_weld, "seed {seed}: {m:?}");
        let half_band = 0.5 * DEFAULT_TOLERANCE.speed_band * 7.5;
        assert!(
            m.speed_max_err_settled_mm_s <= half_band,
            "seed {seed}: {} mm/s",
            m.speed_max_err_settled_mm_s
        );
    }
}

#[test]
fn a_delay_with_an_actuator_lag_keeps_the_weld_speed_inside_the_band() {
    // The robot as built: the state predicted past the delay and the wheel-speed filter pass
    // the commanded inputs through the actuators' lag, so the apex's input changes are not
    // read as speed errors one period late.
    let cfg = corner(&[
        ("measurement_delay", 1.0),
        ("actuator_lag", 0.01),
        ("encoder_counts", 20000.0),
    ]);
    for seed in 10_000..10_010 {
        let (m, _) = episode(&cfg, MpcVariant::Measured, seed);
        assert!(m.acceptable_weld, "seed {seed}: {m:?}");
        let two_thirds_band = DEFAULT_TOLERANCE.speed_band * 7.5 * 2.0 / 3.0;
        assert!(
            m.speed_max_err_settled_mm_s <= two_thirds_band,
            "seed {seed}: {} mm/s",
            m.speed_max_err_settled_mm_s
        );
    }
}
