//! The Fig. 4 supervisor on a lap segment: straight along the West wall, the proximity
//! sensor detects the North wall, the robot turns through the corner, then welds straight
//! along the North wall. Controllers see measurements only.

use std::f64::consts::FRAC_PI_2;

use latticeweld_core::control::{AnalyticController, Phase, Variant};
use latticeweld_core::geometry::{tip_geometry, Cell, Wall};
use latticeweld_core::plant::{idx, Plant};
use latticeweld_core::rng::Xoshiro256PlusPlus as Rng;
use latticeweld_core::sensors::{measure, read_sensors, SensorNoise};
use latticeweld_core::RobotParams;
use rand::SeedableRng;

struct Lap {
    phases: Vec<u8>,
    final_heading: f64,
    final_wall: Wall,
    max_seam_error_after_turn: f64,
    final_weld_speed: f64,
}

fn lap(variant: Variant) -> Lap {
    let p = RobotParams::default();
    let plant = Plant::new(p.clone()).unwrap();
    let cell = Cell::new(0.0, 2.0, -1.0, 0.6).unwrap();
    let mut x = [0.0; 9];
    x[idx::X_C] = 0.255;
    x[idx::Y_C] = p.d;
    x[idx::PHI] = FRAC_PI_2;
    x[idx::X_TS] = 0.175;
    let dt = 0.01;
    let mut ctrl =
        AnalyticController::new(variant, Default::default(), p.clone(), dt, Phase::Straight)
            .unwrap();
    let mut rng = Rng::seed_from_u64(0);
    let mut phases = vec![0u8];
    let mut max_err = 0f64;
    let mut turned_at = None;
    for k in 0..(160.0 / dt) as usize {
        let r = read_sensors(&p, &cell, &x, &SensorNoise::default(), &mut rng);
        let cmd = ctrl.act(&measure(&p, &r, FRAC_PI_2, 0.0075));
        if *phases.last().unwrap() != cmd.phase as u8 {
            phases.push(cmd.phase as u8);
            if cmd.phase == Phase::Straight {
                turned_at = Some(k);
            }
        }
        plant.rk4_step(&mut x, &cmd.tau, dt);
        if let Some(t) = turned_at {
            if k > t + 500 {
                max_err = max_err.max(tip_geometry(&p, &cell, &x).seam_error.abs());
            }
        }
    }
    let g = tip_geometry(&p, &cell, &x);
    Lap {
        phases,
        final_heading: x[idx::PHI],
        final_wall: g.wall,
        max_seam_error_after_turn: max_err,
        final_weld_speed: g.weld_speed,
    }
}

#[test]
fn tuned_controller_switches_straight_turn_straight_and_welds_the_next_wall() {
    let l = lap(Variant::Tuned);
    assert_eq!(l.phases, vec![0, 1, 0]);
    assert!(
        l.final_heading.abs() < 1f64.to_radians(),
        "heading {}",
        l.final_heading
    );
    assert_eq!(l.final_wall, Wall::North);
    assert!(
        l.max_seam_error_after_turn < 0.002,
        "{}",
        l.max_seam_error_after_turn
    );
    assert!(
        (l.final_weld_speed - 0.0075).abs() < 2e-4,
        "{}",
        l.final_weld_speed
    );
}

#[test]
fn paper_controller_also_completes_the_lap_segment() {
    let l = lap(Variant::Paper);
    assert_eq!(l.phases, vec![0, 1, 0]);
    assert!(
        l.final_heading.abs() < 2f64.to_radians(),
        "heading {}",
        l.final_heading
    );
    assert_eq!(l.final_wall, Wall::North);
    // Table 2's lightly damped slider rings after the switch back to straight: about 16 mm.
    assert!(
        l.max_seam_error_after_turn < 0.02,
        "{}",
        l.max_seam_error_after_turn
    );
}
