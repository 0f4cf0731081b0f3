//! `action_period`: an agent that acts less often than the control loop runs. Checked against
//! two other formulations: the same env stepped once per control step with the action held,
//! and (torque actions, no residual) an env whose control period is the action period.

use latticeweld_core::env::tasks::{CORNER_TURN_V2, CORNER_TURN_V3};
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, EpisodeMetrics, TaskDef, ACT_DIM};
use rand::{Rng, SeedableRng};

fn config(task: &'static TaskDef, pairs: &[(&str, ConfigValue)]) -> EnvConfig {
    let pairs: Vec<(String, ConfigValue)> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    EnvConfig::from_pairs(task, &pairs).unwrap()
}

fn num(v: f64) -> ConfigValue {
    ConfigValue::Num(v)
}

/// `n` random actions in [-size, size].
fn actions(seed: u64, n: usize, size: f32) -> Vec<[f32; ACT_DIM]> {
    let mut rng = latticeweld_core::rng::Xoshiro256PlusPlus::seed_from_u64(seed);
    (0..n)
        .map(|_| [(); ACT_DIM].map(|_| rng.random_range(-size..size)))
        .collect()
}

/// The episode's metrics but its return (whose steps differ by design).
fn metrics_but_return(m: Option<EpisodeMetrics>) -> String {
    let m = m.expect("the episode ended");
    format!(
        "{:?}",
        EpisodeMetrics {
            episode_return: 0.0,
            ..m
        }
    )
}

#[test]
fn an_action_period_of_one_control_step_changes_no_bit() {
    for period in [0.0, 0.1] {
        let mut plain = Env::new(config(
            &CORNER_TURN_V3,
            &[
                ("residual", ConfigValue::Str("tuned".into())),
                ("action_mode", ConfigValue::Str("computed_torque".into())),
            ],
        ))
        .unwrap();
        let mut held = Env::new(config(
            &CORNER_TURN_V3,
            &[
                ("residual", ConfigValue::Str("tuned".into())),
                ("action_mode", ConfigValue::Str("computed_torque".into())),
                ("action_period", num(period)),
            ],
        ))
        .unwrap();
        assert_eq!(
            plain.reset(Some(3)).unwrap().0,
            held.reset(Some(3)).unwrap().0
        );
        for a in actions(3, 400, 0.3) {
            let (r, h) = (plain.step(&a).unwrap(), held.step(&a).unwrap());
            assert_eq!(r.obs, h.obs);
            assert_eq!(r.reward.to_bits(), h.reward.to_bits());
            assert_eq!((r.terminated, r.truncated), (h.terminated, h.truncated));
            if r.terminated || r.truncated {
                assert_eq!(format!("{:?}", r.metrics), format!("{:?}", h.metrics));
                break;
            }
        }
    }
}

/// A 10 ms loop with a 0.1 s action period is the 10 ms env stepped ten times per action: the
/// same states and observations, the residual's base acting at every control step, and the
/// step limit counts the agent's steps (300 of them here, 3000 of the 10 ms env's).
#[test]
fn one_step_is_the_control_steps_of_the_period_with_the_action_held() {
    let base = [
        ("residual", ConfigValue::Str("tuned".into())),
        ("action_mode", ConfigValue::Str("computed_torque".into())),
        ("control_dt", num(0.01)),
        ("noise", num(1.0)),
    ];
    let mut fine_options = base.to_vec();
    fine_options.push(("max_episode_steps", num(3000.0)));
    let mut fine = Env::new(config(&CORNER_TURN_V3, &fine_options)).unwrap();
    let mut with_period = base.to_vec();
    with_period.extend([
        ("action_period", num(0.1)),
        ("max_episode_steps", num(300.0)),
    ]);
    let mut held = Env::new(config(&CORNER_TURN_V3, &with_period)).unwrap();
    assert_eq!(
        fine.reset(Some(5)).unwrap().0,
        held.reset(Some(5)).unwrap().0
    );
    let mut agent_steps = 0;
    'episode: for a in actions(5, 400, 0.05) {
        let h = held.step(&a).unwrap();
        agent_steps += 1;
        for k in 0..10 {
            let r = fine.step(&a).unwrap();
            if r.terminated || r.truncated {
                assert_eq!(r.obs, h.obs);
                assert_eq!((r.terminated, r.truncated), (h.terminated, h.truncated));
                assert_eq!(metrics_but_return(r.metrics), metrics_but_return(h.metrics));
                assert_eq!(fine.state, held.state);
                break 'episode;
            }
            if k == 9 {
                assert_eq!(r.obs, h.obs, "agent step {agent_steps}");
                assert_eq!(fine.state, held.state);
                assert!(!h.terminated && !h.truncated);
            }
        }
    }
    assert!(agent_steps > 10, "{agent_steps} agent steps");
}

