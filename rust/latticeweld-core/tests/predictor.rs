//! The observation predictor against the env itself (CornerTurn-v2, whose episode goes on
//! past a tolerance): on a robot with a one-period
//! measurement delay, the observation it predicts from the delayed one and its own commands
//! is the undelayed env's (same seed, same actions) far more closely than the delayed
//! observation is; without a delay and at the filter's gain 1 it changes nothing; bad input
//! is refused and leaves it as it was.

use latticeweld_core::control::Variant;
use latticeweld_core::env::observation::{ch, CHANNELS};
use latticeweld_core::env::tasks::{CORNER_TURN_V2, LATTICE_CELL_V0};
use latticeweld_core::env::{ConfigValue, Env, EnvConfig};
use latticeweld_core::mpc::predictor::BatchPredictor;
use latticeweld_core::mpc::ObservationPredictor;
use latticeweld_core::policy::AnalyticPolicy;

fn config(delay: f64, extra: &[(&str, f64)]) -> EnvConfig {
    let mut pairs = vec![
        (
            "action_mode".to_string(),
            ConfigValue::Str("computed_torque".into()),
        ),
        ("measurement_delay".to_string(), ConfigValue::Num(delay)),
    ];
    pairs.extend(
        extra
            .iter()
            .map(|(k, v)| (k.to_string(), ConfigValue::Num(*v))),
    );
    EnvConfig::from_pairs(&CORNER_TURN_V2, &pairs).unwrap()
}

/// A corner driven by the tuned controller on the `reference` robot's observations, the same
/// actions applied to the `observed` twin: per step, (reference, observed, predicted from the
/// observed).
fn drive_twins(
    reference: &EnvConfig,
    observed: &EnvConfig,
    mut predictor: ObservationPredictor,
) -> Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> {
    let mut ref_env = Env::new(reference.clone()).unwrap();
    let mut obs_env = Env::new(observed.clone()).unwrap();
    let mut tuned = AnalyticPolicy::new(Variant::Tuned, reference).unwrap();
    let d = ref_env.obs_dim();
    let (mut seen_ref, _) = ref_env.reset(Some(4)).unwrap();
    let (mut seen, _) = obs_env.reset(Some(4)).unwrap();
    let mut out = Vec::new();
    for _ in 0..400 {
        let mut predicted = vec![0f32; d];
        predictor.predict(&seen[..d], &mut predicted).unwrap();
        out.push((seen_ref[..d].to_vec(), seen[..d].to_vec(), predicted));
        let action = tuned.act(&seen_ref[..d]);
        predictor.record(&action).unwrap();
        let (a, b) = (
            ref_env.step(&action).unwrap(),
            obs_env.step(&action).unwrap(),
        );
        assert!(
            a.metrics.is_none() && b.metrics.is_none(),
            "the corner ended early"
        );
        (seen_ref, seen) = (a.obs, b.obs);
    }
    out
}

/// Undelayed against a delayed twin: per step, (undelayed, delayed, predicted from the
/// delayed).
fn twin_run(
    extra: &[(&str, f64)],
    rate_gain: f64,
    delay: f64,
) -> Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> {
    let (now_cfg, late_cfg) = (config(0.0, extra), config(delay, extra));
    let predictor = ObservationPredictor::new(&late_cfg, rate_gain).unwrap();
    drive_twins(&now_cfg, &late_cfg, predictor)
}

fn rms(errors: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = errors.fold((0.0, 0usize), |(s, n), e| (s + e * e, n + 1));
    (sum / n as f64).sqrt()
}

#[test]
fn a_delayed_observation_is_predicted_to_the_undelayed_one() {
    // The turn is inside the 400 steps (the heading passes −0.5, a quarter turn being −1).
    let run = twin_run(&[], 0.25, 1.0);
    assert!(run.iter().any(|(now, _, _)| now[ch::HEADING] < -0.5));
    // Not the odometry: P0 stays at the turning point, and the twins part by micrometres
    // (the delayed robot's computed torque uses its delayed wheel speeds), more than the
    // delay moves P0.
    let settled = &run[5..];
    for i in [
        ch::X_S,
        ch::HEADING,
        ch::DTHETA_R,
        ch::DTHETA_L,
        ch::X_TS,
        ch::DX_TS,
        ch::V_WELD,
        ch::ELAPSED,
    ] {
        let raw = rms(settled.iter().map(|(n, l, _)| (l[i] - n[i]) as f64));
        let predicted = rms(settled.iter().map(|(n, _, p)| (p[i] - n[i]) as f64));
        assert!(
            predicted < 0.25 * raw,
            "{}: predicted error {predicted:.3e} against the delay's {raw:.3e}",
            CHANNELS[i].name
        );
    }
    // The job's setting is not moved.
    for (_, late, p) in settled {
        assert_eq!(p[ch::V_REF], late[ch::V_REF]);
    }
}

