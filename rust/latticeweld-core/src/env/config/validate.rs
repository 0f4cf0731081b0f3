//! Validation of a config: every option within its range, then the rules across options
//! and the task's own (cell size, start rotation, the feasible turning offsets).

use super::{EnvConfig, OPTIONS};
use crate::env::layout::TurnGeometry;
use crate::error::{Error, Result};
use crate::params::RobotParams;

impl EnvConfig {
    /// Validates every option against [`OPTIONS`] and the checks that involve two of them;
    /// errors name the option and its valid range.
    pub fn validate(&self) -> Result<()> {
        for spec in &OPTIONS {
            let v = (spec.get)(self);
            if !spec.valid.holds(v) {
                return Err(Error::invalid(
                    spec.name,
                    v,
                    &format!("{} {}", spec.valid, spec.unit),
                ));
            }
        }
        self.validate_periods()?;
        if self.magnet_hold > 0.0
            && (!self.task.kind.has_turning_point() || self.task.kind.is_cell())
        {
            return Err(Error::invalid(
                "magnet_hold",
                self.magnet_hold,
                "0 for tasks without a turning point, and for LatticeCell (the magnet model holds P0 all episode)",
            ));
        }
        self.validate_cell()?;
        self.validate_corner_turn_starts()?;
        self.validate_mismatch_range()?;
        if self.seam_lost_bound > self.nominal.l_torch {
            return Err(Error::invalid(
                "seam_lost_bound",
                self.seam_lost_bound,
                &format!("(0, l_torch = {}] m", self.nominal.l_torch),
            ));
        }
        self.nominal.validate()?;
        self.validate_turn_offsets()?;
        Ok(())
    }

    /// The control period a whole multiple of the physics step, at most 10,000 substeps.
    fn validate_periods(&self) -> Result<()> {
        if self.control_dt < self.physics_dt {
            return Err(Error::invalid(
                "control_dt",
                self.control_dt,
                "[physics_dt, 1] s",
            ));
        }
        let ratio = self.control_dt / self.physics_dt;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(Error::invalid(
                "control_dt",
                self.control_dt,
                "a whole multiple of physics_dt",
            ));
        }
        if ratio.round() > 10_000.0 {
            return Err(Error::invalid(
                "physics_dt",
                self.physics_dt,
                "at least control_dt / 10000 (at most 10000 substeps per control step)",
            ));
        }
        let per_action = self.action_period / self.control_dt;
        if self.action_period != 0.0
            && (per_action < 1.0 - 1e-9
                || (per_action - per_action.round()).abs() > 1e-9 * per_action)
        {
            return Err(Error::invalid(
                "action_period",
                self.action_period,
                &format!(
                    "0 (every control step) or a whole multiple of control_dt ({} s), at most 1 s",
                    self.control_dt
                ),
            ));
        }
        Ok(())
    }

    /// The parameters `mismatch` scales stay finite at the largest mismatch an episode can
    /// draw.
    fn validate_mismatch_range(&self) -> Result<()> {
        let most = 1.0
            + self
                .draws
                .iter()
                .filter(|d| d.0 == "mismatch")
                .map(|d| d.1.high)
                .fold(self.mismatch, f64::max);
        if let Some((name, f)) = RobotParams::MISMATCH_FIELD_NAMES
            .iter()
            .zip(self.nominal.mismatch_fields())
            .find(|(_, f)| !(*f * most).is_finite())
        {
            return Err(Error::invalid(
                &format!("params.{name}"),
                f,
                &format!("values that stay finite when scaled by 1 + mismatch = {most}"),
            ));
        }
        Ok(())
    }

    /// Every turning offset an episode can have within the feasible range.
    fn validate_turn_offsets(&self) -> Result<()> {
        if !self.task.kind.has_turning_point() {
            return Ok(());
        }
        let TurnGeometry { low, high } = TurnGeometry::feasible(&self.nominal);
        for x0 in self.turn_offsets() {
            if !(low..=high).contains(&x0) {
                return Err(Error::invalid(
                    "turn_offset",
                    x0,
                    &format!("[{:.6}, {:.6}] m (body clearance r_body + 10 mm to the slider's reach (l_ts + l_torch - 5 mm)/sqrt 2, rounded inwards)", (low * 1e6).ceil() / 1e6, (high * 1e6).floor() / 1e6),
                ));
            }
        }
        Ok(())
    }

    /// The configured turning offset and both ends of its drawn range, if any: every
    /// offset an episode can have at its extremes.
    pub fn turn_offsets(&self) -> Vec<f64> {
        let mut offsets = vec![self.turn_offset];
        offsets.extend(
            self.draws
                .iter()
                .filter(|d| d.0 == "turn_offset")
                .flat_map(|d| [d.1.low, d.1.high]),
        );
        offsets
    }

    /// The cell options: LatticeCell's sizes must leave a straight run between turning
    /// zones (for every drawn size and offset); other tasks have no cell option.
    fn validate_cell(&self) -> Result<()> {
        let range = |name: &str, value: f64| {
            self.draws
                .iter()
                .filter(|d| d.0 == name)
                .fold((value, value), |(lo, hi), d| {
                    (lo.min(d.1.low), hi.max(d.1.high))
                })
        };
        let (width, length) = (
            range("cell_width", self.cell_width),
            range("cell_length", self.cell_length),
        );
        if !self.task.kind.is_cell() {
            for (name, (lo, hi)) in [("cell_width", width), ("cell_length", length)] {
                if lo != 1.0 || hi != 1.0 {
                    return Err(Error::invalid(
                        name,
                        lo,
                        "1 (the option only applies to LatticeCell)",
                    ));
                }
            }
            return Ok(());
        }
        let x0_max = range("turn_offset", self.turn_offset).1;
        let (w_min, l_min) = crate::env::layout::cell::min_size(x0_max);
        for (name, lo, min) in [
            ("cell_width", width.0, w_min),
            ("cell_length", length.0, l_min),
        ] {
            if lo < min - 1e-12 {
                return Err(Error::invalid(
                    name,
                    lo,
                    &format!("[{min:.3}, 1.5] m for the turning offset {x0_max} m (a 0.2 m straight run between turning zones)"),
                ));
            }
        }
        Ok(())
    }

    /// `start_rotation` places the robot part-way through CornerTurn's one turn and
    /// `start_speed` starts it rolling into it; other tasks start on a straight run and have
    /// no such start.
    fn validate_corner_turn_starts(&self) -> Result<()> {
        let corner_turn = self.task.kind.is_corner();
        for (name, value, unit) in [
            ("start_rotation", self.start_rotation, " rad"),
            ("start_speed", self.start_speed, ""),
        ] {
            let drawn = self.draws.iter().any(|d| d.0 == name);
            if !corner_turn && (value != 0.0 || drawn) {
                return Err(Error::invalid(
                    name,
                    value,
                    &format!("0{unit} (the option only applies to CornerTurn)"),
                ));
            }
        }
        Ok(())
    }
}
