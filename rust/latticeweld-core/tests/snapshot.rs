//! Snapshots restore only into an env of the same task and fixed config, and never when
//! corrupted; a refused restore leaves the env as it was.

use latticeweld_core::env::tasks::{CORNER_TURN_V2, LATTICE_CELL_V0, STRAIGHT_SEAM_V0};
use latticeweld_core::env::{ConfigValue, Env, EnvConfig, TaskDef};

fn env(task: &'static TaskDef, pairs: &[(&str, ConfigValue)]) -> Env {
    let pairs: Vec<(String, ConfigValue)> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    let mut e = Env::new(EnvConfig::from_pairs(task, &pairs).unwrap()).unwrap();
    e.reset(Some(5)).unwrap();
    for _ in 0..3 {
        e.step(&[0.1, 0.1, 0.0]).unwrap();
    }
    e
}

#[test]
fn a_snapshot_of_another_task_or_fixed_config_is_refused() {
    let corner = env(&CORNER_TURN_V2, &[]);
    let snapshot = corner.snapshot();
    for mut other in [
        env(&LATTICE_CELL_V0, &[]),
        env(&STRAIGHT_SEAM_V0, &[]),
        env(
            &CORNER_TURN_V2,
            &[("action_mode", ConfigValue::Str("computed_torque".into()))],
        ),
        env(&CORNER_TURN_V2, &[("params.m_c", ConfigValue::Num(16.0))]),
    ] {
        let before = other.snapshot();
        let err = other.restore(&snapshot).unwrap_err().to_string();
        assert!(err.contains("belongs to another one"), "{err}");
        assert_eq!(
            other.snapshot(),
            before,
            "a refused restore changes nothing"
        );
    }
    let cell = env(&LATTICE_CELL_V0, &[]).snapshot();
    let mut corner = corner;
    assert!(corner.restore(&cell).is_err());
    // Per-episode options are the snapshot's own: they do not make a config foreign.
    let mut noisy = env(&CORNER_TURN_V2, &[("noise", ConfigValue::Num(1.0))]);
    noisy.restore(&snapshot).unwrap();
    assert_eq!(noisy.snapshot(), snapshot);
}

#[test]
fn every_corrupted_byte_is_refused_and_the_env_stays_usable() {
    let mut e = env(&CORNER_TURN_V2, &[]);
    let good = e.snapshot();
    for i in 0..good.len() {
        let mut bad = good.clone();
        bad[i] = bad[i].wrapping_add(1);
        let err = e.restore(&bad).unwrap_err().to_string();
        assert!(err.contains("corrupted"), "byte {i}: {err}");
        assert_eq!(e.snapshot(), good, "a refused restore changes nothing");
    }
    assert!(e.restore(&good[..good.len() - 1]).is_err());
    assert!(e.restore(&[]).is_err());
    let r = e.step(&[0.1, 0.1, 0.0]).unwrap();
    assert!(r.reward.is_finite());
}

#[test]
fn a_restored_env_continues_bit_identically() {
    let mut e = env(&CORNER_TURN_V2, &[("noise", ConfigValue::Num(1.0))]);
    let snap = e.snapshot();
    let mut twin = env(&CORNER_TURN_V2, &[]);
    twin.restore(&snap).unwrap();
    assert_eq!(twin.snapshot(), snap);
    for k in 0..50 {
        let a = [0.05, 0.05, -0.1];
        let (x, y) = (e.step(&a).unwrap(), twin.step(&a).unwrap());
        assert_eq!(x.obs, y.obs, "step {k}");
        assert_eq!(x.reward.to_bits(), y.reward.to_bits(), "step {k}");
        assert_eq!(x.terminated, y.terminated, "step {k}");
        if x.terminated || x.truncated {
            break;
        }
    }
    assert_eq!(e.snapshot(), twin.snapshot());
}