#[test]
fn without_a_delay_at_gain_one_it_changes_nothing() {
    for (now, late, predicted) in twin_run(&[], 1.0, 0.0) {
        assert_eq!(now, late);
        for (i, (p, n)) in predicted.iter().zip(&now).enumerate() {
            assert!((p - n).abs() < 1e-5, "{}: {p} vs {n}", CHANNELS[i].name);
        }
    }
}

/// Noise-free against a twin with noise 1: per step, (noise-free, noisy, predicted from the
/// noisy with the estimated pose or not).
fn noisy_twin_run(estimated_pose: bool) -> Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> {
    let (clean_cfg, noisy_cfg) = (config(0.0, &[]), config(0.0, &[("noise", 1.0)]));
    let predictor = ObservationPredictor::new(&noisy_cfg, 0.25)
        .unwrap()
        .with_estimated_pose(estimated_pose);
    drive_twins(&clean_cfg, &noisy_cfg, predictor)
}

#[test]
fn the_estimated_pose_filters_the_pose_sensors_noise() {
    // The EKF's pose, read back as sensor channels, against the noise-free twin: under half
    // the noisy measurement's RMS error on every pose sensor (the seam sensor's noise is the
    // smallest, 0.1 mm, so its gain too); the other channels are those of the plain predictor.
    let (plain, estimated) = (noisy_twin_run(false), noisy_twin_run(true));
    for (i, at_most) in [
        (ch::X_S, 0.8),
        (ch::PROX, 0.5),
        (ch::REAR, 0.5),
        (ch::HEADING, 0.5),
    ] {
        let raw = rms(estimated[5..].iter().map(|(c, n, _)| (n[i] - c[i]) as f64));
        let filtered = rms(estimated[5..].iter().map(|(c, _, p)| (p[i] - c[i]) as f64));
        assert!(
            filtered < at_most * raw,
            "{}: estimated error {filtered:.3e} against the noise's {raw:.3e}",
            CHANNELS[i].name
        );
    }
    for ((_, _, p), (_, _, e)) in plain.iter().zip(&estimated) {
        for i in [
            ch::DTHETA_R,
            ch::DTHETA_L,
            ch::X_TS,
            ch::DX_TS,
            ch::ODO_FORWARD,
        ] {
            assert_eq!(p[i], e[i], "{}", CHANNELS[i].name);
        }
    }
}

#[test]
fn bad_input_is_refused_and_leaves_the_predictor_as_it_was() {
    let c = config(1.0, &[]);
    let mut env = Env::new(c.clone()).unwrap();
    let (obs, _) = env.reset(Some(1)).unwrap();
    let d = env.obs_dim();
    let mut batch = BatchPredictor::new(ObservationPredictor::new(&c, 0.25).unwrap(), 2).unwrap();
    let two: Vec<f32> = obs[..d].iter().chain(&obs[..d]).copied().collect();
    let mut out = vec![0f32; 2 * d];
    let mut bad = two.clone();
    bad[d + 3] = f32::NAN;
    let before = format!("{batch:?}");
    let e = batch.predict(&bad, None, &mut out).unwrap_err().to_string();
    assert!(e.contains("observation[") && e.contains("finite"), "{e}");
    let e = batch
        .predict(&two[..d], None, &mut out)
        .unwrap_err()
        .to_string();
    assert!(e.contains("observation") && e.contains("(2, 13)"), "{e}");
    let e = batch
        .record(&[0.0, f32::INFINITY, 0.0, 0.0, 0.0, 0.0])
        .unwrap_err();
    assert!(e.to_string().contains("actions[0, 1]"), "{e}");
    assert_eq!(format!("{batch:?}"), before);
    batch.predict(&two, Some(&[true, false]), &mut out).unwrap();
    assert_eq!(out[..d], out[d..]);

    let torque = EnvConfig::from_pairs(&CORNER_TURN_V2, &[]).unwrap();
    let e = ObservationPredictor::new(&torque, 0.25)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("action_mode") && e.contains("computed_torque"),
        "{e}"
    );
    let e = ObservationPredictor::new(&c, 0.0).unwrap_err().to_string();
    assert!(e.contains("rate_gain") && e.contains("(0, 1]"), "{e}");
    let cell = EnvConfig::from_pairs(
        &LATTICE_CELL_V0,
        &[(
            "action_mode".to_string(),
            ConfigValue::Str("computed_torque".into()),
        )],
    )
    .unwrap();
    let e = ObservationPredictor::new(&cell, 0.25)
        .unwrap_err()
        .to_string();
    assert!(e.contains("task") && e.contains("CornerTurn"), "{e}");
}

