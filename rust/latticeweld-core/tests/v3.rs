//! CornerTurn-v3: a completed episode is an acceptable weld, the tolerances end episodes that
//! break them, and the job's turning offset and v_ref are observed.

use latticeweld_core::control::Variant;
use latticeweld_core::env::tasks::{CORNER_TURN_V2, CORNER_TURN_V3};
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, EpisodeMetrics, Outcome, TaskDef};
use latticeweld_core::mpc::{MpcPolicy, MpcSettings, MpcVariant};
use latticeweld_core::policy::AnalyticPolicy;

fn config(task: &'static TaskDef, pairs: &[(&str, f64)]) -> EnvConfig {
    let pairs: Vec<(String, ConfigValue)> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), ConfigValue::Num(*v)))
        .collect();
    EnvConfig::from_pairs(task, &pairs).unwrap()
}

fn mpc_episode(cfg: &EnvConfig, seed: u64) -> EpisodeMetrics {
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut mpc = MpcPolicy::new(MpcVariant::Measured, MpcSettings::default(), cfg).unwrap();
    let (mut obs, _) = env.reset(Some(seed)).unwrap();
    loop {
        let r = env.step(&mpc.act(&obs[..env.obs_dim()]).unwrap()).unwrap();
        obs = r.obs;
        if let Some(m) = r.metrics {
            return m;
        }
    }
}

fn analytic_episode(cfg: &EnvConfig, variant: Variant, seed: u64) -> EpisodeMetrics {
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut policy = AnalyticPolicy::new(variant, cfg).unwrap();
    let (mut obs, _) = env.reset(Some(seed)).unwrap();
    loop {
        let r = env.step(&policy.act(&obs[..env.obs_dim()])).unwrap();
        obs = r.obs;
        if let Some(m) = r.metrics {
            return m;
        }
    }
}

#[test]
fn completing_v3_is_an_acceptable_weld_and_v2_metrics_agree_until_a_tolerance_breaks() {
    for (x0, v_ref) in [(0.255, 0.0075), (0.21, 0.005), (0.24, 0.010)] {
        let pairs = [("turn_offset", x0), ("v_ref", v_ref)];
        let m3 = mpc_episode(&config(&CORNER_TURN_V3, &pairs), 7);
        assert!(
            m3.completed && m3.acceptable_weld,
            "x0 {x0} v_ref {v_ref}: {m3:?}"
        );
        // The same plant, start and observations' first 13 channels: the same weld as v2's.
        let m2 = mpc_episode(&config(&CORNER_TURN_V2, &pairs), 7);
        assert_eq!(m2.seam_max_mm, m3.seam_max_mm);
    }
}

#[test]
fn breaking_a_tolerance_ends_a_v3_episode_with_its_own_outcome() {
    // The tuned controller stops the torch at the apex (issue measurements): on v3 that is
    // the end of the episode, where v2 lets it finish an unacceptable weld.
    let mut ended = [0; 2];
    for seed in 0..6 {
        let m2 = analytic_episode(&config(&CORNER_TURN_V2, &[]), Variant::Tuned, seed);
        let m3 = analytic_episode(&config(&CORNER_TURN_V3, &[]), Variant::Tuned, seed);
        assert_eq!(m3.completed, m2.acceptable_weld, "seed {seed}");
        match m3.outcome {
            Outcome::SeamOutOfTolerance => ended[0] += 1,
            Outcome::SpeedOutOfBand => ended[1] += 1,
            Outcome::Success => {}
            other => panic!("seed {seed}: {other:?}"),
        }
        if !m3.completed {
            assert!(m3.duration_s >= 5.0 && m3.duration_s < m2.duration_s);
        }
    }
    assert!(ended.iter().sum::<i32>() > 0);
}

#[test]
fn the_job_settings_are_observed() {
    let cfg = config(&CORNER_TURN_V3, &[("turn_offset", 0.22), ("v_ref", 0.009)]);
    let mut env = Env::new(cfg).unwrap();
    let (obs, _) = env.reset(Some(1)).unwrap();
    assert_eq!(env.obs_dim(), 16);
    assert!((obs[15] as f64 * 0.1 - 0.22).abs() < 1e-7);
    assert!((obs[9] as f64 * 0.01 - 0.009).abs() < 1e-7);
}

#[test]
fn the_measured_mpc_follows_an_observed_per_episode_turning_offset() {
    let built = config(&CORNER_TURN_V3, &[]);
    let mut env = Env::new(built.clone()).unwrap();
    env.set_options(&[("turn_offset".to_string(), ConfigValue::Num(0.21))])
        .unwrap();
    let mut mpc = MpcPolicy::new(MpcVariant::Measured, MpcSettings::default(), &built).unwrap();
    let (mut obs, _) = env.reset(Some(3)).unwrap();
    let m = loop {
        let r = env.step(&mpc.act(&obs[..env.obs_dim()]).unwrap()).unwrap();
        obs = r.obs;
        if let Some(m) = r.metrics {
            break m;
        }
    };
    assert!(m.completed && m.acceptable_weld, "{m:?}");
}

#[test]
fn the_weld_speed_channel_is_recomputed_from_the_other_channels() {
    // Along a whole corner (both seams, the turn between) and at a per-episode v_ref: the
    // channel recomputed from the scaled channels is the one the env encoded from its readings.
    use latticeweld_core::env::observation::{ch, weld_speed_channel};
    let c = config(&CORNER_TURN_V3, &[("v_ref", 0.006)]);
    let mut env = Env::new(c.clone()).unwrap();
    let mut tuned = AnalyticPolicy::new(Variant::Tuned, &c).unwrap();
    let (mut obs, _) = env.reset(Some(3)).unwrap();
    let (mut steps, mut turned) = (0, false);
    loop {
        let o = &obs[..env.obs_dim()];
        let recomputed = weld_speed_channel(&c, o);
        assert!(
            (recomputed - o[ch::V_WELD]).abs() < 1e-5,
            "step {steps}: {recomputed} vs {}",
            o[ch::V_WELD]
        );
        turned |= o[ch::HEADING] < -0.5;
        let r = env.step(&tuned.act(o)).unwrap();
        obs = r.obs;
        steps += 1;
        if r.metrics.is_some() {
            break;
        }
    }
    assert!(turned && steps > 300, "{steps} steps");
}
