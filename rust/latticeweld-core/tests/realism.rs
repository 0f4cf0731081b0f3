//! The realism options against independent checks: a delayed env shows what an undelayed
//! twin measured k steps earlier; counted wheel speeds are whole counts per control period;
//! a lag makes the applied torque approach the command; snapshots keep all three.

use latticeweld_core::control::Variant;
use latticeweld_core::env::tasks::CORNER_TURN_V2;
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, CHANNELS};
use latticeweld_core::policy::AnalyticPolicy;

fn env(pairs: &[(&str, f64)]) -> Env {
    let pairs: Vec<(String, ConfigValue)> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), ConfigValue::Num(*v)))
        .collect();
    Env::new(EnvConfig::from_pairs(&CORNER_TURN_V2, &pairs).unwrap()).unwrap()
}

fn tuned(e: &Env) -> AnalyticPolicy {
    AnalyticPolicy::new(Variant::Tuned, e.config()).unwrap()
}

#[test]
fn a_delayed_observation_is_the_undelayed_one_of_k_steps_before() {
    let (mut plain, mut late) = (env(&[]), env(&[("measurement_delay", 2.0)]));
    let d = plain.obs_dim();
    let mut seen = vec![plain.reset(Some(4)).unwrap().0[..d].to_vec()];
    let first = late.reset(Some(4)).unwrap().0;
    assert_eq!(
        &first[..d],
        &seen[0][..],
        "the first observation stands in until then"
    );
    let mut policy = tuned(&plain);
    for k in 0..30usize {
        // The same actions for both: the tuned controller's on the undelayed observations.
        let a = policy.act(&seen[k]);
        seen.push(plain.step(&a).unwrap().obs[..d].to_vec());
        let shown = late.step(&a).unwrap().obs;
        let expected = &seen[(k + 1).saturating_sub(2)];
        assert_eq!(&shown[..d], &expected[..], "step {k}");
    }
    // The plant itself is the same: only what the robot sees is late.
    assert_eq!(plain.state, late.state);
}

#[test]
fn counted_wheel_speeds_are_whole_counts_per_period() {
    let counts = 2000.0;
    let mut e = env(&[("encoder_counts", counts)]);
    let d = e.obs_dim();
    let dt = e.config().control_dt;
    let mut obs = e.reset(Some(1)).unwrap().0;
    let unit = std::f64::consts::TAU / counts / dt;
    let mut moved = false;
    let mut policy = tuned(&e);
    for k in 0..40 {
        obs = e.step(&policy.act(&obs[..d])).unwrap().obs;
        for ch in [4, 5] {
            let speed = obs[ch] as f64 * (CHANNELS[ch].scale)(e.config());
            let n = speed / unit;
            assert!((n - n.round()).abs() < 1e-3, "step {k}: {n} counts");
            moved |= n.round() != 0.0;
        }
    }
    assert!(moved);
}

#[test]
fn a_lag_delays_the_applied_torque_and_keeps_it_within_the_command() {
    let (mut direct, mut lagged) = (env(&[]), env(&[("actuator_lag", 0.05)]));
    direct.reset(Some(2)).unwrap();
    lagged.reset(Some(2)).unwrap();
    let a = [0.1, -0.1, 0.05];
    let t_direct = direct.step(&a).unwrap().info.torque;
    let t_lagged = lagged.step(&a).unwrap().info.torque;
    for i in 0..3 {
        assert!(t_lagged[i].abs() < t_direct[i].abs() && t_lagged[i] * t_direct[i] > 0.0);
    }
    // After 1 s of the same command the lag has settled within e^-19 of it.
    let mut last = t_lagged;
    for _ in 0..10 {
        last = lagged.step(&a).unwrap().info.torque;
    }
    for i in 0..3 {
        assert!((last[i] - t_direct[i]).abs() < 1e-6 * t_direct[i].abs().max(1.0));
    }
}

#[test]
fn snapshots_keep_the_delay_queue_the_lag_and_the_counts() {
    let mut e = env(&[
        ("measurement_delay", 3.0),
        ("actuator_lag", 0.02),
        ("encoder_counts", 5000.0),
        ("noise", 1.0),
    ]);
    let d = e.obs_dim();
    let mut obs = e.reset(Some(9)).unwrap().0;
    let mut policy = tuned(&e);
    for _ in 0..7 {
        obs = e.step(&policy.act(&obs[..d])).unwrap().obs;
    }
    let snap = e.snapshot();
    let mut twin = env(&[
        ("measurement_delay", 3.0),
        ("actuator_lag", 0.02),
        ("encoder_counts", 5000.0),
        ("noise", 1.0),
    ]);
    twin.restore(&snap).unwrap();
    for k in 7..20 {
        let act = policy.act(&obs[..d]);
        let (a, b) = (e.step(&act).unwrap(), twin.step(&act).unwrap());
        assert_eq!(a.obs, b.obs, "step {k}");
        assert_eq!(a.info.torque, b.info.torque);
        obs = a.obs;
    }
    // A snapshot whose delay queue was cut is refused, changing nothing.
    let before = twin.snapshot();
    assert!(twin.restore(&snap[..snap.len() - 1]).is_err());
    assert_eq!(before, twin.snapshot());
}
