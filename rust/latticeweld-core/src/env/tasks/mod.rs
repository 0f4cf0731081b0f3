//! The task table. A task is one [`TaskDef`] value: its registered id, its layout (cell,
//! seam section, turning point), start state, episode limit, observation size, reward
//! version and option defaults. Adding a task is one file here plus one line in [`TASKS`].

mod corner_turn;
pub mod lattice_cell;
mod straight_seam;

pub(crate) use corner_turn::rolling_wheel_speed;
pub use corner_turn::{CORNER_TURN_V0, CORNER_TURN_V1, CORNER_TURN_V2, CORNER_TURN_V3};
pub use lattice_cell::LATTICE_CELL_V0;
pub use straight_seam::STRAIGHT_SEAM_V0;

use crate::error::{Error, Result};
use crate::geometry::Vec2;
use crate::plant::State;
use crate::rng::Xoshiro256PlusPlus;

use super::config::EnvConfig;

pub use super::config::task_def::{TaskDef, TaskKind};
pub use super::layout::{CornerZone, Layout, TurnGeometry};
pub use crate::params::table2::TURN_OFFSET;

/// Every registered task.
pub const TASKS: [&TaskDef; 6] = [
    &CORNER_TURN_V0,
    &CORNER_TURN_V1,
    &CORNER_TURN_V2,
    &CORNER_TURN_V3,
    &STRAIGHT_SEAM_V0,
    &LATTICE_CELL_V0,
];

pub fn by_name(name: &str) -> Result<&'static TaskDef> {
    TASKS
        .iter()
        .copied()
        .find(|t| t.name == name)
        .ok_or_else(|| {
            let names: Vec<&str> = TASKS.iter().map(|t| t.name).collect();
            Error::unknown(&format!("task '{name}'"), &names)
        })
}

/// Half-widths of the uniform start spread: P0 coordinate (m), heading (rad), slider (m),
/// wheel speed (rad/s). Every start has the small one; `init_spread` adds k × the wide one.
const SMALL_SPREAD: [f64; 4] = [0.001, 0.5 * std::f64::consts::PI / 180.0, 0.001, 0.01];
const WIDE_SPREAD: [f64; 4] = [0.005, 3.0 * std::f64::consts::PI / 180.0, 0.005, 0.05];

/// One seeded draw of the start spread of component `i` (0 position, 1 heading, 2 slider,
/// 3 wheel speed). The order of the draws is part of the seeded stream.
pub(crate) fn spread_draw(c: &EnvConfig, rng: &mut Xoshiro256PlusPlus, i: usize) -> f64 {
    use rand::Rng as _;
    let h = SMALL_SPREAD[i] + c.init_spread * WIDE_SPREAD[i];
    rng.random_range(-h..=h)
}

/// The plant state with P0 at `p0`, heading `phi`, slider at `x_ts`, the wheel speeds drawn
/// from the spread (right, then left), angles and slider speed zero.
pub(crate) fn start_state(
    c: &EnvConfig,
    rng: &mut Xoshiro256PlusPlus,
    p0: Vec2,
    phi: f64,
    x_ts: f64,
) -> State {
    use crate::plant::idx;
    let (d, h) = (c.nominal.d, crate::geometry::heading_dir(phi));
    let mut x = [0.0; 9];
    x[idx::X_C] = p0[0] + d * h[0];
    x[idx::Y_C] = p0[1] + d * h[1];
    x[idx::PHI] = phi;
    x[idx::DTH_R] = spread_draw(c, rng, 3);
    x[idx::DTH_L] = spread_draw(c, rng, 3);
    x[idx::X_TS] = x_ts;
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::RobotParams;

    #[test]
    fn names_and_ids_are_unique_and_found() {
        for t in TASKS {
            assert_eq!(by_name(t.name).unwrap(), t);
            assert_eq!(TASKS.iter().filter(|u| u.id == t.id).count(), 1);
            assert!(t.obs_dim <= super::super::observation::MAX_OBS_DIM);
        }
        assert!(by_name("corner")
            .unwrap_err()
            .to_string()
            .contains("corner_turn_v1"));
    }

    #[test]
    fn the_paper_offset_is_feasible_for_the_nominal_robot() {
        let g = TurnGeometry::feasible(&RobotParams::default());
        assert!(g.low < TURN_OFFSET && TURN_OFFSET < g.high, "{g:?}");
        assert!((g.high - 0.2652).abs() < 1e-4);
    }
}
