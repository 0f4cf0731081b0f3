//! The task table. A task is one [`TaskDef`] value: its registered id, its layout (cell,
//! seam section, turning point), start state, episode limit, observation size, reward
//! version and option defaults. Adding a task is one file here plus one line in [`TASKS`].

mod corner_turn;
pub mod lattice_cell;
mod straight_seam;

pub use corner_turn::{CORNER_TURN_V0, CORNER_TURN_V1, CORNER_TURN_V2, CORNER_TURN_V3};
pub use lattice_cell::LATTICE_CELL_V0;
pub use straight_seam::STRAIGHT_SEAM_V0;

use crate::error::{Error, Result};
use crate::geometry::{Cell, Vec2};
use crate::params::RobotParams;
use crate::plant::State;
use crate::rng::Xoshiro256PlusPlus;

use super::config::EnvConfig;
use super::reward::RewardVersion;
use super::seam::SeamPath;

pub use crate::params::table2::TURN_OFFSET;

/// Where the task's seam section lies and where welding starts.
#[derive(Clone, Debug)]
pub struct Layout {
    pub cell: Cell,
    pub path: SeamPath,
    /// Arc length where welding starts, m.
    pub weld_start: f64,
    /// World heading of the first seam's welding direction, rad.
    pub first_seam_heading: f64,
    /// Where P0 must stay all episode (CornerTurn: it starts there).
    pub turning_point: Option<Vec2>,
    /// The corners the seam turns through, in welding order (LatticeCell); while the tip is
    /// in a corner's zone, P0 must stay at that corner's turning point.
    pub corners: Vec<CornerZone>,
    /// Whether the seam is a closed loop (its end is its start), so that progress is found
    /// near the current one rather than on the nearest segment.
    pub closed: bool,
}

/// One inside corner of a seam section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerZone {
    /// Arc length of the corner's vertex along the seam, m.
    pub vertex_arc: f64,
    /// The zone is [vertex_arc − half_width, vertex_arc + half_width] of arc: the tip sweeps
    /// it while the robot turns in place (half_width = x0), m.
    pub half_width: f64,
    pub turning_point: Vec2,
}

impl Layout {
    /// Progress of the tip along the seam; on a closed seam the one nearest `near`.
    pub fn progress(&self, tip: Vec2, near: f64) -> f64 {
        if self.closed {
            self.path.progress_near(tip, near)
        } else {
            self.path.progress(tip)
        }
    }

    /// Distance of P0 from where it must be with the tip at arc length `s`: the turning
    /// point all episode (CornerTurn), or that of the corner whose zone holds `s` (0 elsewhere).
    pub fn p0_drift(&self, p0: Vec2, s: f64) -> f64 {
        match self.turning_point {
            Some(tp) => super::seam::dist(p0, tp),
            None => self
                .corner_at(s)
                .map_or(0.0, |(_, z)| super::seam::dist(p0, z.turning_point)),
        }
    }

    /// The section holding arc length `s`: 2k the straight run before corner k, 2k + 1
    /// corner k's zone, 2n the run after the last corner (see `metrics::Sections`).
    pub fn section_at(&self, s: f64) -> usize {
        for (k, z) in self.corners.iter().enumerate() {
            if s < z.vertex_arc - z.half_width {
                return 2 * k;
            }
            if s <= z.vertex_arc + z.half_width {
                return 2 * k + 1;
            }
        }
        2 * self.corners.len()
    }

    /// Corners whose zone lies behind arc length `front`.
    pub fn corners_behind(&self, front: f64) -> u32 {
        self.corners
            .iter()
            .filter(|z| front >= z.vertex_arc + z.half_width - 1e-6)
            .count() as u32
    }

    /// Whether arc length `s` lies within `radius` of a corner's vertex (along the seam, so a
    /// tip that cuts the corner far inside still counts by where it is along the seam).
    pub fn near_vertex_arc(&self, s: f64, radius: f64) -> bool {
        self.corners
            .iter()
            .any(|z| (s - z.vertex_arc).abs() <= radius)
    }

    /// Whether the progress went from one side of a corner's vertex to the other.
    pub fn crosses_vertex(&self, from: f64, to: f64) -> bool {
        self.corners
            .iter()
            .any(|z| (from - z.vertex_arc) * (to - z.vertex_arc) < 0.0)
    }

    /// The corner whose zone holds arc length `s`, if any.
    pub fn corner_at(&self, s: f64) -> Option<(usize, &CornerZone)> {
        self.corners
            .iter()
            .enumerate()
            .find(|(_, z)| (s - z.vertex_arc).abs() <= z.half_width)
    }
}

/// A task's family. Its behaviour follows from it: whether there is a turning point,
/// where the analytic controllers start, whether the seam loops round a cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TaskKind {
    /// One straight seam along a wall.
    StraightSeam,
    /// One 90° inside corner, the robot starting at its turning point.
    CornerTurn,
    /// A whole cell: four corners and a closed seam, with the robot's own Fig. 4
    /// supervisor state (corner counter, turning flag) observed.
    LatticeCell,
}

impl TaskKind {
    /// The family's name (`latticeweld.spec.TaskSpec.kind`; Python maps it to its classes).
    pub const fn name(self) -> &'static str {
        match self {
            Self::StraightSeam => "straight_seam",
            Self::CornerTurn => "corner_turn",
            Self::LatticeCell => "lattice_cell",
        }
    }

    /// Whether P0 must hold a turning point (and so the turn_offset option applies).
    pub const fn has_turning_point(self) -> bool {
        matches!(self, Self::CornerTurn | Self::LatticeCell)
    }

    /// Whether an analytic controller starts in its turning phase.
    pub const fn starts_turning(self) -> bool {
        matches!(self, Self::CornerTurn)
    }

    /// Whether the seam goes round a whole cell.
    pub const fn is_cell(self) -> bool {
        matches!(self, Self::LatticeCell)
    }

    /// One corner alone (CornerTurn).
    pub const fn is_corner(self) -> bool {
        matches!(self, Self::CornerTurn)
    }
}

/// One task.
#[derive(Debug)]
pub struct TaskDef {
    /// Core name, as `CoreEnv(task, ...)` takes it.
    pub name: &'static str,
    /// Gymnasium id.
    pub id: &'static str,
    /// The task's family: what the episode is (a straight seam, a corner, a whole cell).
    pub kind: TaskKind,
    pub max_episode_steps: u32,
    pub obs_dim: usize,
    pub reward: RewardVersion,
    /// Option defaults over [`EnvConfig::new`]'s base values.
    pub defaults: &'static [(&'static str, f64)],
    pub layout: fn(&EnvConfig) -> Layout,
    pub initial_state: fn(&EnvConfig, &Layout, &mut Xoshiro256PlusPlus) -> State,
    /// One line for the docs.
    pub summary: &'static str,
}

impl PartialEq for TaskDef {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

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

/// The feasible turning offsets of a robot: the body circle must clear both walls
/// (x0 ≥ r_body + 10 mm), and at the diagonal of the turn the slider must reach the corner
/// (x0 √2 ≤ l_ts + l_torch − 5 mm). docs/model.md §8.1 derives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurnGeometry {
    pub low: f64,
    pub high: f64,
}

impl TurnGeometry {
    pub fn feasible(p: &RobotParams) -> Self {
        Self {
            low: p.r_body + 0.010,
            high: (p.l_ts + p.l_torch - 0.005) / std::f64::consts::SQRT_2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
