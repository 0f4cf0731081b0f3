//! Everything that configures an env: the config, setting options by name, validation and
//! per-episode draws, all following from the one table of options in `super::options`
//! (name, unit, valid range, meaning, getter and setter), as do the error messages, the
//! Python-side option list and the docs table.

use std::fmt;

use crate::error::{Error, Result};
use crate::params::RobotParams;
use crate::sensors::SensorNoise;

use super::tasks::{TaskDef, TurnGeometry};

pub use super::choices::{ActionMode, Residual, Sampling};
pub use super::options::{OptionSpec, Valid, OPTIONS};

/// A per-episode uniform draw range of a numeric option (domain randomisation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawRange {
    pub low: f64,
    pub high: f64,
}

/// Everything that configures an env. Defaults come from the task ([`TaskDef::defaults`])
/// over [`EnvConfig::new`]'s base values; docs/envs.md has the table.
#[derive(Clone, Debug)]
pub struct EnvConfig {
    pub task: &'static TaskDef,
    pub control_dt: f64,
    pub physics_dt: f64,
    pub max_episode_steps: u32,
    pub action_mode: ActionMode,
    pub sampling: Sampling,
    pub tau_wheel_max: f64,
    pub tau_slider_max: f64,
    pub u_p_max: f64,
    pub v_ref: f64,
    pub seam_lost_bound: f64,
    pub noise: SensorNoise,
    /// Scale of [`SensorNoise::typical`] last set by the `noise` option (for draws).
    pub noise_scale: f64,
    pub mismatch: f64,
    /// Control periods between a measurement and the observation that shows it (0: none).
    pub measurement_delay: u32,
    /// First-order time constant of the actuators on the commanded torques, s (0: none).
    pub actuator_lag: f64,
    /// Wheel-encoder resolution, counts per wheel revolution (0: ideal encoders); the wheel
    /// speeds are then count differences over the control period.
    pub encoder_counts: f64,
    /// The plant's viscous frictions: disturbances the nominal model does not know. Their one
    /// home; `params.wheel_friction` is refused.
    pub wheel_friction: f64,
    pub slider_friction: f64,
    /// The magnet's holding force on P0 while turning, N (0: off; corner tasks).
    pub magnet_hold: f64,
    pub init_spread: f64,
    /// Turning offset x0: P0's distance from both walls at the turning point, m.
    pub turn_offset: f64,
    /// CornerTurn: how far into the turn an episode starts, rad (0: the paper's start).
    pub start_rotation: f64,
    /// Episode end when the true P0 leaves the turning point by more than this, m (0: off).
    pub turn_point_tolerance: f64,
    /// LatticeCell's inside width (West to East wall) and length (South to North), m.
    pub cell_width: f64,
    pub cell_length: f64,
    pub residual: Residual,
    pub residual_scale: f64,
    /// Per-episode draws: (option name, range), kept in [`OPTIONS`] order (whatever order they
    /// were given in) and drawn in that order at every reset.
    pub draws: Vec<(&'static str, DrawRange)>,
    /// Nominal model: what the analytic controllers and the computed-torque action believe.
    pub nominal: RobotParams,
}

/// A configuration value from a caller.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigValue {
    Num(f64),
    Str(String),
    /// A (low, high) pair, for `<name>_range` draws.
    Range(f64, f64),
}

fn option(name: &str) -> Result<&'static OptionSpec> {
    OPTIONS.iter().find(|o| o.name == name).ok_or_else(|| {
        let mut known: Vec<String> = OPTIONS.iter().map(|o| o.name.to_string()).collect();
        known.extend(
            OPTIONS
                .iter()
                .filter(|o| o.drawable)
                .map(|o| format!("{}_range", o.name)),
        );
        known.extend(["noise.<channel>".into(), "params.<field>".into()]);
        let known: Vec<&str> = known.iter().map(|s| s.as_str()).collect();
        Error::unknown(name, &known)
    })
}

