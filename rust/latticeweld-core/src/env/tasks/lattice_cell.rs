//! LatticeCell: weld a whole rectangular cell, four seams and four corners, from the paper's
//! straight-run start near the first wall until the bead closes where it started.

use std::f64::consts::FRAC_PI_2;

use super::{spread_draw, start_state, CornerZone, Layout, TaskDef, TaskKind};
use crate::env::config::EnvConfig;
use crate::env::dims::CELL_OBS_DIM;
use crate::env::reward::RewardVersion;
use crate::env::seam::SeamPath;
use crate::geometry::{heading_dir, Cell};
use crate::plant::State;
use crate::rng::Xoshiro256PlusPlus;

pub use crate::env::layout::cell::{min_size, ARC_START, MIN_STRAIGHT, START_OFFSET};

pub const LATTICE_CELL_V0: TaskDef = TaskDef {
    name: "lattice_cell",
    id: "LatticeWeld/LatticeCell-v0",
    kind: TaskKind::LatticeCell,
    // 900 s: a 1.5 m x 1.5 m cell (6 m of seam, 800 s at 7.5 mm/s) plus the approach.
    max_episode_steps: 9000,
    obs_dim: CELL_OBS_DIM,
    reward: RewardVersion::V1,
    defaults: &[("turn_point_tolerance", 0.02)],
    layout,
    initial_state,
    summary: "weld a whole rectangular cell: four seams and four corners, until the bead closes",
};

/// The cell [0, W] × [0, L]; the seam goes round it clockwise from the West wall's start,
/// through the four corners, back to the start.
fn layout(c: &EnvConfig) -> Layout {
    let (w, l, x0) = (c.cell_width, c.cell_length, c.turn_offset);
    let cell = Cell::new(0.0, w, 0.0, l).expect("cell sizes are validated positive");
    let y_start = x0 + START_OFFSET;
    let vertices = [[0.0, l], [w, l], [w, 0.0], [0.0, 0.0]];
    let mut points = vec![[0.0, y_start]];
    points.extend_from_slice(&vertices);
    points.push([0.0, y_start + ARC_START]);
    let path = SeamPath::new(points);
    let mut arc = l - y_start;
    let sides = [w, l, w];
    let turning_points = [[x0, l - x0], [w - x0, l - x0], [w - x0, x0], [x0, x0]];
    let mut corners = Vec::with_capacity(4);
    for (k, tp) in turning_points.into_iter().enumerate() {
        corners.push(CornerZone {
            vertex_arc: arc,
            half_width: x0,
            turning_point: tp,
        });
        if k < 3 {
            arc += sides[k];
        }
    }
    Layout {
        cell,
        path,
        weld_start: ARC_START,
        first_seam_heading: FRAC_PI_2,
        turning_point: None,
        corners,
        closed: true,
    }
}

/// The paper's straight-run start (Fig. 5: Pc 2 mm outside the line x0, heading 80°,
/// slider 175 mm), START_OFFSET north of the SW turning point.
fn initial_state(c: &EnvConfig, _: &Layout, rng: &mut Xoshiro256PlusPlus) -> State {
    // The straight task's draw order (φ, x, y, x_ts, wheel speeds).
    let phi = 80f64.to_radians() + spread_draw(c, rng, 1);
    let h = heading_dir(phi);
    let d = c.nominal.d;
    let y0 = c.turn_offset + START_OFFSET;
    let p0 = [
        c.turn_offset + 0.002 + spread_draw(c, rng, 0) - d * h[0],
        y0 + spread_draw(c, rng, 0) - d * h[1],
    ];
    let x_ts = 0.175 + spread_draw(c, rng, 2);
    start_state(c, rng, p0, phi, x_ts)
}
