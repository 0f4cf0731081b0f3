//! CornerTurn: weld a full 90° inside corner by turning in place at the turning point.

use std::f64::consts::FRAC_PI_2;

use super::{spread_draw, start_state, CornerZone, Layout, TaskDef};
use crate::env::config::EnvConfig;
use crate::env::observation::{BASE_OBS_DIM, ODOMETRY_OBS_DIM};
use crate::env::reward::RewardVersion;
use crate::env::seam::SeamPath;
use crate::geometry::Cell;
use crate::plant::State;
use crate::rng::Xoshiro256PlusPlus;

/// v0, as first released: no turning-point bound, the v0 reward, sensor observations only.
pub const CORNER_TURN_V0: TaskDef = TaskDef {
    name: "corner_turn",
    id: "LatticeWeld/CornerTurn-v0",
    env_class: "CornerTurnEnv",
    vector_class: "CornerTurnVectorEnv",
    max_episode_steps: 1200,
    obs_dim: BASE_OBS_DIM,
    reward: RewardVersion::V0,
    turning_point: true,
    starts_turning: true,
    cell_loop: false,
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

/// At rest at the turning point, heading along the West wall, tip on the seam; a small
/// uniform spread always, the wide one scaled by `init_spread`.
fn initial_state(c: &EnvConfig, l: &Layout, rng: &mut Xoshiro256PlusPlus) -> State {
    let tp = l
        .turning_point
        .expect("corner layouts have a turning point");
    // Draw order (x, y, φ, x_ts, wheel speeds) is part of the seeded stream: keep it.
    let p0 = [
        tp[0] + spread_draw(c, rng, 0),
        tp[1] + spread_draw(c, rng, 0),
    ];
    let phi = FRAC_PI_2 + spread_draw(c, rng, 1);
    let x_ts = c.turn_offset - c.nominal.l_torch + spread_draw(c, rng, 2);
    start_state(c, rng, p0, phi, x_ts)
}
