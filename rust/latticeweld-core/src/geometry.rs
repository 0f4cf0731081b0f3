//! The lattice cell, its walls and seams, the torch tip, and the sensors' ray geometry.
//!
//! The cell is the rectangle `[x_min, x_max] × [y_min, y_max]` seen from above; its
//! four walls stand on the boundary, and the seams are the wall roots (the boundary
//! lines). The robot welds with the wall on its left, so it goes round the cell
//! clockwise: along West (X = x_min) towards +Y, North (Y = y_max) towards +X, East
//! towards −Y, South towards −X. The slider points to the robot's left, along
//! u(φ) = (−sin φ, cos φ); the heading is h(φ) = (cos φ, sin φ).

use crate::error::{Error, Result};
use crate::params::RobotParams;
use crate::plant::{idx, State};

pub type Vec2 = [f64; 2];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wall {
    West,
    North,
    East,
    South,
}

impl Wall {
    /// Welding direction along this wall with the wall on the robot's left.
    pub fn tangent(self) -> Vec2 {
        match self {
            Wall::West => [0.0, 1.0],
            Wall::North => [1.0, 0.0],
            Wall::East => [0.0, -1.0],
            Wall::South => [-1.0, 0.0],
        }
    }

    /// Heading (rad) of the welding direction.
    pub fn heading(self) -> f64 {
        let t = self.tangent();
        t[1].atan2(t[0])
    }
}

/// A rectangular lattice cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    pub x_min: f64,
    pub x_max: f64,
    pub y_min: f64,
    pub y_max: f64,
}

impl Cell {
    pub fn new(x_min: f64, x_max: f64, y_min: f64, y_max: f64) -> Result<Self> {
        for (name, v) in [
            ("x_min", x_min),
            ("x_max", x_max),
            ("y_min", y_min),
            ("y_max", y_max),
        ] {
            if !v.is_finite() {
                return Err(Error::invalid(name, v, "finite numbers"));
            }
        }
        if x_max <= x_min {
            return Err(Error::invalid("x_max", x_max, "(x_min, inf)"));
        }
        if y_max <= y_min {
            return Err(Error::invalid("y_max", y_max, "(y_min, inf)"));
        }
        Ok(Self {
            x_min,
            x_max,
            y_min,
            y_max,
        })
    }

    /// Signed distance from `p` to the nearest wall root (positive inside the cell) and that wall.
    pub fn nearest_wall(&self, p: Vec2) -> (f64, Wall) {
        let candidates = [
            (p[0] - self.x_min, Wall::West),
            (self.y_max - p[1], Wall::North),
            (self.x_max - p[0], Wall::East),
            (p[1] - self.y_min, Wall::South),
        ];
        let mut best = candidates[0];
        for c in &candidates[1..] {
            if c.0 < best.0 {
                best = *c;
            }
        }
        best
    }

    /// Distance along the ray from `origin` in unit direction `dir` to the first wall it meets;
    /// 0 if `origin` is not inside the cell.
    pub fn ray_distance(&self, origin: Vec2, dir: Vec2) -> f64 {
        self.ray_distance_at(origin, dir, self.nearest_wall(origin).0)
    }

    /// [`Cell::ray_distance`] with `origin`'s nearest-wall distance `gap` already known.
    fn ray_distance_at(&self, origin: Vec2, dir: Vec2, gap: f64) -> f64 {
        if gap <= 0.0 {
            return 0.0;
        }
        let mut t = f64::INFINITY;
        if dir[0] < 0.0 {
            t = t.min((self.x_min - origin[0]) / dir[0]);
        } else if dir[0] > 0.0 {
            t = t.min((self.x_max - origin[0]) / dir[0]);
        }
        if dir[1] < 0.0 {
            t = t.min((self.y_min - origin[1]) / dir[1]);
        } else if dir[1] > 0.0 {
            t = t.min((self.y_max - origin[1]) / dir[1]);
        }
        t
    }
}

/// Heading unit vector h(φ).
pub fn heading_dir(phi: f64) -> Vec2 {
    [phi.cos(), phi.sin()]
}

