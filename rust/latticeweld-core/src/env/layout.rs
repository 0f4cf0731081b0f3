//! Where a task's seam lies: the layout (cell, seam path, turning points, corner zones) and
//! its queries along the seam, and the geometry that bounds a feasible layout (turning
//! offsets, cell sizes). Below the config and the tasks, which both read it.

use crate::geometry::{Cell, Vec2};
use crate::params::RobotParams;

use super::seam::SeamPath;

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

/// LatticeCell's geometry: where the start lies and the smallest cell it can weld.
pub mod cell {
    /// The start's distance from the South wall: Fig. 5's start (Pc at 257 mm from the West
    /// wall, heading 80°, slider 175 mm), placed this far north of the South wall's root, m.
    pub const START_OFFSET: f64 = 0.10;
    /// Tip distance past the start where the arc starts (Fig. 5: Y = 80 mm), m.
    pub const ARC_START: f64 = 0.08;
    /// Shortest straight run between two turning zones that the cell must leave, m.
    pub const MIN_STRAIGHT: f64 = 0.20;

    /// The cell's smallest feasible (width, length) for a turning offset x0: a straight run of
    /// MIN_STRAIGHT between the turning zones (2 x0 wide) on every wall; the West wall also
    /// holds the start (x0 + START_OFFSET from the South wall, welding ARC_START later).
    pub fn min_size(x0: f64) -> (f64, f64) {
        let width = 2.0 * x0 + MIN_STRAIGHT;
        let length = (x0 + START_OFFSET + ARC_START) + MIN_STRAIGHT + x0;
        (width, length.max(width))
    }
}
