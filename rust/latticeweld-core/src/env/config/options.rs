//! The one table of env options: name, unit, valid range, meaning, whether it is fixed at
//! construction or drawable per episode, getter and setter (`super::config` sets, validates
//! and draws from it).

use std::fmt;

use super::{ActionMode, EnvConfig, Residual, Sampling};
use crate::sensors::SensorNoise;

/// How an option's valid range is written and checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Valid {
    /// lo < v ≤ hi (or lo ≤ v ≤ hi when `closed_low`).
    Interval { lo: f64, hi: f64, closed_low: bool },
    /// A whole number in [lo, hi).
    Whole { lo: f64, hi: f64 },
    /// One of the names.
    Name(&'static [&'static str]),
}

impl Valid {
    pub fn holds(&self, v: f64) -> bool {
        match *self {
            Valid::Interval { lo, hi, closed_low } => {
                v.is_finite() && (if closed_low { v >= lo } else { v > lo }) && v <= hi
            }
            Valid::Whole { lo, hi } => v.is_finite() && v >= lo && v < hi && v.fract() == 0.0,
            Valid::Name(names) => v >= 0.0 && (v as usize) < names.len() && v.fract() == 0.0,
        }
    }
}

impl fmt::Display for Valid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let num = |x: f64| {
            if x.is_infinite() {
                "inf".to_string()
            } else {
                format!("{x}")
            }
        };
        match *self {
            Valid::Interval { lo, hi, closed_low } => {
                write!(
                    f,
                    "{}{}, {}]",
                    if closed_low { "[" } else { "(" },
                    num(lo),
                    num(hi)
                )
            }
            Valid::Whole { lo, hi } => write!(f, "whole numbers in [{}, {})", num(lo), num(hi)),
            Valid::Name(names) => {
                let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
                write!(f, "one of {}", quoted.join(", "))
            }
        }
    }
}

/// One option of [`EnvConfig`].
#[derive(Clone, Copy, Debug)]
pub struct OptionSpec {
    pub name: &'static str,
    pub unit: &'static str,
    pub valid: Valid,
    pub doc: &'static str,
    /// Fixed at construction: it defines the spaces, the timing or what an action means,
    /// so `set_options` refuses it.
    pub fixed: bool,
    /// Whether a `<name>_range` per-episode draw exists.
    pub drawable: bool,
    pub get: fn(&EnvConfig) -> f64,
    pub set: fn(&mut EnvConfig, f64),
}

const POSITIVE: Valid = Valid::Interval {
    lo: 0.0,
    hi: f64::INFINITY,
    closed_low: false,
};
const NON_NEGATIVE: Valid = Valid::Interval {
    lo: 0.0,
    hi: f64::INFINITY,
    closed_low: true,
};

