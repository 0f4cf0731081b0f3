//! CornerTurn: weld a full 90° inside corner by turning in place at the turning point.

use std::f64::consts::FRAC_PI_2;

use super::{spread_draw, start_state, CornerZone, Layout, TaskDef, TaskKind};
use crate::env::config::EnvConfig;
use crate::env::dims::{BASE_OBS_DIM, JOB_OBS_DIM, ODOMETRY_OBS_DIM};
use crate::env::reward::RewardVersion;
use crate::env::seam::SeamPath;
use crate::geometry::Cell;
use crate::plant::State;
use crate::rng::Xoshiro256PlusPlus;

/// v0, as first released: no turning-point bound, the v0 reward, sensor observations only.
pub const CORNER_TURN_V0: TaskDef = TaskDef {
    name: "corner_turn",
    id: "LatticeWeld/CornerTurn-v0",
    kind: TaskKind::CornerTurn,
    max_episode_steps: 1200,
    obs_dim: BASE_OBS_DIM,
    reward: RewardVersion::V0,
    defaults: &[],
    layout,
    initial_state,
    summary: "weld a 90 degree inside corner, turning in place at the turning point",
};

/// v1: the turning point is a constraint (20 mm tolerance on the true P0), the robot's
/// odometry and clock are observed, and the v1 reward.
pub const CORNER_TURN_V1: TaskDef = TaskDef {
    name: "corner_turn_v1",
    id: "LatticeWeld/CornerTurn-v1",
    obs_dim: ODOMETRY_OBS_DIM,
    reward: RewardVersion::V1,
    defaults: &[("turn_point_tolerance", 0.02)],
    summary: "CornerTurn with the turning point as a constraint, odometry observed, fixed reward",
    ..CORNER_TURN_V0
};

/// v2: v1 with a success reward of 50 once instead of 0.5 per step left, which paid for
/// racing once the seam error reached a few mm (`reward::SUCCESS_REWARD_V2`).
pub const CORNER_TURN_V2: TaskDef = TaskDef {
    name: "corner_turn_v2",
    id: "LatticeWeld/CornerTurn-v2",
    reward: RewardVersion::V2,
    summary: "CornerTurn-v1 with a success reward that does not pay for finishing early",
    ..CORNER_TURN_V1
};

/// v3: the acceptable weld is the task. The episode ends when the seam error leaves the
/// welding tolerance or the weld speed the band after the start-up window (so a completed
/// episode is an acceptable weld), the reward scores both against the tolerance, and the
/// job's turning offset is observed beside v_ref.
pub const CORNER_TURN_V3: TaskDef = TaskDef {
    name: "corner_turn_v3",
    id: "LatticeWeld/CornerTurn-v3",
    obs_dim: JOB_OBS_DIM,
    reward: RewardVersion::V3,
    summary: "CornerTurn whose episode end and reward are the acceptable weld (seam within 1.5 mm, speed within 10%)",
    ..CORNER_TURN_V2
};

/// The turning point sits x0 from both walls of the North-West corner.
fn layout(c: &EnvConfig) -> Layout {
    let x0 = c.turn_offset;
    let cell = Cell::new(0.0, 1.0, -0.5, 0.5).expect("a valid cell");
    let path = SeamPath::new(vec![
        [0.0, cell.y_max - x0],
        [0.0, cell.y_max],
        [x0, cell.y_max],
    ]);
    Layout {
        cell,
        path,
        weld_start: 0.0,
        first_seam_heading: FRAC_PI_2,
        turning_point: Some([x0, cell.y_max - x0]),
        corners: vec![CornerZone {
            vertex_arc: x0,
            half_width: x0,
            turning_point: [x0, cell.y_max - x0],
        }],
        closed: false,
    }
}