impl EnvConfig {
    /// The task's defaults.
    pub fn new(task: &'static TaskDef) -> Self {
        let mut c = Self {
            task,
            control_dt: 0.1,
            physics_dt: 0.01,
            max_episode_steps: task.max_episode_steps,
            action_mode: ActionMode::Torque,
            sampling: Sampling::Substep,
            tau_wheel_max: 0.1,
            tau_slider_max: crate::control::SLIDER_INPUT_MAX,
            u_p_max: 8.0,
            v_ref: 0.0075,
            seam_lost_bound: 0.015,
            noise: SensorNoise::default(),
            noise_scale: 0.0,
            mismatch: 0.0,
            measurement_delay: 0,
            actuator_lag: 0.0,
            encoder_counts: 0.0,
            wheel_friction: 0.0,
            slider_friction: 0.0,
            magnet_hold: 0.0,
            init_spread: 0.0,
            turn_offset: super::tasks::TURN_OFFSET,
            start_rotation: 0.0,
            turn_point_tolerance: 0.0,
            cell_width: 1.0,
            cell_length: 1.0,
            residual: Residual::None,
            residual_scale: 0.1,
            draws: Vec::new(),
            nominal: RobotParams::default(),
        };
        for (name, value) in task.defaults {
            (option(name).expect("task defaults name real options").set)(&mut c, *value);
        }
        c
    }

    pub fn substeps(&self) -> usize {
        (self.control_dt / self.physics_dt).round() as usize
    }

    pub fn obs_dim(&self) -> usize {
        self.task.obs_dim
    }

    /// The period at which metrics and checks are sampled, s.
    pub fn sample_dt(&self) -> f64 {
        match self.sampling {
            Sampling::Substep => self.physics_dt,
            Sampling::ControlStep => self.control_dt,
        }
    }