/// Slider direction u(φ), to the robot's left.
pub fn slider_dir(phi: f64) -> Vec2 {
    [-phi.sin(), phi.cos()]
}

/// Geometric centre P0 = Pc − d h(φ) (constraint (2): Pc lies d ahead of P0).
pub fn p0(p: &RobotParams, x: &State) -> Vec2 {
    let h = heading_dir(x[idx::PHI]);
    [x[idx::X_C] - p.d * h[0], x[idx::Y_C] - p.d * h[1]]
}

/// True tip geometry relative to the seams.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipGeometry {
    pub tip: Vec2,
    /// Signed distance from the tip to the nearest seam (wall root): positive short of the
    /// wall, negative past it. m.
    pub seam_error: f64,
    /// Tip speed along the nearest seam in the welding direction. Reduces to eq (20) on the
    /// West wall. m/s.
    pub weld_speed: f64,
    pub wall: Wall,
}

pub fn tip_geometry(p: &RobotParams, cell: &Cell, x: &State) -> TipGeometry {
    substep_geometry(p, cell, x).tip
}

/// What the env checks after every physics substep, with one sin/cos evaluation:
/// the tip geometry, P0, and the seam sensor's raw reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubstepGeometry {
    pub tip: TipGeometry,
    pub p0: Vec2,
    /// P0's distance from the nearest wall root (positive inside), m.
    pub p0_wall_gap: f64,
    pub x_s_raw: f64,
}

/// The torch tip is at P0 + (x_ts + l_torch) u(φ) (x_tss of eq (20) is x_ts + l_torch) and
/// moves at (v − (x_ts + l_torch) φ̇) h + ẋ_ts u; the weld speed is that velocity along the
/// nearest seam.
pub fn substep_geometry(p: &RobotParams, cell: &Cell, x: &State) -> SubstepGeometry {
    let k = p.r_w / (2.0 * p.b);
    substep_geometry_at(p, k, cell, x, x[idx::PHI].sin_cos())
}

/// [`substep_geometry`] with (sin φ, cos φ) of `x` and k = r_w/(2b) (eq 14, the plant's
/// `c()`) already known: no division for them per substep.
pub fn substep_geometry_at(
    p: &RobotParams,
    k: f64,
    cell: &Cell,
    x: &State,
    (s, c): (f64, f64),
) -> SubstepGeometry {
    let (h, u) = ([c, s], [-s, c]);
    let o = [x[idx::X_C] - p.d * c, x[idx::Y_C] - p.d * s];
    let reach = x[idx::X_TS] + p.l_torch;
    let tip = [o[0] + reach * u[0], o[1] + reach * u[1]];
    let (seam_error, wall) = cell.nearest_wall(tip);
    let gap = cell.nearest_wall(o).0;
    let v = 0.5 * p.r_w * (x[idx::DTH_R] + x[idx::DTH_L]);
    let phi_dot = k * (x[idx::DTH_R] - x[idx::DTH_L]);
    let along = v - reach * phi_dot;
    let dx = x[idx::DX_TS];
    let t = wall.tangent();
    let weld_speed = (along * h[0] + dx * u[0]) * t[0] + (along * h[1] + dx * u[1]) * t[1];
    SubstepGeometry {
        tip: TipGeometry {
            tip,
            seam_error,
            weld_speed,
            wall,
        },
        p0: o,
        p0_wall_gap: gap,
        x_s_raw: cell.ray_distance_at(o, u, gap) - x[idx::X_TS],
    }
}

/// Raw (noise-free, unsaturated) sensor geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayReadings {
    /// Seam-tracking sensor before saturation: wall distance along u from the slider head
    /// (eq 23 generalised to any wall). Negative means the slider head is past a wall.
    pub x_s_raw: f64,
    /// Rear compensating sensor: distance along u from P0 − a h to the wall, unsaturated.
    pub rear_raw: f64,
    /// Front proximity sensor: distance along h from P0 + a h to the wall, unsaturated.
    pub prox_raw: f64,
}

