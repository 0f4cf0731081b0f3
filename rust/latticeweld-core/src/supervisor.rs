//! What the robot computes on board from its measurements ([`Measured`]) alone: the Fig. 4
//! supervisor that switches between straight welding and turning, and odometry. The analytic
//! controllers and the env's observation (LatticeCell's channels 13–14 and the seam frames of
//! channels 3, 8, 10–11) run this one supervisor.

use std::f64::consts::FRAC_PI_2;

use serde::{Deserialize, Serialize};

use crate::sensors::{heading_to_seam, wrap_angle, Measured};

/// The Fig. 4 supervisor: the proximity sensor's trigger (prox ≤ x0 − a, P0 at the turning
/// point) starts a turn; the heading coming round to the next seam ends it and counts the
/// corner.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Supervisor {
    /// Corners turned: the seam being welded is seam `corners` (the first is 0).
    pub corners: u32,
    pub turning: bool,
    /// The seam the last turn started from (the odometry's frame in a cell).
    pub frame: u32,
}

/// What one supervisor update did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Transition {
    Stay,
    TurnStarted,
    TurnEnded,
}

impl Supervisor {
    /// A supervisor on the first seam, turning already where a task starts in the turn.
    pub fn new(turning: bool) -> Self {
        Self {
            turning,
            ..Self::default()
        }
    }

    /// Advances on one measurement: `heading_first` is the measured heading relative to the
    /// first seam, `trigger` the proximity reading that marks the turning point (x0 − a).
    pub fn update(&mut self, prox: f64, heading_first: f64, trigger: f64) -> Transition {
        if !self.turning && prox <= trigger {
            self.turning = true;
            self.frame = self.corners;
            return Transition::TurnStarted;
        }
        // Wrapped: the env's heading is wrapped, the controllers' is not (it is rebuilt from
        // the observation's corner count); both reach −π/2 from above.
        if self.turning && self.seam_heading(heading_first) + FRAC_PI_2 <= 0.0 {
            self.turning = false;
            self.corners += 1;
            return Transition::TurnEnded;
        }
        Transition::Stay
    }

    /// The heading relative to the seam being welded, wrapped to (−π, π].
    pub fn seam_heading(&self, heading_first: f64) -> f64 {
        wrap_angle(heading_to_seam(heading_first, self.corners))
    }

    /// The heading relative to the seam the last turn started from, wrapped to (−π, π].
    pub fn frame_heading(&self, heading_first: f64) -> f64 {
        wrap_angle(heading_to_seam(heading_first, self.frame))
    }
}

/// Odometric estimate of P0's displacement since reset, in the first seam's frame, m.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    pub forward: f64,
    pub lateral: f64,
    pub elapsed: f64,
}

impl Odometry {
    /// Dead reckoning over one control period from the measured (noisy) wheel speeds and
    /// heading: P0 moves at v = r (θ̇_r + θ̇_l)/2 along the heading ψ relative to the seam,
    /// forward is along the seam, lateral towards the wall (the slider's side).
    pub fn advance(&mut self, r_w: f64, m: &Measured, dt: f64) {
        let v = 0.5 * r_w * (m.dtheta_r + m.dtheta_l);
        let (s, c) = m.heading.sin_cos();
        self.forward += v * c * dt;
        self.lateral += v * s * dt;
        self.elapsed += dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_turn_starts_at_the_trigger_and_ends_on_the_next_seam() {
        let mut s = Supervisor::new(false);
        assert_eq!(s.update(0.3, 0.0, 0.2), Transition::Stay);
        assert_eq!(s.update(0.2, 0.0, 0.2), Transition::TurnStarted);
        assert!(s.turning && s.frame == 0);
        // Turning clockwise: the heading relative to the first seam falls to −π/2.
        assert_eq!(s.update(0.1, -1.0, 0.2), Transition::Stay);
        assert_eq!(s.update(0.1, -FRAC_PI_2, 0.2), Transition::TurnEnded);
        assert_eq!((s.corners, s.turning), (1, false));
        // On the second seam the heading is measured from it.
        assert!(s.seam_heading(-FRAC_PI_2).abs() < 1e-15);
        assert_eq!(s.frame_heading(-FRAC_PI_2), -FRAC_PI_2);
        let back: Supervisor = crate::codec::decode("s", &crate::codec::encode(&s)).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn one_update_makes_at_most_one_transition() {
        // Triggered and already at the next seam's heading: the turn starts, and ends only
        // on the next measurement.
        let mut s = Supervisor::new(false);
        assert_eq!(s.update(0.0, -FRAC_PI_2, 0.2), Transition::TurnStarted);
        assert_eq!(s.update(0.0, -FRAC_PI_2, 0.2), Transition::TurnEnded);
    }
}
