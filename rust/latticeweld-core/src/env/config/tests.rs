use super::*;
use crate::env::tasks::{CORNER_TURN_V0, CORNER_TURN_V1, TASKS};

#[test]
fn every_option_round_trips_through_its_getter_and_setter() {
    for task in TASKS {
        let c = EnvConfig::new(task);
        c.validate().unwrap();
        for spec in &OPTIONS {
            let mut d = c.clone();
            let v = (spec.get)(&c);
            (spec.set)(&mut d, v);
            assert_eq!((spec.get)(&d).to_bits(), v.to_bits(), "{}", spec.name);
        }
    }
}

#[test]
fn out_of_range_values_name_the_option_and_range() {
    for spec in OPTIONS
        .iter()
        .filter(|o| !matches!(o.valid, Valid::Name(_)))
    {
        let mut c = EnvConfig::new(&CORNER_TURN_V0);
        let err = c
            .set(spec.name, &ConfigValue::Num(-1.0))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(spec.name) && err.contains("valid range"),
            "{err}"
        );
        let err = c
            .set(spec.name, &ConfigValue::Num(f64::NAN))
            .unwrap_err()
            .to_string();
        assert!(err.contains(spec.name), "{err}");
    }
    let mut c = EnvConfig::new(&CORNER_TURN_V0);
    assert!(c
        .set("action_mode", &ConfigValue::Str("fast".into()))
        .unwrap_err()
        .to_string()
        .contains("'torque'"));
    assert!(c
        .set("params.wheel_friction", &ConfigValue::Num(5.0))
        .is_err());
    assert!(c
        .set("nope", &ConfigValue::Num(1.0))
        .unwrap_err()
        .to_string()
        .contains("v_ref_range"));
    assert!(c
        .set("control_dt_range", &ConfigValue::Range(0.1, 0.2))
        .is_err());
    assert!(c
        .set("v_ref_range", &ConfigValue::Range(0.009, 0.006))
        .is_err());
}

#[test]
fn turn_offset_outside_the_feasible_range_is_refused() {
    let mut c = EnvConfig::new(&CORNER_TURN_V1);
    c.set("turn_offset", &ConfigValue::Num(0.14)).unwrap();
    assert!(c
        .validate()
        .unwrap_err()
        .to_string()
        .contains("turn_offset"));
    c.set("turn_offset", &ConfigValue::Num(0.23)).unwrap();
    c.validate().unwrap();
    c.set("turn_offset_range", &ConfigValue::Range(0.2, 0.3))
        .unwrap();
    assert!(c.validate().is_err());
}

#[test]
fn tiny_physics_dt_is_refused_before_it_can_hang_a_step() {
    let mut c = EnvConfig::new(&CORNER_TURN_V0);
    c.set("physics_dt", &ConfigValue::Num(1e-9)).unwrap();
    c.set("control_dt", &ConfigValue::Num(1.0)).unwrap();
    assert!(c.validate().unwrap_err().to_string().contains("physics_dt"));
}
