//! CornerTurn-v1: the turning-point bound, the odometry channels, residual envs, the
//! per-episode draws, and the analytic controllers on v1.

use latticeweld_core::control::Variant;
use latticeweld_core::env::tasks::CORNER_TURN_V1;
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, EpisodeMetrics, Outcome};
use latticeweld_core::geometry::p0;
use latticeweld_core::make_env;
use latticeweld_core::policy::AnalyticPolicy;

fn v1(pairs: &[(&str, ConfigValue)]) -> EnvConfig {
    let pairs: Vec<(String, ConfigValue)> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    EnvConfig::from_pairs(&CORNER_TURN_V1, &pairs).unwrap()
}

fn run(env: &mut Env, policy: &mut AnalyticPolicy, seed: u64) -> EpisodeMetrics {
    let (mut obs, _) = env.reset(Some(seed)).unwrap();
    policy.reset();
    loop {
        let r = env.step(&policy.act(&obs[..env.obs_dim()])).unwrap();
        obs = r.obs;
        if let Some(m) = r.metrics {
            return m;
        }
    }
}

#[test]
fn analytic_controllers_complete_nominal_v1_and_stay_near_the_turning_point() {
    let cfg = v1(&[]);
    for variant in [Variant::Paper, Variant::Tuned] {
        let mut env = Env::new(cfg.clone()).unwrap();
        let mut pol = AnalyticPolicy::new(variant, &cfg).unwrap();
        for seed in 0..10 {
            let m = run(&mut env, &mut pol, seed);
            assert!(m.completed, "{variant:?} seed {seed}: {:?}", m.outcome);
            assert!(m.p0_drift_max_mm < 20.0);
        }
    }
}

#[test]
fn driving_forward_ends_the_episode_at_the_tolerance() {
    let mut env = Env::new(v1(&[(
        "action_mode",
        ConfigValue::Str("computed_torque".into()),
    )]))
    .unwrap();
    env.reset(Some(1)).unwrap();
    let start = p0(&env.plant().params, &env.state);
    loop {
        let r = env.step(&[0.3, 0.3, 0.0]).unwrap();
        if let Some(m) = r.metrics {
            assert_eq!(m.outcome, Outcome::LeftTurningPoint);
            let end = p0(&env.plant().params, &env.state);
            let moved = ((end[0] - start[0]).powi(2) + (end[1] - start[1]).powi(2)).sqrt();
            assert!(moved > 0.018 && moved < 0.023, "ended after {moved} m");
            assert!(m.p0_drift_max_mm > 20.0);
            break;
        }
    }
}

#[test]
fn odometry_tracks_the_true_displacement_and_drifts_under_noise() {
    for (noise, max_err) in [(0.0, 0.0015), (3.0, 0.05)] {
        let cfg = v1(&[
            ("action_mode", ConfigValue::Str("computed_torque".into())),
            ("noise", ConfigValue::Num(noise)),
            ("turn_point_tolerance", ConfigValue::Num(0.0)),
        ]);
        let mut env = Env::new(cfg).unwrap();
        env.reset(Some(2)).unwrap();
        let start = p0(&env.plant().params, &env.state);
        let mut last = [0f32; latticeweld_core::env::MAX_OBS_DIM];
        for k in 0..40 {
            let a = match k {
                0..10 => [0.05, 0.03, 0.0],
                10..20 => [-0.05, -0.03, 0.0],
                20..30 => [-0.03, -0.05, 0.0],
                _ => [0.03, 0.05, 0.0],
            };
            let r = env.step(&a).unwrap();
            assert!(
                r.metrics.is_none(),
                "ended: {:?}",
                r.metrics.map(|m| m.outcome)
            );
            last = r.obs;
        }
        let end = p0(&env.plant().params, &env.state);
        // First seam along +Y, the wall at −X: forward = ΔY, towards the wall = −ΔX.
        let (fwd, lat) = (end[1] - start[1], -(end[0] - start[0]));
        let (ofwd, olat) = (last[10] as f64 * 0.01, last[11] as f64 * 0.01);
        assert!(
            (ofwd - fwd).abs() < max_err && (olat - lat).abs() < max_err,
            "noise {noise}: odo ({ofwd}, {olat}) vs true ({fwd}, {lat})"
        );
        assert!((last[12] as f64 - 4.0 / 60.0).abs() < 1e-6);
    }
}