/// A vector env that resets env 0 inside a step: the old episode's last observation through
/// `predict`, then the new one's first through `restart`, must leave the batch as one that
/// saw only the new episode's first observation with an episode start (as a policy acting on
/// the vector env's returned observations does), and env 1 as if nothing had happened.
#[test]
fn restart_reads_a_new_episodes_first_observation_as_an_episode_start_does() {
    let c = config(1.0, &[]);
    let mut env = Env::new(c.clone()).unwrap();
    let d = env.obs_dim();
    let mut tuned = AnalyticPolicy::new(Variant::Tuned, &c).unwrap();
    let (first, _) = env.reset(Some(3)).unwrap();
    let mut stream = vec![first[..d].to_vec()];
    let mut actions = Vec::new();
    for _ in 0..30 {
        let a = tuned.act(stream.last().unwrap());
        actions.push(a);
        stream.push(env.step(&a).unwrap().obs[..d].to_vec());
    }
    let (fresh, _) = env.reset(Some(9)).unwrap();
    let pair = |a: &[f32], b: &[f32]| -> Vec<f32> { a.iter().chain(b).copied().collect() };
    let one = ObservationPredictor::new(&c, 0.25)
        .unwrap()
        .with_estimated_pose(true)
        .with_vertex_steps(true);
    let e = one.out_dim();
    let mut split = BatchPredictor::new(one, 2).unwrap();
    let mut started = split.clone();
    let mut out = vec![0f32; 2 * e];
    let mut reference = vec![0f32; 2 * e];
    for t in 0..20 {
        let obs = pair(&stream[t], &stream[t]);
        split.predict(&obs, None, &mut out).unwrap();
        started.predict(&obs, None, &mut reference).unwrap();
        let a: Vec<f32> = actions[t].iter().chain(&actions[t]).copied().collect();
        split.record(&a).unwrap();
        started.record(&a).unwrap();
    }
    // Env 0's episode ends at step 20 (its last observation), env 1's goes on.
    split
        .predict(&pair(&stream[20], &stream[20]), None, &mut out)
        .unwrap();
    let ends_env1 = out[e..].to_vec();
    let mut restarted = vec![0f32; 2 * e];
    split
        .restart(
            &pair(&fresh[..d], &stream[20]),
            &[true, false],
            &mut restarted,
        )
        .unwrap();
    started
        .predict(
            &pair(&fresh[..d], &stream[20]),
            Some(&[true, false]),
            &mut reference,
        )
        .unwrap();
    assert_eq!(restarted[..e], reference[..e]);
    // Env 1's row: its observation as given, then its features as last predicted.
    assert_eq!(restarted[e..e + d], stream[20][..]);
    assert_eq!(restarted[e + d..], ends_env1[d..]);
    assert_eq!(ends_env1[..], reference[e..]);
    assert_eq!(format!("{split:?}"), format!("{started:?}"));

    let before = format!("{split:?}");
    let mut bad = pair(&fresh[..d], &stream[20]);
    bad[2] = f32::NAN;
    let e = split
        .restart(&bad, &[true, false], &mut restarted)
        .unwrap_err()
        .to_string();
    assert!(e.contains("observation[") && e.contains("finite"), "{e}");
    let e = split
        .restart(&pair(&fresh[..d], &stream[20]), &[true], &mut restarted)
        .unwrap_err()
        .to_string();
    assert!(e.contains("rows") && e.contains("2 flags"), "{e}");
    assert_eq!(format!("{split:?}"), before);
}