pub fn ray_readings(p: &RobotParams, cell: &Cell, x: &State) -> RayReadings {
    ray_readings_at(p, cell, x, x[idx::PHI].sin_cos())
}

/// [`ray_readings`] with (sin φ, cos φ) of `x` already known.
pub fn ray_readings_at(p: &RobotParams, cell: &Cell, x: &State, (s, c): (f64, f64)) -> RayReadings {
    // h(φ), u(φ) and P0 as `heading_dir`, `slider_dir` and `p0` compute them.
    let (h, u) = ([c, s], [-s, c]);
    let o = [x[idx::X_C] - p.d * h[0], x[idx::Y_C] - p.d * h[1]];
    let hit = cell.ray_distance(o, u);
    let rear = [o[0] - p.a * h[0], o[1] - p.a * h[1]];
    let front = [o[0] + p.a * h[0], o[1] + p.a * h[1]];
    RayReadings {
        x_s_raw: hit - x[idx::X_TS],
        rear_raw: cell.ray_distance(rear, u),
        prox_raw: cell.ray_distance(front, h),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq23_with_section4_numbers() {
        // §4: P0 at 257 mm from the West wall (the paper uses x_c there), phi = 80 deg,
        // x_ts = 175 mm gives x_s = 257/sin(80 deg) - 175 = 85.964 mm.
        let p = RobotParams::default();
        let cell = Cell::new(0.0, 2.0, -1.0, 1.0).unwrap();
        let phi = 80f64.to_radians();
        let h = heading_dir(phi);
        let mut x = [0.0; 9];
        x[idx::X_C] = 0.257 + p.d * h[0];
        x[idx::Y_C] = p.d * h[1];
        x[idx::PHI] = phi;
        x[idx::X_TS] = 0.175;
        let r = ray_readings(&p, &cell, &x);
        assert!((r.x_s_raw - 0.085964).abs() < 1e-6, "{}", r.x_s_raw);
    }

    #[test]
    fn tip_on_seam_when_sensor_reads_torch_reach() {
        let p = RobotParams::default();
        let cell = Cell::new(0.0, 2.0, -1.0, 1.0).unwrap();
        let mut x = [0.0; 9];
        x[idx::PHI] = std::f64::consts::FRAC_PI_2;
        x[idx::X_C] = 0.255;
        x[idx::X_TS] = 0.255 - p.l_torch;
        let g = tip_geometry(&p, &cell, &x);
        assert!(g.seam_error.abs() < 1e-12);
        assert_eq!(g.wall, Wall::West);
        let r = ray_readings(&p, &cell, &x);
        assert!((r.x_s_raw - p.l_torch).abs() < 1e-12);
    }

    #[test]
    fn substep_geometry_agrees_with_the_separate_functions() {
        let p = RobotParams::default();
        let cell = Cell::new(0.0, 1.0, -0.5, 0.5).unwrap();
        let x = [0.3, 0.2, 1.2, 0.0, 0.0, 0.3, -0.1, 0.2, 0.004];
        let g = substep_geometry(&p, &cell, &x);
        let t = tip_geometry(&p, &cell, &x);
        assert!((g.tip.seam_error - t.seam_error).abs() < 1e-15);
        assert!((g.tip.weld_speed - t.weld_speed).abs() < 1e-15);
        assert_eq!(g.tip.wall, t.wall);
        assert!((g.x_s_raw - ray_readings(&p, &cell, &x).x_s_raw).abs() < 1e-15);
        assert!((g.p0[0] - p0(&p, &x)[0]).abs() < 1e-15);
    }

    #[test]
    fn ray_distance_hits_nearest_wall() {
        let cell = Cell::new(0.0, 1.0, 0.0, 1.0).unwrap();
        assert!((cell.ray_distance([0.25, 0.5], [-1.0, 0.0]) - 0.25).abs() < 1e-15);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert!((cell.ray_distance([0.75, 0.75], [s, s]) - 0.25 * 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(cell.ray_distance([1.5, 0.5], [1.0, 0.0]), 0.0);
        assert!(Cell::new(0.0, 0.0, 0.0, 1.0).is_err());
    }
}