#[test]
fn a_residual_env_with_zero_policy_action_is_its_analytic_controller() {
    let base = v1(&[
        ("action_mode", ConfigValue::Str("computed_torque".into())),
        ("noise", ConfigValue::Num(1.0)),
    ]);
    let resid = v1(&[
        ("action_mode", ConfigValue::Str("computed_torque".into())),
        ("noise", ConfigValue::Num(1.0)),
        ("residual", ConfigValue::Str("paper".into())),
    ]);
    let mut plain = Env::new(base.clone()).unwrap();
    let mut pol = AnalyticPolicy::new(Variant::Paper, &base).unwrap();
    let mut wrapped = make_env(resid).unwrap();
    assert!(wrapped.has_prior());
    let (mut obs, _) = plain.reset(Some(5)).unwrap();
    wrapped.reset(Some(5)).unwrap();
    for _ in 0..300 {
        let a = pol.act(&obs[..13]);
        let r1 = plain.step(&a).unwrap();
        let r2 = wrapped.step(&[0.0, 0.0, 0.0]).unwrap();
        assert_eq!(r1.obs, r2.obs);
        assert_eq!(r1.reward.to_bits(), r2.reward.to_bits());
        assert_eq!(r2.info.applied_action, a);
        obs = r1.obs;
        if r1.metrics.is_some() {
            break;
        }
    }
}

#[test]
fn per_episode_draws_are_seeded_and_stay_in_range() {
    let cfg = v1(&[
        ("v_ref_range", ConfigValue::Range(0.006, 0.009)),
        ("turn_offset_range", ConfigValue::Range(0.22, 0.26)),
    ]);
    let mut a = Env::new(cfg.clone()).unwrap();
    let mut b = Env::new(cfg).unwrap();
    let mut seen = Vec::new();
    for seed in 0..8 {
        let (oa, _) = a.reset(Some(seed)).unwrap();
        let (ob, _) = b.reset(Some(seed)).unwrap();
        assert_eq!(oa, ob);
        let e = a.episode_config();
        assert!((0.006..=0.009).contains(&e.v_ref) && (0.22..=0.26).contains(&e.turn_offset));
        assert!((oa[9] as f64 * 0.01 - e.v_ref).abs() < 1e-9);
        let tp = a.layout().turning_point.unwrap();
        assert!((tp[0] - e.turn_offset).abs() < 1e-15);
        seen.push(e.v_ref);
    }
    seen.dedup();
    assert_eq!(seen.len(), 8);
}

#[test]
fn snapshots_of_residual_envs_with_draws_continue_identically() {
    let cfg = v1(&[
        ("residual", ConfigValue::Str("tuned".into())),
        ("v_ref_range", ConfigValue::Range(0.006, 0.009)),
        ("noise", ConfigValue::Num(1.0)),
    ]);
    let mut env = make_env(cfg.clone()).unwrap();
    env.reset(Some(3)).unwrap();
    for _ in 0..50 {
        env.step(&[0.1, -0.1, 0.05]).unwrap();
    }
    let snap = env.snapshot();
    let mut copy = make_env(cfg).unwrap();
    copy.restore(&snap).unwrap();
    for _ in 0..100 {
        let (r1, r2) = (
            env.step(&[0.05, 0.0, -0.1]).unwrap(),
            copy.step(&[0.05, 0.0, -0.1]).unwrap(),
        );
        assert_eq!(r1.obs, r2.obs);
        assert_eq!(r1.reward.to_bits(), r2.reward.to_bits());
        if r1.metrics.is_some() {
            break;
        }
    }
}

#[test]
fn the_analytic_controllers_still_complete_with_the_magnet_on() {
    // The paper's turning law assumes v = 0, which the magnet enforces; its own hold term
    // keeps P0 within about 1 mm (mostly the start spread) with or without it.
    for hold in [0.0, 5.0] {
        let cfg = v1(&[("magnet_hold", ConfigValue::Num(hold))]);
        for variant in [Variant::Paper, Variant::Tuned] {
            let mut env = Env::new(cfg.clone()).unwrap();
            let mut pol = AnalyticPolicy::new(variant, &cfg).unwrap();
            for seed in 0..5 {
                let m = run(&mut env, &mut pol, seed);
                assert!(
                    m.completed && m.p0_drift_max_mm < 2.0,
                    "{variant:?} hold {hold}: {m:?}"
                );
            }
        }
    }
}

#[test]
fn a_residual_policy_action_is_clipped_before_it_is_scaled() {
    let cfg = v1(&[("residual", ConfigValue::Str("paper".into()))]);
    let (mut a, mut b) = (make_env(cfg.clone()).unwrap(), make_env(cfg).unwrap());
    a.reset(Some(4)).unwrap();
    b.reset(Some(4)).unwrap();
    for _ in 0..20 {
        let (ra, rb) = (
            a.step(&[7.0, -9.0, 3.0]).unwrap(),
            b.step(&[1.0, -1.0, 1.0]).unwrap(),
        );
        assert_eq!(ra.obs, rb.obs);
        assert_eq!(ra.info.applied_action, rb.info.applied_action);
    }
}
