//! Env logic: determinism, batch equivalence at any thread count and split, invalid input
//! leaving the state unchanged, snapshots, and the analytic policies completing the tasks.

use latticeweld_core::batch::{AutoresetMode, BatchEnv, BatchOut};
use latticeweld_core::control::Variant;
use latticeweld_core::env::tasks::{CORNER_TURN_V0, STRAIGHT_SEAM_V0};
use latticeweld_core::env::BASE_OBS_DIM as OBS_DIM;
use latticeweld_core::env::{
    ConfigValue, Env, EnvConfig, EpisodeMetrics, Outcome, StepInfo, ACT_DIM,
};
use latticeweld_core::policy::{AnalyticPolicy, BatchPolicy};
use rand::{Rng, SeedableRng};

fn random_actions(seed: u64, n: usize) -> Vec<f32> {
    let mut rng = latticeweld_core::rng::Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..n * ACT_DIM)
        .map(|_| rng.random_range(-0.05f32..0.05))
        .collect()
}

fn noisy_config(task: &'static latticeweld_core::env::TaskDef) -> EnvConfig {
    EnvConfig::from_pairs(
        task,
        &[
            ("noise".into(), ConfigValue::Num(1.0)),
            ("mismatch".into(), ConfigValue::Num(0.2)),
            ("init_spread".into(), ConfigValue::Num(1.0)),
            ("max_episode_steps".into(), ConfigValue::Num(40.0)),
        ],
    )
    .unwrap()
}

struct Buffers {
    obs: Vec<f32>,
    rew: Vec<f64>,
    term: Vec<bool>,
    trunc: Vec<bool>,
    infos: Vec<StepInfo>,
    metrics: Vec<Option<EpisodeMetrics>>,
    final_obs: Vec<f32>,
    reset: Vec<bool>,
}

impl Buffers {
    fn new(n: usize) -> Self {
        Self {
            obs: vec![0.0; n * OBS_DIM],
            rew: vec![0.0; n],
            term: vec![false; n],
            trunc: vec![false; n],
            infos: vec![StepInfo::default(); n],
            metrics: vec![None; n],
            final_obs: vec![0.0; n * OBS_DIM],
            reset: vec![false; n],
        }
    }
    fn out(&mut self) -> BatchOut<'_> {
        BatchOut {
            obs: &mut self.obs,
            rewards: &mut self.rew,
            terminated: &mut self.term,
            truncated: &mut self.trunc,
            infos: &mut self.infos,
            metrics: &mut self.metrics,
            final_obs: &mut self.final_obs,
            was_reset: &mut self.reset,
        }
    }
}

#[test]
fn same_seed_and_actions_give_bit_identical_rollouts() {
    for task in [&CORNER_TURN_V0, &STRAIGHT_SEAM_V0] {
        let cfg = noisy_config(task);
        let run = || {
            let mut env = Env::new(cfg.clone()).unwrap();
            let (o, _) = env.reset(Some(42)).unwrap();
            let mut trace: Vec<u32> = o.iter().map(|v| v.to_bits()).collect();
            for a in random_actions(1, 30).chunks(3) {
                let r = env.step(a).unwrap();
                trace.extend(r.obs[..OBS_DIM].iter().map(|v| v.to_bits()));
                trace.push(r.reward.to_bits() as u32);
            }
            trace
        };
        assert_eq!(run(), run());
    }
}

