//! The MPC as a residual env's prior (`residual = "mpc"`): with a zero policy the env is the
//! MPC acting on a plain env (a second formulation: the policy outside the env), the
//! policy's part moves the plant, a snapshot mid-episode continues bit for bit, and torque
//! actions or other tasks are refused by name.

use latticeweld_core::env::tasks::{CORNER_TURN_V3, STRAIGHT_SEAM_V0};
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, ACT_DIM};
use latticeweld_core::make_env;
use latticeweld_core::mpc::{MpcPolicy, MpcSettings, MpcVariant};

fn config(residual: bool, pairs: &[(&str, ConfigValue)]) -> EnvConfig {
    let mut all: Vec<(String, ConfigValue)> = vec![(
        "action_mode".into(),
        ConfigValue::Str("computed_torque".into()),
    )];
    if residual {
        all.push(("residual".into(), ConfigValue::Str("mpc".into())));
    }
    all.extend(pairs.iter().map(|(k, v)| (k.to_string(), v.clone())));
    EnvConfig::from_pairs(&CORNER_TURN_V3, &all).unwrap()
}

/// Observations (as bits) of up to `steps` control steps, until the episode ends.
fn run(
    env: &mut Env,
    seed: u64,
    steps: usize,
    act: &mut dyn FnMut(&[f32]) -> [f32; ACT_DIM],
) -> Vec<u32> {
    let (mut obs, _) = env.reset(Some(seed)).unwrap();
    let mut bits = Vec::new();
    for _ in 0..steps {
        let a = act(&obs[..env.obs_dim()]);
        let r = env.step(&a).unwrap();
        obs = r.obs;
        bits.extend(obs[..env.obs_dim()].iter().map(|v| v.to_bits()));
        if r.terminated || r.truncated {
            break;
        }
    }
    bits
}

#[test]
fn a_zero_residual_is_the_mpc_acting_on_a_plain_env() {
    let options = [
        ("noise", ConfigValue::Num(1.0)),
        ("measurement_delay", ConfigValue::Num(1.0)),
        ("actuator_lag", ConfigValue::Num(0.01)),
    ];
    let plain = config(false, &options);
    let mut env = make_env(plain.clone()).unwrap();
    let mut mpc = MpcPolicy::new(MpcVariant::Measured, MpcSettings::default(), &plain).unwrap();
    let reference = run(&mut env, 3, 400, &mut |obs| mpc.act(obs).unwrap());
    let mut residual = make_env(config(true, &options)).unwrap();
    assert!(residual.has_prior());
    let got = run(&mut residual, 3, 400, &mut |_| [0.0; ACT_DIM]);
    assert_eq!(got.len(), reference.len());
    assert!(
        got == reference,
        "a zero residual must reproduce the MPC bit for bit"
    );
    // A second episode of the same env starts the MPC afresh: the same trajectory again.
    assert!(run(&mut residual, 3, 400, &mut |_| [0.0; ACT_DIM]) == reference);
}

#[test]
fn the_policy_part_is_added_at_residual_scale_and_recorded_by_the_mpc() {
    let mut zero = make_env(config(true, &[])).unwrap();
    let base = run(&mut zero, 1, 60, &mut |_| [0.0; ACT_DIM]);
    let mut pushed = make_env(config(true, &[])).unwrap();
    let moved = run(&mut pushed, 1, 60, &mut |_| [0.3, 0.3, 0.0]);
    assert_eq!(moved.len(), base.len());
    assert_ne!(base, moved, "the policy's part must reach the plant");
}

#[test]
fn a_snapshot_mid_episode_continues_bit_for_bit() {
    let options = [
        ("noise", ConfigValue::Num(1.0)),
        ("measurement_delay", ConfigValue::Num(1.0)),
    ];
    let mut env = make_env(config(true, &options)).unwrap();
    env.reset(Some(5)).unwrap();
    let push = |k: usize| {
        [
            0.2 * ((k % 7) as f32 / 7.0 - 0.5),
            0.05,
            -0.1 * ((k % 3) as f32 - 1.0),
        ]
    };
    for k in 0..150 {
        env.step(&push(k)).unwrap();
    }
    let snap = env.snapshot();
    let continue_from = |e: &mut Env| -> Vec<u32> {
        (150..300)
            .flat_map(|k| {
                let r = e.step(&push(k)).unwrap();
                r.obs[..e.obs_dim()]
                    .iter()
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let mut copy = make_env(config(true, &options)).unwrap();
    copy.reset(Some(99)).unwrap(); // another episode, replaced by the snapshot's
    copy.restore(&snap).unwrap();
    let expected = continue_from(&mut env);
    assert!(continue_from(&mut copy) == expected);
}

#[test]
fn torque_actions_and_other_tasks_are_refused_by_name() {
    let torque = EnvConfig::from_pairs(
        &CORNER_TURN_V3,
        &[("residual".into(), ConfigValue::Str("mpc".into()))],
    )
    .unwrap();
    let err = make_env(torque).unwrap_err().to_string();
    assert!(
        err.contains("residual") && err.contains("computed_torque"),
        "{err}"
    );
    let straight = EnvConfig::from_pairs(
        &STRAIGHT_SEAM_V0,
        &[
            ("residual".into(), ConfigValue::Str("mpc".into())),
            (
                "action_mode".into(),
                ConfigValue::Str("computed_torque".into()),
            ),
        ],
    );
    let err = match straight {
        Ok(c) => make_env(c).unwrap_err().to_string(),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("task") && err.contains("CornerTurn"), "{err}");
}

/// At a control period shorter than the MPC's 0.1 s block, the MPC applies its block's input
/// at every control step of the block, so a constant residual adds the same k × action to it
/// at each: the MPC's share of the applied action (applied − k × action) stays constant
/// within each block, and a small constant residual is a disturbance the MPC rejects, as it
/// is at 0.1 s, not one that grows step by step through the block.
#[test]
fn a_residual_is_added_to_the_mpcs_block_not_accumulated_into_it() {
    let residual = [0.1f32, 0.1, 0.0];
    let k = 0.1f32; // the default residual_scale
    for control_dt in [0.01, 0.1] {
        let steps = (100.0 / control_dt) as usize; // 100 s; the corner takes about 68 s
        let mut env = make_env(config(
            true,
            &[
                ("control_dt", ConfigValue::Num(control_dt)),
                ("max_episode_steps", ConfigValue::Num(steps as f64)),
            ],
        ))
        .unwrap();
        let block_steps = (0.1 / control_dt).round() as usize;
        env.reset(Some(10_000)).unwrap();
        let mut shares = Vec::new();
        let mut outcome = None;
        for step in 0..steps {
            let r = env.step(&residual).unwrap();
            let share: Vec<f32> = (0..2)
                .map(|i| r.info.applied_action[i] - k * residual[i])
                .collect();
            shares.push(share);
            if step % block_steps == block_steps - 1 {
                let block = &shares[shares.len() - block_steps..];
                for s in block {
                    for i in 0..2 {
                        assert!(
                            (s[i] - block[0][i]).abs() < 1e-6,
                            "control_dt {control_dt}, step {step}: {block:?}"
                        );
                    }
                }
            }
            if r.terminated || r.truncated {
                outcome = Some(env.episode_metrics().outcome);
                break;
            }
        }
        // The MPC welds through the bias at both periods.
        assert!(
            matches!(
                outcome,
                None | Some(latticeweld_core::env::Outcome::Success)
            ),
            "control_dt {control_dt}: {outcome:?}"
        );
    }
}