    /// Sets one option by name. `noise.<channel>` sets one std dev; `params.<field>`
    /// overrides a nominal parameter; `<name>_range` draws the option per episode.
    /// Call [`EnvConfig::validate`] after the last change.
    pub fn set(&mut self, name: &str, value: &ConfigValue) -> Result<()> {
        let num = |v: &ConfigValue| match v {
            ConfigValue::Num(x) => Ok(*x),
            other => Err(Error::invalid(name, other, "a number")),
        };
        if let Some(channel) = name.strip_prefix("noise.") {
            return self.noise.set(channel, num(value)?);
        }
        if let Some(field) = name.strip_prefix("params.") {
            if matches!(field, "wheel_friction" | "slider_friction" | "magnet_hold") {
                return Err(Error::invalid(
                    name,
                    value,
                    &format!("not settable here: {field} acts on the plant, unknown to the nominal model; use the top-level option {field}"),
                ));
            }
            return self.nominal.set(field, num(value)?);
        }
        if let Some(base) = name.strip_suffix("_range") {
            let spec = option(base)
                .ok()
                .filter(|o| o.drawable)
                .ok_or_else(|| option(name).unwrap_err())?;
            let ConfigValue::Range(low, high) = *value else {
                return Err(Error::invalid(name, value, "a (low, high) pair"));
            };
            for v in [low, high] {
                if !spec.valid.holds(v) {
                    return Err(Error::invalid(
                        name,
                        format!("({low}, {high})"),
                        &format!("low <= high, both in {}", spec.valid),
                    ));
                }
            }
            if low > high {
                return Err(Error::invalid(
                    name,
                    format!("({low}, {high})"),
                    "low <= high",
                ));
            }
            self.draws.retain(|(n, _)| *n != spec.name);
            let rank = |n: &str| OPTIONS.iter().position(|o| o.name == n);
            let at = self
                .draws
                .iter()
                .position(|(n, _)| rank(n) > rank(spec.name))
                .unwrap_or(self.draws.len());
            self.draws.insert(at, (spec.name, DrawRange { low, high }));
            return Ok(());
        }
        let spec = option(name)?;
        let v = match (&spec.valid, value) {
            (Valid::Name(names), ConfigValue::Str(s)) => match names.iter().position(|n| n == s) {
                Some(i) => i as f64,
                None => {
                    return Err(Error::invalid(
                        name,
                        format!("'{s}'"),
                        &spec.valid.to_string(),
                    ))
                }
            },
            (Valid::Name(_), other) => {
                return Err(Error::invalid(name, other, &spec.valid.to_string()))
            }
            (_, v) => num(v)?,
        };
        if !spec.valid.holds(v) {
            return Err(Error::invalid(
                name,
                v,
                &format!("{} {}", spec.valid, spec.unit),
            ));
        }
        (spec.set)(self, v);
        Ok(())
    }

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
        if self.magnet_hold > 0.0 && (!self.task.turning_point || self.task.cell_loop) {
            return Err(Error::invalid(
                "magnet_hold",
                self.magnet_hold,
                "0 for tasks without a turning point, and for LatticeCell (the magnet model holds P0 all episode)",
            ));
        }
        self.validate_cell()?;
        self.validate_start_rotation()?;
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
        if self.seam_lost_bound > self.nominal.l_torch {
            return Err(Error::invalid(
                "seam_lost_bound",
                self.seam_lost_bound,
                &format!("(0, l_torch = {}] m", self.nominal.l_torch),
            ));
        }
        self.nominal.validate()?;
        if self.task.turning_point {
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
        if !self.task.cell_loop {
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
        let (w_min, l_min) = super::tasks::lattice_cell::min_size(x0_max);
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

    /// `start_rotation` places the robot part-way through CornerTurn's one turn; other tasks
    /// start on a straight run and have no such start.
    fn validate_start_rotation(&self) -> Result<()> {
        let corner_turn = self.task.turning_point && !self.task.cell_loop;
        let drawn = self.draws.iter().any(|d| d.0 == "start_rotation");
        if !corner_turn && (self.start_rotation != 0.0 || drawn) {
            return Err(Error::invalid(
                "start_rotation",
                self.start_rotation,
                "0 rad (the option only applies to CornerTurn)",
            ));
        }
        Ok(())
    }

    /// Refuses one call that gives both an option and its `_range` (or one name twice): which
    /// of the two wins would depend on the path it came by.
    fn check_no_pair(pairs: &[(String, ConfigValue)]) -> Result<()> {
        for (i, (name, value)) in pairs.iter().enumerate() {
            let base = name.strip_suffix("_range").unwrap_or(name);
            if let Some((other, _)) = pairs[..i]
                .iter()
                .find(|(n, _)| n == name || n.strip_suffix("_range").unwrap_or(n) == base)
            {
                let rule = if other == name {
                    format!("{name} given once")
                } else {
                    format!("either {base} (a fixed value) or {base}_range (a per-episode draw), not both")
                };
                return Err(Error::invalid(name, value, &rule));
            }
        }
        Ok(())
    }

    /// Builds a config from name/value pairs over the task's defaults and validates it.
    pub fn from_pairs(task: &'static TaskDef, pairs: &[(String, ConfigValue)]) -> Result<Self> {
        Self::check_no_pair(pairs)?;
        let mut c = Self::new(task);
        for (k, v) in pairs {
            c.set(k, v)?;
        }
        c.validate()?;
        Ok(c)
    }

    /// A copy with `pairs` applied: the options that may change between episodes
    /// (every option not [`OptionSpec::fixed`], its `_range`, and `noise.<channel>`). Setting
    /// an option ends its draw. Validated.
    pub fn with_options(&self, pairs: &[(String, ConfigValue)]) -> Result<Self> {
        Self::check_no_pair(pairs)?;
        let mut c = self.clone();
        for (name, value) in pairs {
            let base = name.strip_suffix("_range").unwrap_or(name);
            if name.starts_with("params.") || option(base).is_ok_and(|o| o.fixed) {
                let mut changeable: Vec<String> = Vec::new();
                for o in OPTIONS.iter().filter(|o| !o.fixed) {
                    changeable.push(o.name.to_string());
                    if o.drawable {
                        changeable.push(format!("{}_range", o.name));
                    }
                }
                changeable.push("noise.<channel>".into());
                return Err(Error::Fixed {
                    name: name.clone(),
                    changeable: changeable.join(", "),
                });
            }
            c.set(name, value)?;
            if base == name.as_str() {
                c.draws.retain(|(n, _)| *n != base);
            }
        }
        c.validate()?;
        Ok(c)
    }

    /// The config of one episode: every `<name>_range` drawn uniformly, in order.
    pub fn draw_episode(&self, rng: &mut crate::rng::Xoshiro256PlusPlus) -> Self {
        use rand::Rng as _;
        let mut c = self.clone();
        for (name, r) in &self.draws {
            let v = if r.high > r.low {
                rng.random_range(r.low..=r.high)
            } else {
                r.low
            };
            (option(name).expect("draws name real options").set)(&mut c, v);
        }
        c
    }
}

impl fmt::Display for ConfigValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigValue::Num(x) => write!(f, "{x}"),
            ConfigValue::Str(s) => write!(f, "'{s}'"),
            ConfigValue::Range(a, b) => write!(f, "({a}, {b})"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::tasks::{CORNER_TURN_V0, CORNER_TURN_V1, TASKS};

    #[test]
    fn every_option_round_trips_through_its_getter_and_setter() {
        for task in TASKS {
            let c = EnvConfig::new(task);
            c.validate().unwrap();
            for spec in &OPTIONS {
                let mut d = c.clone();
                let v = (spec.get)(&c);
                (spec.set)(&mut d, v);
                assert_eq!((spec.get)(&d).to_bits(), v.to_bits(), "{}", spec.name);
            }
        }
    }

    #[test]
    fn out_of_range_values_name_the_option_and_range() {
        for spec in OPTIONS
            .iter()
            .filter(|o| !matches!(o.valid, Valid::Name(_)))
        {
            let mut c = EnvConfig::new(&CORNER_TURN_V0);
            let err = c
                .set(spec.name, &ConfigValue::Num(-1.0))
                .unwrap_err()
                .to_string();
            assert!(
                err.contains(spec.name) && err.contains("valid range"),
                "{err}"
            );
            let err = c
                .set(spec.name, &ConfigValue::Num(f64::NAN))
                .unwrap_err()
                .to_string();
            assert!(err.contains(spec.name), "{err}");
        }
        let mut c = EnvConfig::new(&CORNER_TURN_V0);
        assert!(c
            .set("action_mode", &ConfigValue::Str("fast".into()))
            .unwrap_err()
            .to_string()
            .contains("'torque'"));
        assert!(c
            .set("params.wheel_friction", &ConfigValue::Num(5.0))
            .is_err());
        assert!(c
            .set("nope", &ConfigValue::Num(1.0))
            .unwrap_err()
            .to_string()
            .contains("v_ref_range"));
        assert!(c
            .set("control_dt_range", &ConfigValue::Range(0.1, 0.2))
            .is_err());
        assert!(c
            .set("v_ref_range", &ConfigValue::Range(0.009, 0.006))
            .is_err());
    }

    #[test]
    fn turn_offset_outside_the_feasible_range_is_refused() {
        let mut c = EnvConfig::new(&CORNER_TURN_V1);
        c.set("turn_offset", &ConfigValue::Num(0.14)).unwrap();
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("turn_offset"));
        c.set("turn_offset", &ConfigValue::Num(0.23)).unwrap();
        c.validate().unwrap();
        c.set("turn_offset_range", &ConfigValue::Range(0.2, 0.3))
            .unwrap();
        assert!(c.validate().is_err());
    }

    #[test]
    fn tiny_physics_dt_is_refused_before_it_can_hang_a_step() {
        let mut c = EnvConfig::new(&CORNER_TURN_V0);
        c.set("physics_dt", &ConfigValue::Num(1e-9)).unwrap();
        c.set("control_dt", &ConfigValue::Num(1.0)).unwrap();
        assert!(c.validate().unwrap_err().to_string().contains("physics_dt"));
    }
}