#[test]
fn batch_matches_single_envs_at_any_thread_count() {
    let n = 7;
    let cfg = noisy_config(&CORNER_TURN_V0);
    let seeds: Vec<u64> = (0..n as u64).map(|i| 100 + i).collect();
    let steps = 60; // crosses the 40-step time limit, so autoreset is exercised
    let actions: Vec<Vec<f32>> = (0..steps).map(|k| random_actions(k as u64, n)).collect();

    // Reference: n single envs with NEXT_STEP autoreset done by hand.
    let mut reference: Vec<Vec<f32>> = Vec::new();
    let mut envs: Vec<Env> = (0..n).map(|_| Env::new(cfg.clone()).unwrap()).collect();
    for (i, e) in envs.iter_mut().enumerate() {
        e.reset(Some(seeds[i])).unwrap();
    }
    for a in &actions {
        let mut obs = Vec::new();
        for (i, e) in envs.iter_mut().enumerate() {
            if e.is_done() {
                obs.extend(&e.reset(None).unwrap().0[..OBS_DIM]);
            } else {
                obs.extend(&e.step(&a[i * 3..i * 3 + 3]).unwrap().obs[..OBS_DIM]);
            }
        }
        reference.push(obs);
    }

    for threads in [1, 2, 3, 8] {
        let mut batch = BatchEnv::new(cfg.clone(), n, threads, AutoresetMode::NextStep).unwrap();
        let mut buf = Buffers::new(n);
        let mut infos = vec![StepInfo::default(); n];
        batch
            .reset(Some(&seeds), None, &mut buf.obs, &mut infos)
            .unwrap();
        for (k, a) in actions.iter().enumerate() {
            batch.step(a, buf.out()).unwrap();
            assert_eq!(
                buf.obs.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                reference[k].iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "threads {threads}, step {k}"
            );
        }
    }
}

#[test]
fn invalid_actions_leave_the_env_unchanged() {
    let mut env = Env::new(EnvConfig::new(&CORNER_TURN_V0)).unwrap();
    env.reset(Some(3)).unwrap();
    let before = env.snapshot();
    assert!(env
        .step(&[f32::NAN, 0.0, 0.0])
        .unwrap_err()
        .to_string()
        .contains("action[0]"));
    assert!(env
        .step(&[0.0, 0.0])
        .unwrap_err()
        .to_string()
        .contains("action"));
    assert!(env.step(&[0.0, f32::INFINITY, 0.0]).is_err());
    assert_eq!(before, env.snapshot());
    env.step(&[0.0, 0.0, 0.0]).unwrap();
}

#[test]
fn batch_rejects_bad_actions_naming_the_env_and_steps_nothing() {
    let n = 4;
    let mut batch = BatchEnv::new(
        EnvConfig::new(&CORNER_TURN_V0),
        n,
        2,
        AutoresetMode::NextStep,
    )
    .unwrap();
    let mut buf = Buffers::new(n);
    let mut infos = vec![StepInfo::default(); n];
    batch
        .reset(Some(&[1, 2, 3, 4]), None, &mut buf.obs, &mut infos)
        .unwrap();
    let snaps: Vec<Vec<u8>> = batch.envs.iter().map(|e| e.snapshot()).collect();
    let mut a = vec![0.0f32; n * 3];
    a[2 * 3 + 1] = f32::NAN;
    let err = batch.step(&a, buf.out()).unwrap_err().to_string();
    assert!(err.contains("env 2"), "{err}");
    assert_eq!(
        snaps,
        batch.envs.iter().map(|e| e.snapshot()).collect::<Vec<_>>()
    );
}

#[test]
fn snapshot_round_trip_continues_identically() {
    let cfg = noisy_config(&STRAIGHT_SEAM_V0);
    let mut env = Env::new(cfg.clone()).unwrap();
    env.reset(Some(9)).unwrap();
    for a in random_actions(2, 5).chunks(3) {
        env.step(a).unwrap();
    }
    let mut copy = Env::new(cfg).unwrap();
    copy.restore(&env.snapshot()).unwrap();
    for a in random_actions(3, 10).chunks(3) {
        let (r1, r2) = (env.step(a).unwrap(), copy.step(a).unwrap());
        assert_eq!(r1.obs, r2.obs);
        assert_eq!(r1.reward.to_bits(), r2.reward.to_bits());
    }
}

fn rollout(variant: Variant, cfg: &EnvConfig, seed: u64) -> EpisodeMetrics {
    let mut env = Env::new(cfg.clone()).unwrap();
    let mut pol = AnalyticPolicy::new(variant, cfg).unwrap();
    let (mut obs, _) = env.reset(Some(seed)).unwrap();
    loop {
        let r = env.step(&pol.act(&obs)).unwrap();
        obs = r.obs;
        if let Some(m) = r.metrics {
            return m;
        }
    }
}