/// At the turning point, turned `start_rotation` clockwise from the West wall's heading (0:
/// along it), with the slider reaching the seam; a small uniform spread always, the wide one
/// scaled by `init_spread`. At rest, or with `start_speed` rolling forward with both wheels
/// at that fraction of v_ref / r_w (the nominal radius, as the robot's straight-seam
/// controller drives them), as a cell's supervisor hands the turn over.
fn initial_state(c: &EnvConfig, l: &Layout, rng: &mut Xoshiro256PlusPlus) -> State {
    let tp = l
        .turning_point
        .expect("corner layouts have a turning point");
    // Draw order (x, y, φ, x_ts, wheel speeds) is part of the seeded stream: keep it.
    let p0 = [
        tp[0] + spread_draw(c, rng, 0),
        tp[1] + spread_draw(c, rng, 0),
    ];
    let theta = c.start_rotation;
    let phi = FRAC_PI_2 - theta + spread_draw(c, rng, 1);
    let x_ts = start_reach(c.turn_offset, theta) - c.nominal.l_torch + spread_draw(c, rng, 2);
    let mut x = start_state(c, rng, p0, phi, x_ts);
    // Added after the spread's draws, so the seeded stream is the same at any start speed.
    let rolling = rolling_wheel_speed(c);
    x[crate::plant::idx::DTH_R] += rolling;
    x[crate::plant::idx::DTH_L] += rolling;
    x
}

/// The wheel speed of a rolling start (`start_speed` × v_ref / r_w, the nominal radius, as
/// the robot's straight-seam controller drives them), rad/s; 0 from rest and in tasks
/// without one.
pub(crate) fn rolling_wheel_speed(c: &EnvConfig) -> f64 {
    c.start_speed * c.v_ref / c.nominal.r_w
}

/// Distance from the turning point to the seam along the slider when the robot has turned
/// θ of the 90°: the West wall up to the apex (x0 / cos θ), the North wall after it
/// (x0 / sin θ). Exactly x0 at θ = 0, so the paper's start is unchanged.
pub(crate) fn start_reach(x0: f64, theta: f64) -> f64 {
    x0 / theta.cos().max(theta.sin())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::tasks::by_name;
    use crate::geometry::tip_geometry;
    use rand::SeedableRng as _;

    #[test]
    fn a_start_part_way_through_the_turn_has_the_tip_on_the_seam() {
        let task = by_name("corner_turn_v1").unwrap();
        for theta in [0.0, 0.3, 0.785, 1.0, 1.5] {
            let mut c = EnvConfig::new(task);
            c.start_rotation = theta;
            c.validate().unwrap();
            let l = layout(&c);
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
            let x = initial_state(&c, &l, &mut rng);
            let geo = tip_geometry(&c.nominal, &l.cell, &x);
            let dist = geo.tip[0].abs().min((geo.tip[1] - l.cell.y_max).abs());
            // The small start spread (1 mm on P0 and on the slider) is the only error.
            assert!(dist < 0.003, "theta {theta}: tip {dist} m off the seam");
        }
        assert_eq!(start_reach(0.255, 0.0), 0.255);
    }

    #[test]
    fn a_rolling_start_adds_the_weld_speeds_wheel_speed_to_the_same_draws() {
        use crate::plant::idx;
        let task = by_name("corner_turn_v3").unwrap();
        let mut rest = EnvConfig::new(task);
        rest.init_spread = 1.0;
        let mut rolling = rest.clone();
        rolling.start_speed = 1.0;
        rolling.validate().unwrap();
        let l = layout(&rest);
        let a = initial_state(&rest, &l, &mut Xoshiro256PlusPlus::seed_from_u64(5));
        let b = initial_state(&rolling, &l, &mut Xoshiro256PlusPlus::seed_from_u64(5));
        let wheel = rest.v_ref / rest.nominal.r_w;
        for i in 0..a.len() {
            let extra = if i == idx::DTH_R || i == idx::DTH_L {
                wheel
            } else {
                0.0
            };
            assert!(
                (b[i] - a[i] - extra).abs() < 1e-12,
                "state {i}: {} against {}",
                b[i],
                a[i]
            );
        }
        // Both wheels at v_ref / r_w: P0 moves forward at the weld speed (the spread aside).
        assert!(
            (0.5 * rest.nominal.r_w * (b[idx::DTH_R] + b[idx::DTH_L]) - rest.v_ref).abs()
                < 0.1 * rest.v_ref
        );
    }
}