/// Torque actions without a residual: holding one for ten 10 ms control steps is one 0.1 s
/// control step (same substeps, same torques), so the states, the seam and speed channels,
/// the rewards and the episode's end all agree with the 0.1 s env.
#[test]
fn with_torque_actions_it_is_the_env_whose_control_period_is_the_action_period() {
    let mut coarse = Env::new(config(&CORNER_TURN_V3, &[])).unwrap();
    let mut held = Env::new(config(
        &CORNER_TURN_V3,
        &[("control_dt", num(0.01)), ("action_period", num(0.1))],
    ))
    .unwrap();
    coarse.reset(Some(8)).unwrap();
    held.reset(Some(8)).unwrap();
    // Odometry integrates the measured wheel speeds once per control step, so its two
    // channels (10, 11) and the clock's rounding (12) differ; the rest is the plant's.
    let same = [0usize, 1, 2, 3, 4, 5, 6, 7, 8, 9, 13, 14, 15];
    let mut ended = false;
    for (i, a) in actions(8, 3000, 0.3).into_iter().enumerate() {
        let (c, h) = (coarse.step(&a).unwrap(), held.step(&a).unwrap());
        assert_eq!(coarse.state, held.state, "step {i}");
        for k in same {
            assert_eq!(c.obs[k], h.obs[k], "step {i}, channel {k}");
        }
        assert!(
            (c.reward - h.reward).abs() <= 1e-12 * c.reward.abs().max(1.0),
            "step {i}: {} vs {}",
            c.reward,
            h.reward
        );
        assert_eq!(
            (c.terminated, c.truncated),
            (h.terminated, h.truncated),
            "step {i}"
        );
        if c.terminated || c.truncated {
            let (mc, mh) = (c.metrics.unwrap(), h.metrics.unwrap());
            assert_eq!(mc.outcome, mh.outcome);
            assert_eq!(mc.seam_max_mm, mh.seam_max_mm);
            ended = true;
            break;
        }
    }
    assert!(ended, "random actions end the episode within 3000 steps");
}

#[test]
fn an_action_period_that_is_not_a_whole_number_of_control_steps_is_refused() {
    for (control_dt, period) in [
        (0.1, 0.05),
        (0.1, 0.15),
        (0.01, 0.015),
        (0.1, 1.5),
        (0.1, -0.1),
    ] {
        let pairs = vec![
            ("control_dt".to_string(), num(control_dt)),
            ("action_period".to_string(), num(period)),
        ];
        let err = EnvConfig::from_pairs(&CORNER_TURN_V2, &pairs)
            .unwrap_err()
            .to_string();
        assert!(err.contains("action_period"), "{err}");
    }
    for (control_dt, period, k) in [
        (0.1, 0.2, 2),
        (0.01, 0.1, 10),
        (0.02, 0.1, 5),
        (0.1, 0.0, 1),
    ] {
        let pairs = vec![
            ("control_dt".to_string(), num(control_dt)),
            ("action_period".to_string(), num(period)),
        ];
        let c = EnvConfig::from_pairs(&CORNER_TURN_V2, &pairs).unwrap();
        assert_eq!(c.control_steps_per_action(), k);
    }
}

#[test]
fn the_step_limit_counts_the_agents_steps() {
    let mut env = Env::new(config(
        &CORNER_TURN_V3,
        &[
            ("control_dt", num(0.01)),
            ("action_period", num(0.1)),
            ("max_episode_steps", num(5.0)),
        ],
    ))
    .unwrap();
    env.reset(Some(1)).unwrap();
    for step in 1..=5 {
        let r = env.step(&[0.0; ACT_DIM]).unwrap();
        assert_eq!(r.truncated, step == 5, "step {step}");
        assert!(!r.terminated);
        if let Some(m) = r.metrics {
            assert_eq!(m.steps, 50, "control steps");
            assert!((m.duration_s - 0.5).abs() < 1e-12);
        }
    }
    assert!(env.step(&[0.0; ACT_DIM]).is_err(), "the episode has ended");
}
