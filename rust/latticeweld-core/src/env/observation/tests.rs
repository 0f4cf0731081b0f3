use super::*;
use crate::env::tasks::CORNER_TURN_V1;

#[test]
fn observation_round_trips_through_measured() {
    let c = EnvConfig::new(&CORNER_TURN_V1);
    let m = Measured {
        x_s: 0.08,
        rear: 0.2,
        prox: 0.3,
        heading: -0.4,
        dtheta_r: 0.5,
        dtheta_l: 0.2,
        x_ts: 0.17,
        dx_ts: 0.001,
        weld_speed: 0.007,
        v_ref: 0.0075,
    };
    let obs = observation(&c, &m, &Odometry::default(), &Supervisor::default());
    let back = measured_from_obs(&c, &obs);
    for (a, b) in [
        (m.x_s, back.x_s),
        (m.heading, back.heading),
        (m.weld_speed, back.weld_speed),
        (m.x_ts, back.x_ts),
    ] {
        assert!((a - b).abs() < 1e-6 * a.abs().max(1.0));
    }
}

#[test]
fn odometry_integrates_straight_motion_and_turning_in_place() {
    let mut odo = Odometry::default();
    let m = Measured {
        dtheta_r: 0.3,
        dtheta_l: 0.3,
        heading: 0.0,
        ..Default::default()
    };
    for _ in 0..10 {
        odo.advance(0.025, &m, 0.1);
    }
    assert!((odo.forward - 0.0075).abs() < 1e-12 && odo.lateral.abs() < 1e-15);
    assert!((odo.elapsed - 1.0).abs() < 1e-12);
    let spin = Measured {
        dtheta_r: 0.3,
        dtheta_l: -0.3,
        heading: -1.0,
        ..Default::default()
    };
    let before = odo;
    odo.advance(0.025, &spin, 0.1);
    assert_eq!((odo.forward, odo.lateral), (before.forward, before.lateral));
}

#[test]
fn the_named_indices_name_their_channels() {
    let named = [
        (ch::X_S, "x_s"),
        (ch::REAR, "rear"),
        (ch::PROX, "prox"),
        (ch::HEADING, "heading"),
        (ch::DTHETA_R, "dtheta_r"),
        (ch::DTHETA_L, "dtheta_l"),
        (ch::X_TS, "x_ts"),
        (ch::DX_TS, "dx_ts"),
        (ch::V_WELD, "v_weld"),
        (ch::V_REF, "v_ref"),
        (ch::ODO_FORWARD, "odo_forward"),
        (ch::ODO_LATERAL, "odo_lateral"),
        (ch::ELAPSED, "elapsed"),
        (ch::CORNER_COUNT, "corner_count"),
        (ch::TURNING, "turning"),
        (ch::TURN_OFFSET, "turn_offset"),
    ];
    assert_eq!(named.len(), CHANNELS.len());
    for (i, name) in named {
        assert_eq!(CHANNELS[i].name, name);
    }
}
