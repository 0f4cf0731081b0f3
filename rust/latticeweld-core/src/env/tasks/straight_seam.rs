//! StraightSeam: acquire the seam and weld a straight run from the paper's Fig. 5 start.

use super::{spread_draw, start_state, Layout, TaskDef, TaskKind};
use crate::env::config::EnvConfig;
use crate::env::dims::BASE_OBS_DIM;
use crate::env::reward::RewardVersion;
use crate::env::seam::SeamPath;
use crate::geometry::{heading_dir, Cell};
use crate::plant::State;
use crate::rng::Xoshiro256PlusPlus;

pub const STRAIGHT_SEAM_V0: TaskDef = TaskDef {
    name: "straight_seam",
    id: "LatticeWeld/StraightSeam-v0",
    kind: TaskKind::StraightSeam,
    max_episode_steps: 800,
    obs_dim: BASE_OBS_DIM,
    reward: RewardVersion::V0,
    defaults: &[],
    layout,
    initial_state,
    summary: "acquire the seam and weld 300 mm of a straight wall from the paper's Fig. 5 start",
};

/// Fig. 5 start; welding starts at Y = 80 mm and the section ends at Y = 380 mm.
fn layout(_: &EnvConfig) -> Layout {
    let cell = Cell::new(0.0, 1.0, -0.5, 1.0).expect("a valid cell");
    let path = SeamPath::new(vec![[0.0, 0.0], [0.0, 0.38]]);
    Layout {
        cell,
        path,
        weld_start: 0.08,
        first_seam_heading: std::f64::consts::FRAC_PI_2,
        turning_point: None,
        corners: Vec::new(),
        closed: false,
    }
}

fn initial_state(c: &EnvConfig, _: &Layout, rng: &mut Xoshiro256PlusPlus) -> State {
    // Draw order (φ, x, y, x_ts, wheel speeds) is part of the seeded stream: keep it.
    let phi = 80f64.to_radians() + spread_draw(c, rng, 1);
    // Table 2 places Pc at (257 mm, 0); P0 = Pc − d h.
    let h = heading_dir(phi);
    let d = c.nominal.d;
    let p0 = [
        0.257 + spread_draw(c, rng, 0) - d * h[0],
        spread_draw(c, rng, 0) - d * h[1],
    ];
    let x_ts = 0.175 + spread_draw(c, rng, 2);
    start_state(c, rng, p0, phi, x_ts)
}