#[test]
fn analytic_policies_complete_both_tasks_at_nominal() {
    for task in [&CORNER_TURN_V0, &STRAIGHT_SEAM_V0] {
        for variant in [Variant::Paper, Variant::Tuned] {
            for seed in 0..3 {
                let m = rollout(variant, &EnvConfig::new(task), seed);
                assert_eq!(
                    m.outcome,
                    Outcome::Success,
                    "{task:?} {variant:?} seed {seed}: {m:?}"
                );
                assert!(m.constraint_violation < 1e-9);
            }
        }
    }
}

#[test]
fn batch_policy_equals_single_policies() {
    let n = 5;
    let cfg = EnvConfig::new(&CORNER_TURN_V0);
    let mut batch = BatchPolicy::new(Variant::Tuned, &cfg, n, 2).unwrap();
    let mut singles: Vec<AnalyticPolicy> = (0..n)
        .map(|_| AnalyticPolicy::new(Variant::Tuned, &cfg).unwrap())
        .collect();
    let mut envs: Vec<Env> = (0..n).map(|_| Env::new(cfg.clone()).unwrap()).collect();
    let mut obs: Vec<f32> = envs
        .iter_mut()
        .enumerate()
        .flat_map(|(i, e)| e.reset(Some(i as u64)).unwrap().0[..OBS_DIM].to_vec())
        .collect();
    let mut actions = vec![0.0f32; n * 3];
    for _ in 0..50 {
        batch.predict(&obs, None, &mut actions).unwrap();
        for i in 0..n {
            assert_eq!(
                &actions[i * 3..i * 3 + 3],
                &singles[i].act(&obs[i * OBS_DIM..(i + 1) * OBS_DIM])
            );
        }
        obs = envs
            .iter_mut()
            .enumerate()
            .flat_map(|(i, e)| e.step(&actions[i * 3..i * 3 + 3]).unwrap().obs[..OBS_DIM].to_vec())
            .collect();
    }
}

#[test]
fn config_errors_name_the_option_and_range() {
    let bad = |k: &str, v: ConfigValue| {
        EnvConfig::from_pairs(&CORNER_TURN_V0, &[(k.into(), v)])
            .unwrap_err()
            .to_string()
    };
    assert!(bad("control_dt", ConfigValue::Num(0.015)).contains("whole multiple"));
    assert!(bad("mismatch", ConfigValue::Num(0.9)).contains("[0, 0.5]"));
    assert!(bad("noise", ConfigValue::Num(-1.0)).contains("noise"));
    assert!(bad("noise.x_s", ConfigValue::Num(f64::NAN)).contains("noise.x_s"));
    assert!(bad("params.m_c", ConfigValue::Num(0.0)).contains("m_c"));
    assert!(bad("action_mode", ConfigValue::Str("fast".into())).contains("computed_torque"));
    assert!(bad("bogus", ConfigValue::Num(1.0)).contains("control_dt"));
}

fn trajectory(env: &mut Env, seed: u64, steps: usize) -> Vec<u64> {
    let (obs, _) = env.reset(Some(seed)).unwrap();
    let mut out: Vec<u64> = obs.iter().map(|v| v.to_bits() as u64).collect();
    for a in random_actions(seed, steps).chunks(ACT_DIM) {
        let r = env.step(a).unwrap();
        out.extend(r.obs.iter().map(|v| v.to_bits() as u64));
        out.push(r.reward.to_bits());
        if r.terminated || r.truncated {
            break;
        }
    }
    out
}

