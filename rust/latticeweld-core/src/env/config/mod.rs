//! Everything that configures an env: the config, setting options by name, validation and
//! per-episode draws, all following from the one table of options in `super::options`
//! (name, unit, valid range, meaning, getter and setter), as do the error messages, the
//! Python-side option list and the docs table.

use std::fmt;

use crate::params::RobotParams;
use crate::sensors::SensorNoise;

pub mod task_def;

use task_def::TaskDef;

pub use super::choices::{ActionMode, Residual, Sampling};
mod options;
pub use options::{OptionSpec, Valid, OPTIONS};

mod by_name;
use by_name::option;
mod validate;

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
    /// How often the agent acts, s: each action is held for this many seconds of control
    /// steps (a whole number of them); 0, the default, is every control step.
    pub action_period: f64,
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
    /// CornerTurn: the start's wheel speeds as a fraction of the weld speed's, v_ref / r_w
    /// (0: at rest, the paper's start).
    pub start_speed: f64,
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

impl EnvConfig {
    /// The task's defaults.
    pub fn new(task: &'static TaskDef) -> Self {
        let mut c = Self {
            task,
            control_dt: 0.1,
            action_period: 0.0,
            physics_dt: 0.01,
            max_episode_steps: task.max_episode_steps,
            action_mode: ActionMode::Torque,
            sampling: Sampling::Substep,
            tau_wheel_max: 0.1,
            tau_slider_max: crate::control::SLIDER_INPUT_MAX,
            u_p_max: 8.0,
            v_ref: crate::params::table2::V_REF,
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
            turn_offset: crate::params::table2::TURN_OFFSET,
            start_rotation: 0.0,
            start_speed: 0.0,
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

    /// Control steps each action is held for (`action_period` / `control_dt`, at least 1).
    pub fn control_steps_per_action(&self) -> u32 {
        if self.action_period == 0.0 {
            1
        } else {
            (self.action_period / self.control_dt).round().max(1.0) as u32
        }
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
mod tests;
