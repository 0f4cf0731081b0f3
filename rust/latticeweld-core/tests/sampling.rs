//! `sampling = "control_step"`: the same plant and observations as the default per-substep
//! sampling, metrics sampled once per control step, and episodes that end no earlier.

use latticeweld_core::control::Variant;
use latticeweld_core::env::tasks::{CORNER_TURN_V2, LATTICE_CELL_V0, STRAIGHT_SEAM_V0};
use latticeweld_core::env::{
    ConfigValue, Env, EnvConfig, EpisodeMetrics, Outcome, TaskDef, ACT_DIM,
};
use latticeweld_core::policy::AnalyticPolicy;
use rand::{Rng, SeedableRng};

fn config(task: &'static TaskDef, sampling: &str, extra: &[(&str, ConfigValue)]) -> EnvConfig {
    let mut pairs = vec![("sampling".to_string(), ConfigValue::Str(sampling.into()))];
    pairs.extend(extra.iter().map(|(k, v)| (k.to_string(), v.clone())));
    EnvConfig::from_pairs(task, &pairs).unwrap()
}

/// Steps both envs with the same actions (random, or the tuned controller's on the
/// per-substep env's observation) until either ends; returns (steps, metrics) of each.
fn side_by_side(
    task: &'static TaskDef,
    extra: &[(&str, ConfigValue)],
    seed: u64,
    analytic: bool,
) -> ((u32, EpisodeMetrics), (u32, EpisodeMetrics)) {
    let mut fine = Env::new(config(task, "substep", extra)).unwrap();
    let mut coarse = Env::new(config(task, "control_step", extra)).unwrap();
    let d = fine.obs_dim();
    let (mut obs, _) = fine.reset(Some(seed)).unwrap();
    let (mut obs_c, _) = coarse.reset(Some(seed)).unwrap();
    assert_eq!(obs[..d], obs_c[..d]);
    let mut policy = analytic.then(|| AnalyticPolicy::new(Variant::Tuned, fine.config()).unwrap());
    let mut rng = latticeweld_core::rng::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut actions = Vec::new();
    let fine_end = loop {
        let a: [f32; ACT_DIM] = match policy.as_mut() {
            Some(p) => p.act(&obs[..d]),
            None => [(); ACT_DIM].map(|_| rng.random_range(-0.3f32..0.3)),
        };
        actions.push(a);
        let r = fine.step(&a).unwrap();
        let rc = coarse.step(&a).unwrap();
        obs = r.obs;
        obs_c = rc.obs;
        if let Some(m) = r.metrics {
            if let Some(mc) = rc.metrics {
                let steps = actions.len() as u32;
                return ((steps, m), (steps, mc));
            }
            break (actions.len() as u32, m);
        }
        // The plant and the sensors do not depend on the sampling.
        assert_eq!(fine.state, coarse.state, "step {}", actions.len());
        assert_eq!(r.obs[..d], rc.obs[..d], "step {}", actions.len());
        assert!(
            rc.metrics.is_none(),
            "control_step ended first, step {}",
            actions.len()
        );
    };
    // The control-step env goes on with the controller's actions on its own observations.
    let mut obs = obs_c;
    let coarse_end = loop {
        let a = match policy.as_mut() {
            Some(p) => p.act(&obs[..d]),
            None => [(); ACT_DIM].map(|_| rng.random_range(-0.3f32..0.3)),
        };
        let r = coarse.step(&a).unwrap();
        obs = r.obs;
        if let Some(m) = r.metrics {
            break (m.steps, m);
        }
    };
    (fine_end, coarse_end)
}

#[test]
fn random_episodes_end_no_earlier_and_mostly_alike_under_control_step_sampling() {
    let mut alike = 0;
    for seed in 0..20 {
        for task in [&CORNER_TURN_V2, &STRAIGHT_SEAM_V0, &LATTICE_CELL_V0] {
            let ((fine_steps, fine), (coarse_steps, coarse)) = side_by_side(task, &[], seed, false);
            assert!(
                coarse_steps >= fine_steps,
                "seed {seed}: {fine:?} {coarse:?}"
            );
            alike += (coarse_steps == fine_steps && coarse.outcome == fine.outcome) as u32;
        }
    }
    // An excursion past a bound that starts and ends within one control period goes unseen;
    // under random actions failures are not that brief.
    assert!(alike >= 54, "{alike} of 60 episodes ended alike");
}

#[test]
fn the_tuned_controller_scores_alike_under_both_samplings() {
    for (task, extra) in [
        (&CORNER_TURN_V2, vec![]),
        (&CORNER_TURN_V2, vec![("noise", ConfigValue::Num(1.0))]),
        (&LATTICE_CELL_V0, vec![]),
    ] {
        let ((fine_steps, fine), (coarse_steps, coarse)) = side_by_side(task, &extra, 4, true);
        assert_eq!(
            (fine.outcome, coarse.outcome),
            (Outcome::Success, Outcome::Success)
        );
        // Success is seen at the end of the same control step.
        assert_eq!(fine_steps, coarse_steps, "{fine:?} {coarse:?}");
        let close = |a: f64, b: f64, rel: f64| (a - b).abs() <= rel * a.abs().max(b.abs());
        assert!(
            close(fine.energy_j, coarse.energy_j, 0.01),
            "{fine:?} {coarse:?}"
        );
        assert!(
            close(fine.seam_rms_mm, coarse.seam_rms_mm, 0.1),
            "{fine:?} {coarse:?}"
        );
        assert!(
            close(fine.p0_drift_max_mm, coarse.p0_drift_max_mm, 0.1),
            "{fine:?} {coarse:?}"
        );
        assert!(close(fine.duration_s, coarse.duration_s, 1e-12));
        assert!(
            (fine.speed_rmse_mm_s - coarse.speed_rmse_mm_s).abs() < 0.1,
            "{fine:?} {coarse:?}"
        );
    }
}

#[test]
fn section_times_add_up_to_the_welding_time_under_both_samplings() {
    for sampling in ["substep", "control_step"] {
        let cfg = config(&LATTICE_CELL_V0, sampling, &[]);
        let mut env = Env::new(cfg.clone()).unwrap();
        let mut policy = AnalyticPolicy::new(Variant::Tuned, &cfg).unwrap();
        let (mut obs, _) = env.reset(Some(1)).unwrap();
        let m = loop {
            let r = env.step(&policy.act(&obs[..env.obs_dim()])).unwrap();
            obs = r.obs;
            if let Some(m) = r.metrics {
                break m;
            }
        };
        assert_eq!(m.outcome, Outcome::Success, "{sampling}");
        let welded: f64 = env.section_metrics().iter().map(|s| s.time_s).sum();
        // Welding starts a little after the episode does (the arc start).
        assert!(
            welded <= m.duration_s + 1e-9,
            "{sampling}: {welded} > {}",
            m.duration_s
        );
        assert!(
            welded > 0.9 * m.duration_s,
            "{sampling}: {welded} of {}",
            m.duration_s
        );
    }
}

#[test]
fn sampling_is_fixed_and_named_in_its_error() {
    let mut cfg = EnvConfig::new(&CORNER_TURN_V2);
    let err = cfg
        .set("sampling", &ConfigValue::Str("sometimes".into()))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("sampling") && err.contains("'control_step'"),
        "{err}"
    );
    let mut env = Env::new(config(&CORNER_TURN_V2, "substep", &[])).unwrap();
    let err = env
        .set_options(&[("sampling".into(), ConfigValue::Str("control_step".into()))])
        .unwrap_err()
        .to_string();
    assert!(err.contains("fixed"), "{err}");
}
