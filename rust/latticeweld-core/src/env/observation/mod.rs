//! The observation: one table of channels (name, meaning, unit, scale, bounds). The
//! observation is measurement / scale, clipped into the bounds. v0 envs observe the first
//! [`BASE_OBS_DIM`] channels; v1 adds the robot's odometric estimate of P0's displacement
//! and the elapsed time.

use std::f64::consts::FRAC_PI_2;

use super::config::EnvConfig;
use crate::sensors::Measured;
use crate::supervisor::{Odometry, Supervisor};

pub use super::dims::{
    ACT_DIM, BASE_OBS_DIM, CELL_OBS_DIM, JOB_OBS_DIM, MAX_OBS_DIM, ODOMETRY_OBS_DIM,
};

pub type Obs = [f32; MAX_OBS_DIM];

/// Each channel's index by name, in `CHANNELS` order (a test checks every name), so that no
/// code names a channel by a literal index.
pub mod ch {
    pub const X_S: usize = 0;
    pub const REAR: usize = 1;
    pub const PROX: usize = 2;
    pub const HEADING: usize = 3;
    pub const DTHETA_R: usize = 4;
    pub const DTHETA_L: usize = 5;
    pub const X_TS: usize = 6;
    pub const DX_TS: usize = 7;
    /// Scaled by the episode's v_ref, which `V_REF` shows.
    pub const V_WELD: usize = 8;
    pub const V_REF: usize = 9;
    pub const ODO_FORWARD: usize = 10;
    pub const ODO_LATERAL: usize = 11;
    pub const ELAPSED: usize = 12;
    pub const CORNER_COUNT: usize = 13;
    pub const TURNING: usize = 14;
    /// The job's turning offset (CornerTurn-v3).
    pub const TURN_OFFSET: usize = 15;
}

/// What a channel's value is read from: the measurement, the robot's odometry and
/// supervisor state, and the job's settings.
pub struct Sources<'a> {
    pub config: &'a EnvConfig,
    pub measured: &'a Measured,
    /// The heading the channel shows: relative to the current seam in a cell.
    pub heading: f64,
    pub odometry: &'a Odometry,
    pub supervisor: &'a Supervisor,
}