/// Every option, in docs order. Name-valued options store their index as the number.
pub const OPTIONS: [OptionSpec; 28] = [
    OptionSpec { name: "control_dt", unit: "s", valid: Valid::Interval { lo: 0.0, hi: 1.0, closed_low: false }, doc: "control period; a whole multiple of physics_dt (default 0.1)", fixed: true, drawable: false, get: |c| c.control_dt, set: |c, v| c.control_dt = v },
    OptionSpec { name: "action_period", unit: "s", valid: Valid::Interval { lo: 0.0, hi: 1.0, closed_low: true }, doc: "how often the agent acts: each action is held over this many seconds of control steps, a whole number of them, and a step reports them as one (0, the default: every control step); a residual's base still acts every control step", fixed: true, drawable: false, get: |c| c.action_period, set: |c, v| c.action_period = v },
    OptionSpec { name: "physics_dt", unit: "s", valid: Valid::Interval { lo: 0.0, hi: 0.05, closed_low: false }, doc: "RK4 step (default 0.01, the paper's sampling time)", fixed: true, drawable: false, get: |c| c.physics_dt, set: |c, v| c.physics_dt = v },
    OptionSpec { name: "max_episode_steps", unit: "steps", valid: Valid::Whole { lo: 1.0, hi: 4.0e9 }, doc: "steps before truncation (the task's registered limit; each step is action_period long when that is set)", fixed: false, drawable: false, get: |c| c.max_episode_steps as f64, set: |c, v| c.max_episode_steps = v as u32 },
    OptionSpec { name: "action_mode", unit: "-", valid: Valid::Name(ActionMode::NAMES), doc: "'torque' or 'computed_torque' (eq 25)", fixed: true, drawable: false, get: |c| c.action_mode.index() as f64, set: |c, v| c.action_mode = ActionMode::ALL[v as usize] },
    OptionSpec { name: "sampling", unit: "-", valid: Valid::Name(Sampling::NAMES), doc: "'substep' (default) or 'control_step': where the seam metrics, the reward's sums and the episode-end checks are sampled", fixed: true, drawable: false, get: |c| c.sampling.index() as f64, set: |c, v| c.sampling = Sampling::ALL[v as usize] },
    OptionSpec { name: "tau_wheel_max", unit: "N m", valid: POSITIVE, doc: "wheel torque limit (default 0.1)", fixed: true, drawable: false, get: |c| c.tau_wheel_max, set: |c, v| c.tau_wheel_max = v },
    OptionSpec { name: "tau_slider_max", unit: "N m", valid: POSITIVE, doc: "slider input limit, in the paper's units where J = 100 kg m^2 (default 400)", fixed: true, drawable: false, get: |c| c.tau_slider_max, set: |c, v| c.tau_slider_max = v },
    OptionSpec { name: "u_p_max", unit: "rad/s^2", valid: POSITIVE, doc: "wheel acceleration limit in computed-torque mode (default 8)", fixed: true, drawable: false, get: |c| c.u_p_max, set: |c, v| c.u_p_max = v },
    OptionSpec { name: "v_ref", unit: "m/s", valid: Valid::Interval { lo: 0.0, hi: 0.05, closed_low: false }, doc: "reference weld speed (default 0.0075)", fixed: false, drawable: true, get: |c| c.v_ref, set: |c, v| c.v_ref = v },
    OptionSpec { name: "seam_lost_bound", unit: "m", valid: Valid::Interval { lo: 0.0, hi: 0.08, closed_low: false }, doc: "seam error beyond which the seam counts as lost (default 0.015; at most l_torch)", fixed: false, drawable: false, get: |c| c.seam_lost_bound, set: |c, v| c.seam_lost_bound = v },
    OptionSpec { name: "noise", unit: "-", valid: NON_NEGATIVE, doc: "scale of the typical sensor noise (0 off, 1 typical); noise.<channel> sets one std dev", fixed: false, drawable: true, get: |c| c.noise_scale, set: |c, v| { c.noise_scale = v; c.noise = SensorNoise::typical().scaled(v) } },
    OptionSpec { name: "mismatch", unit: "-", valid: Valid::Interval { lo: 0.0, hi: 0.5, closed_low: true }, doc: "relative spread of the plant's masses, inertias and frictions around nominal, drawn per episode", fixed: false, drawable: true, get: |c| c.mismatch, set: |c, v| c.mismatch = v },
    OptionSpec { name: "measurement_delay", unit: "control periods", valid: Valid::Whole { lo: 0.0, hi: 11.0 }, doc: "whole control periods between a measurement and the observation that shows it (0 off; measurement_delay_range draws uniformly between whole ends and rounds)", fixed: false, drawable: true, get: |c| c.measurement_delay as f64, set: |c, v| c.measurement_delay = v.round() as u32 },
    OptionSpec { name: "actuator_lag", unit: "s", valid: Valid::Interval { lo: 0.0, hi: 1.0, closed_low: true }, doc: "first-order time constant of the wheel and slider actuators on the commanded torques (0 off)", fixed: false, drawable: true, get: |c| c.actuator_lag, set: |c, v| c.actuator_lag = v },
    OptionSpec { name: "encoder_counts", unit: "counts/rev", valid: Valid::Interval { lo: 0.0, hi: 1.0e7, closed_low: true }, doc: "wheel-encoder counts per revolution; the wheel speeds become count differences over the control period (0 off: ideal encoders)", fixed: false, drawable: true, get: |c| c.encoder_counts, set: |c, v| c.encoder_counts = v },
    OptionSpec { name: "wheel_friction", unit: "N m s/rad", valid: Valid::Interval { lo: 0.0, hi: 1.0, closed_low: true }, doc: "viscous wheel-axle friction of the plant (a disturbance; default 0)", fixed: false, drawable: false, get: |c| c.wheel_friction, set: |c, v| c.wheel_friction = v },
    OptionSpec { name: "slider_friction", unit: "N s/m", valid: Valid::Interval { lo: 0.0, hi: 1.0e4, closed_low: true }, doc: "viscous slider-rack friction of the plant (a disturbance; default 0)", fixed: false, drawable: false, get: |c| c.slider_friction, set: |c, v| c.slider_friction = v },
    OptionSpec { name: "magnet_hold", unit: "N", valid: Valid::Interval { lo: 0.0, hi: 100.0, closed_low: true }, doc: "holding force of the paper's electric magnet on P0's forward motion while turning (0 off; the wheels' traction limit is 2 tau_wheel_max / r_w = 8 N)", fixed: false, drawable: false, get: |c| c.magnet_hold, set: |c, v| c.magnet_hold = v },
    OptionSpec { name: "init_spread", unit: "-", valid: Valid::Interval { lo: 0.0, hi: 3.0, closed_low: true }, doc: "scale of the wide initial-state spread", fixed: false, drawable: true, get: |c| c.init_spread, set: |c, v| c.init_spread = v },
    OptionSpec { name: "turn_offset", unit: "m", valid: Valid::Interval { lo: 0.0, hi: 1.0, closed_low: false }, doc: "turning offset x0 from both walls (corner tasks; feasible range from the body radius and the slider's reach, see docs/model.md)", fixed: false, drawable: true, get: |c| c.turn_offset, set: |c, v| c.turn_offset = v },
    OptionSpec { name: "start_rotation", unit: "rad", valid: Valid::Interval { lo: 0.0, hi: 1.5, closed_low: true }, doc: "CornerTurn: start this far into the turn, at rest at the turning point with the tip on the seam (0, the default: the paper's start); a training aid, drawn per episode with start_rotation_range", fixed: false, drawable: true, get: |c| c.start_rotation, set: |c, v| c.start_rotation = v },
    OptionSpec { name: "start_speed", unit: "-", valid: Valid::Interval { lo: 0.0, hi: 1.5, closed_low: true }, doc: "CornerTurn: start rolling forward with both wheels at start_speed x v_ref / r_w, as a cell hands the turn over at the weld speed (0, the default: at rest, the paper's start); the weld-speed band then holds from (1 - start_speed) x the start-up window (from the first step at 1 or more); drawn per episode with start_speed_range", fixed: false, drawable: true, get: |c| c.start_speed, set: |c, v| c.start_speed = v },
    OptionSpec { name: "turn_point_tolerance", unit: "m", valid: Valid::Interval { lo: 0.0, hi: 0.2, closed_low: true }, doc: "episode end when the true P0 leaves the turning point by more than this (0 off; v1 default 0.02)", fixed: false, drawable: false, get: |c| c.turn_point_tolerance, set: |c, v| c.turn_point_tolerance = v },
    OptionSpec { name: "cell_width", unit: "m", valid: Valid::Interval { lo: 0.5, hi: 1.5, closed_low: true }, doc: "LatticeCell: inside width, West to East wall (default 1; at least 2 x0 + 0.2 m)", fixed: false, drawable: true, get: |c| c.cell_width, set: |c, v| c.cell_width = v },
    OptionSpec { name: "cell_length", unit: "m", valid: Valid::Interval { lo: 0.5, hi: 1.5, closed_low: true }, doc: "LatticeCell: inside length, South to North wall (default 1; at least 2 x0 + 0.38 m)", fixed: false, drawable: true, get: |c| c.cell_length, set: |c, v| c.cell_length = v },
    OptionSpec { name: "residual", unit: "-", valid: Valid::Name(Residual::NAMES), doc: "analytic controller added to the policy's action: 'none', 'paper', 'tuned' or 'mpc' (the measured MPC at its default settings; computed-torque actions, CornerTurn tasks)", fixed: true, drawable: false, get: |c| c.residual.index() as f64, set: |c, v| c.residual = Residual::ALL[v as usize] },
    OptionSpec { name: "residual_scale", unit: "-", valid: Valid::Interval { lo: 0.0, hi: 2.0, closed_low: false }, doc: "action = clip(base + residual_scale * policy action) when residual is set (default 0.1)", fixed: true, drawable: false, get: |c| c.residual_scale, set: |c, v| c.residual_scale = v },
];