/// A delay drawn per episode is not in the observation: a predictor or a measured MPC built
/// for the construction value would act on every delayed episode as if it had none (the MPC
/// welded 0% of delayed corners so, against 100% with the delay fixed). Both refuse it; a
/// fixed delay and the MPC prior (rebuilt from each episode's config) are unaffected.
#[test]
fn an_observer_refuses_a_delay_drawn_per_episode() {
    use latticeweld_core::mpc::{BatchMpc, MpcSettings, MpcVariant};

    let drawn = EnvConfig::from_pairs(
        &CORNER_TURN_V2,
        &[
            (
                "action_mode".to_string(),
                ConfigValue::Str("computed_torque".into()),
            ),
            (
                "measurement_delay_range".to_string(),
                ConfigValue::Range(0.0, 1.0),
            ),
        ],
    )
    .unwrap();
    let e = ObservationPredictor::new(&drawn, 0.25)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("measurement_delay_range = (0, 1)") && e.contains("measurement_delay fixed"),
        "{e}"
    );
    let e = BatchMpc::new(MpcVariant::Measured, MpcSettings::default(), &drawn, 2, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("measurement_delay_range"), "{e}");
    BatchMpc::new(MpcVariant::Oracle, MpcSettings::default(), &drawn, 2, 1).unwrap();
    ObservationPredictor::new(&config(1.0, &[]), 0.25).unwrap();
}

/// The vertex-steps feature from the EKF's pose against the env's own tip progress (its
/// geometry from the true state): on a noise-free robot driven through the corner by the
/// tuned controller, within 0.1 mm of arc wherever unclipped; the channels before it are the
/// predictor's without it; it passes through zero once, at the vertex.
#[test]
fn the_vertex_steps_follow_the_tips_arc_to_the_vertex() {
    use latticeweld_core::mpc::predictor::{vertex_steps, VERTEX_STEPS_BOUND};
    let _ = vertex_steps; // the feature's definition, documented there
    let c = config(0.0, &[]);
    let mut env = Env::new(c.clone()).unwrap();
    let mut tuned = AnalyticPolicy::new(Variant::Tuned, &c).unwrap();
    let mut with = ObservationPredictor::new(&c, 0.25)
        .unwrap()
        .with_estimated_pose(true)
        .with_vertex_steps(true);
    let mut without = ObservationPredictor::new(&c, 0.25)
        .unwrap()
        .with_estimated_pose(true);
    let d = env.obs_dim();
    assert_eq!((with.out_dim(), without.out_dim()), (d + 1, d));
    let step_arc = c.v_ref * c.control_dt;
    let (mut obs, _) = env.reset(Some(2)).unwrap();
    let mut progress = 0.0;
    let (mut compared, mut worst, mut signs) = (0, 0.0f64, Vec::new());
    for _ in 0..1200 {
        let (mut a, mut b) = (vec![0f32; d + 1], vec![0f32; d]);
        with.predict(&obs[..d], &mut a).unwrap();
        without.predict(&obs[..d], &mut b).unwrap();
        assert_eq!(a[..d], b[..]);
        let truth = (c.turn_offset - progress) / step_arc;
        if truth.abs() < VERTEX_STEPS_BOUND - 1.0 && progress > 0.0 {
            worst = worst.max((a[d] as f64 - truth).abs() * step_arc);
            compared += 1;
        }
        signs.push(a[d] > 0.0);
        let action = tuned.act(&obs[..d]);
        with.record(&action).unwrap();
        without.record(&action).unwrap();
        let r = env.step(&action).unwrap();
        progress = r.info.progress;
        if r.metrics.is_some() {
            break;
        }
        obs = r.obs;
    }
    assert!(compared > 40, "only {compared} steps near the vertex");
    assert!(worst < 1e-4, "arc error {:.3} mm", worst * 1e3);
    assert!(signs[0] && !signs[signs.len() - 1]);
    assert_eq!(signs.windows(2).filter(|w| w[0] != w[1]).count(), 1);
}
