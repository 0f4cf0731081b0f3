//! The acceptable weld: the one table of welding tolerances and the rule that applies them,
//! and the seam error's lower bound at an apex (docs/model.md §8.4). The env's
//! `acceptable_weld` metric uses the default tolerances; a benchmark run may set its own
//! through [`acceptable`].

use crate::params::RobotParams;

use super::outcome::Outcome;

/// Welding tolerances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeldTolerance {
    /// Largest |seam error| after the start-up window, mm.
    pub seam_mm: f64,
    /// Largest |weld speed − v_ref| / v_ref after the start-up window.
    pub speed_band: f64,
}

/// ±1.5 mm of torch error, the practical tolerance reported for welding mobile robots, and
/// ±10% of the reference weld speed.
pub const DEFAULT_TOLERANCE: WeldTolerance = WeldTolerance {
    seam_mm: 1.5,
    speed_band: 0.10,
};

/// The seam is held to its tolerance from this long after the episode's start (where the arc
/// is struck: a start placed up to 1.9 mm off the seam is corrected within it), and the weld
/// speed to its band from this long after the start and after each corner handover (the
/// tip leaving a corner's turning zone for a straight run), s: the start from rest reaches
/// v_ref within it. A window also ends once the bead has advanced v_ref × this since it
/// began (`Accumulator::settled`): it excuses a start, never a fast weld.
pub const STARTUP_WINDOW_S: f64 = 5.0;

/// The apex is the seam within this arc length of a corner's vertex (`vertex_seam_max_mm`), m:
/// about 1.3 s of welding either side at 7.5 mm/s, where the corner's transient lies.
pub const VERTEX_RADIUS: f64 = 0.01;

/// (name, value, unit, meaning) of every tolerance, for Python and the docs.
pub const TOLERANCES: [(&str, f64, &str, &str); 3] = [
    (
        "seam_mm",
        DEFAULT_TOLERANCE.seam_mm,
        "mm",
        "largest |seam error| after the start-up window",
    ),
    (
        "speed_band",
        DEFAULT_TOLERANCE.speed_band,
        "-",
        "largest |weld speed - v_ref| / v_ref after the start-up window",
    ),
    (
        "startup_window_s",
        STARTUP_WINDOW_S,
        "s",
        "after the start the seam, after the start and after each corner handover the weld speed, is not held to its tolerance for this long, or until the bead has advanced v_ref x this, whichever is first",
    ),
];

impl WeldTolerance {
    /// Refuses a non-positive or non-finite tolerance, naming it.
    pub fn new(seam_mm: f64, speed_band: f64) -> crate::Result<Self> {
        if !(seam_mm.is_finite() && seam_mm > 0.0) {
            return Err(crate::Error::invalid("seam_mm", seam_mm, "(0, inf) mm"));
        }
        if !(speed_band.is_finite() && speed_band > 0.0) {
            return Err(crate::Error::invalid("speed_band", speed_band, "(0, inf)"));
        }
        Ok(Self {
            seam_mm,
            speed_band,
        })
    }
}

/// Whether an episode is an acceptable weld: completed, and after the start-up window its
/// peak seam error within the tolerance and its weld speed within the band.
pub fn acceptable(
    completed: bool,
    seam_max_settled_mm: f64,
    speed_max_err_settled_mm_s: f64,
    v_ref: f64,
    tol: &WeldTolerance,
) -> bool {
    completed
        && seam_max_settled_mm <= tol.seam_mm
        && speed_max_err_settled_mm_s <= tol.speed_band * v_ref * 1e3
}

/// The tolerance a settled welding sample breaks, if any (CornerTurn-v3's episode end, the
/// same rule as [`acceptable`] applied sample by sample): the seam error once
/// `seam_settled`, the scored weld-speed error once `speed_settled`, m and m/s.
pub fn tolerance_broken(
    seam_error: f64,
    speed_error: f64,
    (seam_settled, speed_settled): (bool, bool),
    v_ref: f64,
    tol: &WeldTolerance,
) -> Option<Outcome> {
    if seam_settled && seam_error.abs() * 1e3 > tol.seam_mm {
        return Some(Outcome::SeamOutOfTolerance);
    }
    if speed_settled && speed_error.abs() * 1e3 > tol.speed_band * v_ref * 1e3 {
        return Some(Outcome::SpeedOutOfBand);
    }
    None
}

/// The seam error's lower bound at a 90° apex welded at v: v² / (8 a_max), a_max = C_m τ_s,max
/// (eq 22; docs/model.md §8.4), m.
pub fn apex_bound(p: &RobotParams, tau_slider_max: f64, v: f64) -> f64 {
    let a_max = p.r_p / p.j_slider * tau_slider_max;
    v * v / (8.0 * a_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_needs_completion_the_seam_tolerance_and_the_speed_band() {
        let t = DEFAULT_TOLERANCE;
        assert!(acceptable(true, 1.5, 0.75, 0.0075, &t));
        assert!(!acceptable(false, 0.1, 0.1, 0.0075, &t));
        assert!(!acceptable(true, 1.51, 0.1, 0.0075, &t));
        assert!(!acceptable(true, 0.1, 0.76, 0.0075, &t));
        // The band scales with v_ref: 0.9 mm/s is inside ±10% of 10 mm/s.
        assert!(acceptable(true, 0.1, 0.9, 0.010, &t));
        assert!(WeldTolerance::new(0.0, 0.1).is_err() && WeldTolerance::new(1.0, -0.1).is_err());
    }

    #[test]
    fn the_apex_bound_at_the_nominal_speed_is_0_088_mm() {
        let b = apex_bound(&RobotParams::default(), 400.0, 0.0075);
        assert!((b * 1e3 - 0.087890625).abs() < 1e-12, "{b}");
    }
}
