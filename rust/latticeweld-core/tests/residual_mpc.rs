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
