//! What a task is: its family (`TaskKind`, whose rules follow from it) and its definition
//! (`TaskDef`). Beside the config, which names its task; the tasks themselves (`env::tasks`)
//! are values of this type.

use super::EnvConfig;
use crate::env::layout::Layout;
use crate::env::reward::RewardVersion;
use crate::plant::State;
use crate::rng::Xoshiro256PlusPlus;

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
