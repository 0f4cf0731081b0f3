//! What the robot measures: the seam-tracking sensor (eq 23), the rear compensating
//! sensor, the front proximity sensor, wheel and slider encoders and the heading, each
//! with optional Gaussian noise from a seeded RNG.

use crate::rng::Xoshiro256PlusPlus;
use rand::Rng as _;

use crate::error::{Error, Result};
use crate::geometry::{ray_readings_at, Cell};
use crate::params::RobotParams;
use crate::plant::{idx, State};

/// Standard deviations of additive Gaussian sensor noise (all zero by default).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SensorNoise {
    /// Seam-tracking sensor x_s, m.
    pub x_s: f64,
    /// Rear compensating sensor, m.
    pub rear: f64,
    /// Front proximity sensor, m.
    pub prox: f64,
    /// Heading, rad.
    pub heading: f64,
    /// Each wheel-encoder speed, rad/s.
    pub wheel_speed: f64,
    /// Slider encoder position, m.
    pub slider_position: f64,
    /// Slider encoder speed, m/s.
    pub slider_speed: f64,
}

impl SensorNoise {
    pub const NAMES: [&'static str; 7] = [
        "x_s",
        "rear",
        "prox",
        "heading",
        "wheel_speed",
        "slider_position",
        "slider_speed",
    ];

    /// A typical set: 0.05 mm on the seam sensor, 0.5 mm on the distance sensors,
    /// 0.1 deg heading, 0.01 rad/s wheel speeds, 0.01 mm and 0.05 mm/s on the slider.
    pub fn typical() -> Self {
        Self {
            x_s: 5e-5,
            rear: 5e-4,
            prox: 5e-4,
            heading: 0.1f64.to_radians(),
            wheel_speed: 0.01,
            slider_position: 1e-5,
            slider_speed: 5e-5,
        }
    }

    /// Every std dev multiplied by `k`.
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            x_s: k * self.x_s,
            rear: k * self.rear,
            prox: k * self.prox,
            heading: k * self.heading,
            wheel_speed: k * self.wheel_speed,
            slider_position: k * self.slider_position,
            slider_speed: k * self.slider_speed,
        }
    }

    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        if !(value.is_finite() && value >= 0.0) {
            return Err(Error::invalid(
                &format!("noise.{name}"),
                value,
                "[0, inf), finite",
            ));
        }
        let slot = match name {
            "x_s" => &mut self.x_s,
            "rear" => &mut self.rear,
            "prox" => &mut self.prox,
            "heading" => &mut self.heading,
            "wheel_speed" => &mut self.wheel_speed,
            "slider_position" => &mut self.slider_position,
            "slider_speed" => &mut self.slider_speed,
            _ => return Err(Error::unknown(&format!("noise.{name}"), &Self::NAMES)),
        };
        *slot = value;
        Ok(())
    }

    /// The std devs in [`SensorNoise::NAMES`] order.
    pub fn words(&self) -> [f64; 7] {
        [
            self.x_s,
            self.rear,
            self.prox,
            self.heading,
            self.wheel_speed,
            self.slider_position,
            self.slider_speed,
        ]
    }

    pub fn is_zero(&self) -> bool {
        *self == Self::default()
    }
}

/// One standard normal draw (Box–Muller; one of the pair is discarded for simplicity).
pub fn standard_normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The raw sensor channels, in SI units, as the robot's electronics deliver them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorReadings {
    /// Seam-tracking sensor, saturated to [0, l_s] (eq 23). m.
    pub x_s: f64,
    /// Rear compensating sensor, saturated to [0, l_rear]. m.
    pub rear: f64,
    /// Front proximity sensor, saturated to [0, l_prox]. m.
    pub prox: f64,
    /// Heading φ (world frame, as a gyro/compass gives it). rad.
    pub heading: f64,
    pub dtheta_r: f64,
    pub dtheta_l: f64,
    pub theta_r: f64,
    pub theta_l: f64,
    pub x_ts: f64,
    pub dx_ts: f64,
}

/// Reads every sensor; draws noise only where its std is non-zero, in a fixed order.
pub fn read_sensors(
    p: &RobotParams,
    cell: &Cell,
    x: &State,
    noise: &SensorNoise,
    rng: &mut Xoshiro256PlusPlus,
) -> SensorReadings {
    read_sensors_at(p, cell, x, x[idx::PHI].sin_cos(), noise, rng)
}

