//! Why an episode ended: one table of codes, names and meanings, shared by the single and
//! the batched env (the code is what crosses the binding; Python reads the names from here).

use crate::error::{Error, Result};

/// Why an episode ended. The code (`as u8`) is stable across versions: new reasons are
/// appended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Outcome {
    #[default]
    Running = 0,
    Success = 1,
    SeamLost = 2,
    SensorSaturated = 3,
    SliderLimit = 4,
    WallContact = 5,
    LeftCell = 6,
    NumericalBlowup = 7,
    TimeLimit = 8,
    LeftTurningPoint = 9,
    SeamOutOfTolerance = 10,
    SpeedOutOfBand = 11,
}

/// (outcome, name, meaning), indexed by code.
pub const OUTCOMES: [(Outcome, &str, &str); 12] = [
    (Outcome::Running, "running", "the episode has not ended"),
    (Outcome::Success, "success", "the tip reached the end of the seam section"),
    (Outcome::SeamLost, "seam_lost", "seam error beyond seam_lost_bound while welding"),
    (Outcome::SensorSaturated, "sensor_saturated", "the seam sensor reads its range l_s"),
    (Outcome::SliderLimit, "slider_limit", "x_ts outside [0, l_ts]"),
    (
        Outcome::WallContact,
        "wall_contact",
        "slider head at a wall, or the body circle r_body touches one",
    ),
    (Outcome::LeftCell, "left_cell", "P0 outside the cell"),
    (
        Outcome::NumericalBlowup,
        "numerical_blowup",
        "a state component became non-finite or exceeded 1e6; the observation is the last finite one",
    ),
    (Outcome::TimeLimit, "time_limit", "max_episode_steps reached (truncation)"),
    (
        Outcome::LeftTurningPoint,
        "left_turning_point",
        "the true P0 moved more than turn_point_tolerance from the turning point",
    ),
    (
        Outcome::SeamOutOfTolerance,
        "seam_out_of_tolerance",
        "CornerTurn-v3: |seam error| beyond the welding tolerance (1.5 mm) after the start-up window",
    ),
    (
        Outcome::SpeedOutOfBand,
        "speed_out_of_band",
        "CornerTurn-v3: weld speed outside v_ref ± 10% after the start-up window (away from the vertex)",
    ),
];

impl Outcome {
    pub fn from_code(code: u8) -> Result<Self> {
        OUTCOMES.get(code as usize).map(|o| o.0).ok_or_else(|| {
            Error::invalid(
                "outcome code",
                code,
                &format!("[0, {}]", OUTCOMES.len() - 1),
            )
        })
    }

    pub fn code(self) -> u8 {
        self as u8
    }

    pub fn name(self) -> &'static str {
        OUTCOMES[self as usize].1
    }

    /// A failure: terminated, not by success.
    pub fn is_failure(self) -> bool {
        !matches!(
            self,
            Outcome::Running | Outcome::Success | Outcome::TimeLimit
        )
    }
}

/// What the failure checks read after a physics substep (all true-state quantities).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checks {
    /// Distance from P0 to the nearest wall, m (≤ 0: outside the cell).
    pub wall_gap: f64,
    pub r_body: f64,
    /// Seam sensor's raw reading, m (≤ 0: slider head at or past a wall).
    pub x_s_raw: f64,
    pub l_s: f64,
    pub x_ts: f64,
    pub l_ts: f64,
    pub welding: bool,
    pub seam_error: f64,
    pub seam_lost_bound: f64,
    /// Distance of P0 from the turning point and the tolerance (`None`: not checked).
    pub turn_point: Option<(f64, f64)>,
}

/// The failure, if any, in a fixed order of precedence (pure function).
pub fn check_failure(c: &Checks) -> Outcome {
    if c.wall_gap <= 0.0 {
        return Outcome::LeftCell;
    }
    if c.wall_gap < c.r_body || c.x_s_raw <= 0.0 {
        return Outcome::WallContact;
    }
    if c.x_ts < 0.0 || c.x_ts > c.l_ts {
        return Outcome::SliderLimit;
    }
    if c.x_s_raw >= c.l_s {
        return Outcome::SensorSaturated;
    }
    if c.welding && c.seam_error.abs() > c.seam_lost_bound {
        return Outcome::SeamLost;
    }
    if let Some((d, tol)) = c.turn_point {
        if d > tol {
            return Outcome::LeftTurningPoint;
        }
    }
    Outcome::Running
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal() -> Checks {
        Checks {
            wall_gap: 0.25,
            r_body: 0.15,
            x_s_raw: 0.08,
            l_s: 0.1,
            x_ts: 0.17,
            l_ts: 0.3,
            welding: true,
            seam_error: 0.0,
            seam_lost_bound: 0.015,
            turn_point: Some((0.0, 0.02)),
        }
    }

    #[test]
    fn codes_and_names_agree_with_the_table() {
        for (i, (o, name, _)) in OUTCOMES.iter().enumerate() {
            assert_eq!(o.code() as usize, i);
            assert_eq!(o.name(), *name);
            assert_eq!(Outcome::from_code(i as u8).unwrap(), *o);
        }
        assert!(Outcome::from_code(OUTCOMES.len() as u8).is_err());
    }

    #[test]
    fn each_bound_triggers_its_own_outcome() {
        assert_eq!(check_failure(&nominal()), Outcome::Running);
        let cases: [(Checks, Outcome); 7] = [
            (
                Checks {
                    wall_gap: -0.01,
                    ..nominal()
                },
                Outcome::LeftCell,
            ),
            (
                Checks {
                    wall_gap: 0.1,
                    ..nominal()
                },
                Outcome::WallContact,
            ),
            (
                Checks {
                    x_s_raw: 0.0,
                    ..nominal()
                },
                Outcome::WallContact,
            ),
            (
                Checks {
                    x_ts: 0.31,
                    ..nominal()
                },
                Outcome::SliderLimit,
            ),
            (
                Checks {
                    x_s_raw: 0.1,
                    ..nominal()
                },
                Outcome::SensorSaturated,
            ),
            (
                Checks {
                    seam_error: -0.016,
                    ..nominal()
                },
                Outcome::SeamLost,
            ),
            (
                Checks {
                    turn_point: Some((0.021, 0.02)),
                    ..nominal()
                },
                Outcome::LeftTurningPoint,
            ),
        ];
        for (c, want) in cases {
            assert_eq!(check_failure(&c), want, "{c:?}");
        }
        // Seam error counts only while welding; no tolerance means no turning-point check.
        let c = Checks {
            seam_error: 0.02,
            welding: false,
            turn_point: None,
            ..nominal()
        };
        assert_eq!(check_failure(&c), Outcome::Running);
    }
}