/// One observation channel.
#[derive(Clone, Copy, Debug)]
pub struct Channel {
    pub name: &'static str,
    pub meaning: &'static str,
    pub unit: &'static str,
    /// How the scale is set, for the docs.
    pub scale_doc: &'static str,
    pub scale: fn(&EnvConfig) -> f64,
    pub low: f32,
    pub high: f32,
    /// The channel's value in SI units, before scaling.
    pub value: fn(&Sources<'_>) -> f64,
}

/// Every channel, in observation order.
pub const CHANNELS: [Channel; MAX_OBS_DIM] = [
    Channel {
        name: "x_s",
        meaning: "seam-tracking sensor distance (eq 23)",
        unit: "m",
        scale_doc: "l_s = 0.1 m",
        scale: |c| c.nominal.l_s,
        low: 0.0,
        high: 1.0,
        value: |s| s.measured.x_s,
    },
    Channel {
        name: "rear",
        meaning: "rear compensating sensor distance",
        unit: "m",
        scale_doc: "l_rear = 0.4 m",
        scale: |c| c.nominal.l_rear,
        low: 0.0,
        high: 1.0,
        value: |s| s.measured.rear,
    },
    Channel {
        name: "prox",
        meaning: "front proximity sensor distance",
        unit: "m",
        scale_doc: "l_prox = 0.5 m",
        scale: |c| c.nominal.l_prox,
        low: 0.0,
        high: 1.0,
        value: |s| s.measured.prox,
    },
    Channel {
        name: "heading",
        meaning: "heading relative to the first seam (LatticeCell: to the current seam, by the robot's corner counter)",
        unit: "rad",
        scale_doc: "pi/2",
        scale: |_| FRAC_PI_2,
        low: -2.0,
        high: 2.0,
        value: |s| s.heading,
    },
    Channel {
        name: "dtheta_r",
        meaning: "right wheel speed (encoder)",
        unit: "rad/s",
        scale_doc: "1 rad/s",
        scale: |_| 1.0,
        low: -20.0,
        high: 20.0,
        value: |s| s.measured.dtheta_r,
    },
    Channel {
        name: "dtheta_l",
        meaning: "left wheel speed (encoder)",
        unit: "rad/s",
        scale_doc: "1 rad/s",
        scale: |_| 1.0,
        low: -20.0,
        high: 20.0,
        value: |s| s.measured.dtheta_l,
    },
    Channel {
        name: "x_ts",
        meaning: "slider position (encoder)",
        unit: "m",
        scale_doc: "l_ts = 0.3 m",
        scale: |c| c.nominal.l_ts,
        low: -0.5,
        high: 1.5,
        value: |s| s.measured.x_ts,
    },
    Channel {
        name: "dx_ts",
        meaning: "slider speed (encoder)",
        unit: "m/s",
        scale_doc: "0.01 m/s",
        scale: |_| 0.01,
        low: -20.0,
        high: 20.0,
        value: |s| s.measured.dx_ts,
    },
    Channel {
        name: "v_weld",
        meaning: "weld speed from measured signals (eq 20)",
        unit: "m/s",
        scale_doc: "v_ref (the episode's, as channel 9 shows it)",
        scale: |c| c.v_ref,
        low: -20.0,
        high: 20.0,
        value: |s| s.measured.weld_speed,
    },
    Channel {
        name: "v_ref",
        meaning: "reference weld speed",
        unit: "m/s",
        scale_doc: "0.01 m/s",
        scale: |_| 0.01,
        low: 0.0,
        high: 5.0,
        value: |s| s.measured.v_ref,
    },
    Channel {
        name: "odo_forward",
        meaning: "odometric P0 displacement from the start, along the first seam (LatticeCell: since the robot's last proximity trigger, along the seam it turns from)",
        unit: "m",
        scale_doc: "0.01 m",
        scale: |_| 0.01,
        low: -20.0,
        high: 20.0,
        value: |s| s.odometry.forward,
    },
    Channel {
        name: "odo_lateral",
        meaning: "odometric P0 displacement from the start, towards the first wall (LatticeCell: since the last trigger, towards that seam's wall)",
        unit: "m",
        scale_doc: "0.01 m",
        scale: |_| 0.01,
        low: -20.0,
        high: 20.0,
        value: |s| s.odometry.lateral,
    },
    Channel {
        name: "elapsed",
        meaning: "time since reset (the robot's clock; LatticeCell: since the last proximity trigger)",
        unit: "s",
        scale_doc: "60 s",
        scale: |_| 60.0,
        low: 0.0,
        high: 10.0,
        value: |s| s.odometry.elapsed,
    },
    Channel {
        name: "corner_count",
        meaning: "corners the robot has turned, by its own supervisor (proximity trigger, then heading)",
        unit: "-",
        scale_doc: "1",
        scale: |_| 1.0,
        low: 0.0,
        high: 8.0,
        value: |s| s.supervisor.corners as f64,
    },
    Channel {
        name: "turning",
        meaning: "1 while the robot's supervisor is in its turning phase, else 0",
        unit: "-",
        scale_doc: "1",
        scale: |_| 1.0,
        low: 0.0,
        high: 1.0,
        value: |s| s.supervisor.turning as u8 as f64,
    },
    Channel {
        name: "turn_offset",
        meaning: "the job's turning offset x0 (a job setting, as v_ref is)",
        unit: "m",
        scale_doc: "0.1 m",
        scale: |_| 0.1,
        low: 0.0,
        high: 10.0,
        value: |s| s.config.turn_offset,
    },
];

/// Scales and clips measurements (and odometry and the supervisor state, where observed)
/// into the observation box.
pub fn observation(c: &EnvConfig, m: &Measured, odo: &Odometry, supervisor: &Supervisor) -> Obs {
    let heading = if c.task.kind.is_cell() {
        supervisor.seam_heading(m.heading)
    } else {
        m.heading
    };
    let sources = Sources {
        config: c,
        measured: m,
        heading,
        odometry: odo,
        supervisor,
    };
    let mut obs = [0f32; MAX_OBS_DIM];
    for i in 0..c.obs_dim() {
        let ch = &CHANNELS[i];
        let v = ((ch.value)(&sources) / (ch.scale)(c)) as f32;
        obs[i] = if v.is_finite() {
            v.clamp(ch.low, ch.high)
        } else {
            0.0
        };
    }
    obs
}

/// The sensor channels of an observation back in SI units (up to clipping and f32
/// rounding): what an analytic controller reads. The heading is relative to the first seam
/// (LatticeCell's current-seam heading plus its corner count), unwrapped.
pub fn measured_from_obs(c: &EnvConfig, obs: &[f32]) -> Measured {
    let v = |i: usize| obs[i] as f64 * (CHANNELS[i].scale)(c);
    let v_ref_scale = weld_speed_scale(c, obs);
    let heading = if c.task.kind.is_cell() {
        v(ch::HEADING) - v(ch::CORNER_COUNT) * FRAC_PI_2
    } else {
        v(ch::HEADING)
    };
    Measured {
        x_s: v(ch::X_S),
        rear: v(ch::REAR),
        prox: v(ch::PROX),
        heading,
        dtheta_r: v(ch::DTHETA_R),
        dtheta_l: v(ch::DTHETA_L),
        x_ts: v(ch::X_TS),
        dx_ts: v(ch::DX_TS),
        weld_speed: obs[ch::V_WELD] as f64 * v_ref_scale,
        v_ref: v(ch::V_REF),
    }
}

/// The weld-speed channel's scale: the episode's v_ref, which its own channel shows (the
/// configured v_ref when that channel encodes exactly it, for bit-exact decoding).
fn weld_speed_scale(c: &EnvConfig, obs: &[f32]) -> f64 {
    if obs[ch::V_REF] == (c.v_ref / (CHANNELS[ch::V_REF].scale)(c)) as f32 {
        c.v_ref
    } else {
        obs[ch::V_REF] as f64 * (CHANNELS[ch::V_REF].scale)(c)
    }
}

/// The weld-speed channel (eq 20 on the nominal parameters) recomputed from an observation's
/// own heading, wheel-speed and slider channels: after a policy replaces its wheel speeds by
/// filtered ones, the weld speed it reads follows them.
pub fn weld_speed_channel(c: &EnvConfig, obs: &[f32]) -> f32 {
    let m = measured_from_obs(c, obs);
    let speed = crate::sensors::weld_speed_of(
        &c.nominal,
        m.heading,
        [m.dtheta_r, m.dtheta_l],
        m.x_ts,
        m.dx_ts,
    );
    (speed / weld_speed_scale(c, obs)) as f32
}

/// Observation bounds of an env.
pub fn obs_bounds(c: &EnvConfig) -> (Vec<f32>, Vec<f32>) {
    let ch = &CHANNELS[..c.obs_dim()];
    (
        ch.iter().map(|c| c.low).collect(),
        ch.iter().map(|c| c.high).collect(),
    )
}

#[cfg(test)]
mod tests;