/// [`read_sensors`] with (sin φ, cos φ) of `x` already known.
pub fn read_sensors_at(
    p: &RobotParams,
    cell: &Cell,
    x: &State,
    sin_cos: (f64, f64),
    noise: &SensorNoise,
    rng: &mut Xoshiro256PlusPlus,
) -> SensorReadings {
    let rays = ray_readings_at(p, cell, x, sin_cos);
    let mut draw = |std: f64| {
        if std > 0.0 {
            std * standard_normal(rng)
        } else {
            0.0
        }
    };
    SensorReadings {
        x_s: (rays.x_s_raw + draw(noise.x_s)).clamp(0.0, p.l_s),
        rear: (rays.rear_raw + draw(noise.rear)).clamp(0.0, p.l_rear),
        prox: (rays.prox_raw + draw(noise.prox)).clamp(0.0, p.l_prox),
        heading: x[idx::PHI] + draw(noise.heading),
        dtheta_r: x[idx::DTH_R] + draw(noise.wheel_speed),
        dtheta_l: x[idx::DTH_L] + draw(noise.wheel_speed),
        theta_r: x[idx::TH_R],
        theta_l: x[idx::TH_L],
        x_ts: x[idx::X_TS] + draw(noise.slider_position),
        dx_ts: x[idx::DX_TS] + draw(noise.slider_speed),
    }
}

/// The controller's (and the policy's) view: readings expressed relative to the task's
/// first seam, plus the measured weld speed and the reference. SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measured {
    pub x_s: f64,
    pub rear: f64,
    pub prox: f64,
    /// Heading relative to the task's first seam direction, wrapped to (−π, π]. rad.
    pub heading: f64,
    pub dtheta_r: f64,
    pub dtheta_l: f64,
    pub x_ts: f64,
    pub dx_ts: f64,
    /// Weld speed estimated from the measured signals (eq 20, generalised). m/s.
    pub weld_speed: f64,
    /// Reference weld speed. m/s.
    pub v_ref: f64,
}

/// Index of the seam whose welding direction is nearest the heading, counting clockwise
/// quarter turns from the first seam: k = round(−ψ / (π/2)), clamped to ≥ 0.
pub fn seam_index(heading_rel: f64) -> u32 {
    (-heading_rel / std::f64::consts::FRAC_PI_2)
        .round()
        .max(0.0) as u32
}

/// Heading relative to seam k: ψ_k = ψ + k π/2.
pub fn heading_to_seam(heading_rel: f64, k: u32) -> f64 {
    heading_rel + k as f64 * std::f64::consts::FRAC_PI_2
}

/// Weld speed from measured signals: v_weld = (v − (x_ts + l_torch) φ̇) cos ψ_k − ẋ_ts sin ψ_k,
/// which is eq (20) on the first seam (ψ_0 = φ − π/2).
pub fn measured_weld_speed(p: &RobotParams, heading_rel: f64, r: &SensorReadings) -> f64 {
    weld_speed_of(p, heading_rel, [r.dtheta_r, r.dtheta_l], r.x_ts, r.dx_ts)
}

/// [`measured_weld_speed`] from the signals it uses: the heading relative to the first seam,
/// the wheel speeds [θ̇_r, θ̇_l], the slider position and speed.
pub fn weld_speed_of(
    p: &RobotParams,
    heading_rel: f64,
    wheel_speeds: [f64; 2],
    x_ts: f64,
    dx_ts: f64,
) -> f64 {
    let [dtheta_r, dtheta_l] = wheel_speeds;
    let c = p.r_w / (2.0 * p.b);
    let v = 0.5 * p.r_w * (dtheta_r + dtheta_l);
    let phi_dot = c * (dtheta_r - dtheta_l);
    let psi = heading_to_seam(heading_rel, seam_index(heading_rel));
    (v - (x_ts + p.l_torch) * phi_dot) * psi.cos() - dx_ts * psi.sin()
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - tau * ((a + std::f64::consts::PI) / tau).floor();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

/// Builds the controller's view from raw readings; `first_seam_heading` is the world
/// heading of the task's first seam (π/2 for a West wall).
pub fn measure(
    p: &RobotParams,
    r: &SensorReadings,
    first_seam_heading: f64,
    v_ref: f64,
) -> Measured {
    let heading = wrap_angle(r.heading - first_seam_heading);
    Measured {
        x_s: r.x_s,
        rear: r.rear,
        prox: r.prox,
        heading,
        dtheta_r: r.dtheta_r,
        dtheta_l: r.dtheta_l,
        x_ts: r.x_ts,
        dx_ts: r.dx_ts,
        weld_speed: measured_weld_speed(p, heading, r),
        v_ref,
    }
}