fn pairs(items: &[(&str, ConfigValue)]) -> Vec<(String, ConfigValue)> {
    items
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

#[test]
fn set_options_then_reset_equals_an_env_built_with_them() {
    let opts = pairs(&[
        ("noise", ConfigValue::Num(1.0)),
        ("mismatch", ConfigValue::Num(0.2)),
        ("v_ref_range", ConfigValue::Range(0.006, 0.009)),
        ("turn_offset", ConfigValue::Num(0.24)),
        ("max_episode_steps", ConfigValue::Num(30.0)),
    ]);
    let mut changed = Env::new(EnvConfig::new(&CORNER_TURN_V0)).unwrap();
    let before = trajectory(&mut changed, 3, 50);
    changed.set_options(&opts).unwrap();
    let mut built = Env::new(EnvConfig::from_pairs(&CORNER_TURN_V0, &opts).unwrap()).unwrap();
    let after = trajectory(&mut changed, 5, 50);
    assert_eq!(after, trajectory(&mut built, 5, 50));
    assert_ne!(before, after);
    // A value ends the option's draw.
    changed
        .set_options(&pairs(&[("v_ref", ConfigValue::Num(0.007))]))
        .unwrap();
    assert!(changed.config().draws.iter().all(|d| d.0 != "v_ref"));
}

#[test]
fn set_options_refuses_fixed_or_invalid_options_and_changes_nothing() {
    let mut env = Env::new(EnvConfig::new(&CORNER_TURN_V0)).unwrap();
    let reference = trajectory(&mut env.clone(), 1, 40);
    for (name, value) in [
        ("control_dt", ConfigValue::Num(0.05)),
        ("action_mode", ConfigValue::Str("computed_torque".into())),
        ("params.m_c", ConfigValue::Num(10.0)),
        ("residual", ConfigValue::Str("paper".into())),
        ("noise", ConfigValue::Num(-1.0)),
        ("turn_offset", ConfigValue::Num(0.9)),
    ] {
        // Valid options before the bad one must not be applied either.
        let batch = pairs(&[("noise", ConfigValue::Num(1.0)), (name, value)]);
        let err = env.set_options(&batch).unwrap_err().to_string();
        assert!(
            err.contains(name.split('.').next().unwrap()),
            "{name}: {err}"
        );
    }
    assert_eq!(trajectory(&mut env, 1, 40), reference);
}

#[test]
fn a_snapshot_restores_its_episode_after_set_options() {
    let opts = pairs(&[
        ("noise", ConfigValue::Num(1.0)),
        ("v_ref", ConfigValue::Num(0.008)),
    ]);
    let mut env = Env::new(EnvConfig::new(&CORNER_TURN_V0)).unwrap();
    env.set_options(&opts).unwrap();
    env.reset(Some(9)).unwrap();
    let actions = random_actions(9, 40);
    for a in actions[..20 * ACT_DIM].chunks(ACT_DIM) {
        env.step(a).unwrap();
    }
    let snap = env.snapshot();
    // Later options do not change the running episode, nor its restored copy.
    env.set_options(&pairs(&[("noise", ConfigValue::Num(0.0))]))
        .unwrap();
    let mut copy = env.clone();
    copy.restore(&snap).unwrap();
    for a in actions[20 * ACT_DIM..].chunks(ACT_DIM) {
        let (x, y) = (env.step(a).unwrap(), copy.step(a).unwrap());
        assert_eq!(x.obs, y.obs);
        assert_eq!(x.reward.to_bits(), y.reward.to_bits());
    }
}

#[test]
fn batch_set_options_changes_only_the_masked_envs() {
    let mut batch = BatchEnv::new(
        EnvConfig::new(&CORNER_TURN_V0),
        3,
        2,
        AutoresetMode::NextStep,
    )
    .unwrap();
    let mask = [false, true, false];
    let bad = pairs(&[
        ("noise", ConfigValue::Num(1.0)),
        ("physics_dt", ConfigValue::Num(0.005)),
    ]);
    assert!(batch.set_options(&bad, Some(&mask)).is_err());
    assert!(batch.envs.iter().all(|e| e.config().noise_scale == 0.0));
    batch
        .set_options(&pairs(&[("noise", ConfigValue::Num(1.0))]), Some(&mask))
        .unwrap();
    let scales: Vec<f64> = batch.envs.iter().map(|e| e.config().noise_scale).collect();
    assert_eq!(scales, [0.0, 1.0, 0.0]);
    assert!(batch.set_options(&[], Some(&[true])).is_err());
}

#[test]
fn a_batch_step_is_bounded_in_work() {
    let fine = EnvConfig::from_pairs(
        &CORNER_TURN_V0,
        &pairs(&[("physics_dt", ConfigValue::Num(1e-4))]),
    )
    .unwrap();
    let err = BatchEnv::new(fine.clone(), 33555, 1, AutoresetMode::NextStep)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("num_envs") && err.contains("[1, 33554]"),
        "{err}"
    );
    assert!(BatchEnv::new(fine, 33554, 1, AutoresetMode::NextStep).is_ok());
}
