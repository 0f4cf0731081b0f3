//! The paper's §4 claims, measured on our model. Where a claim holds we assert it; where it
//! does not (docs/model.md, claims table) we assert what our model gives instead, so the
//! table cannot drift from the code.

use latticeweld_core::control::{TurnDerivative, Variant};
use latticeweld_core::paper::{claims, simulate, Scenario};

fn claim(key: &str) -> (f64, f64) {
    let rows = claims().unwrap();
    let r = rows.iter().find(|r| r.key == key).unwrap();
    (r.ours_paper, r.ours_tuned)
}

#[test]
fn straight_reaches_the_line_within_about_5_s() {
    let (paper, tuned) = claim("straight_settle");
    assert!(paper <= 5.0 && tuned <= 5.0, "{paper} {tuned}");
}

#[test]
fn straight_holds_forward_and_weld_speed_at_7_5_mm_s() {
    let (p, t) = claim("straight_speed");
    assert!(p < 0.01 && t < 0.01);
    let (p, t) = claim("straight_weld_speed");
    assert!(
        p < 0.1 && t < 0.1,
        "weld speed error after 10 s: {p} {t} mm/s"
    );
}

#[test]
fn straight_weld_speed_is_not_yet_steady_at_5_s() {
    // The paper's "after about 5 s" is too early in our model: the slider's lightly damped
    // PID (ω_n = 0.58 rad/s, ζ = 0.12) still moves the tip along the seam.
    let (p, _) = claim("straight_weld_speed_5s");
    assert!(p > 0.5, "{p}");
}

#[test]
fn turning_rate_follows_the_reference_only_with_the_tuned_controller() {
    let (paper, tuned) = claim("turn_rate_after_10s");
    assert!(tuned < 0.01, "tuned relative error {tuned}");
    // Table 2's gains with the implicit derivative give a 10 s time constant: a lag.
    assert!(paper > 0.2, "paper relative error {paper}");
}

#[test]
fn turning_seam_error_of_0_002_mm_does_not_hold() {
    let (paper, tuned) = claim("turn_seam_error");
    assert!(paper > 5.0, "paper controller max seam error {paper} mm");
    assert!(tuned < 1.5, "tuned controller max seam error {tuned} mm");
}

#[test]
fn tuned_turn_takes_the_ideal_68_s() {
    let (paper, tuned) = claim("turn_duration");
    assert!((tuned - 68.0).abs() < 1.0, "{tuned}");
    assert!(paper > tuned, "{paper}");
}

#[test]
fn backward_difference_reading_of_eq_47_diverges() {
    let run = simulate(
        Scenario::Turning,
        Variant::Paper,
        TurnDerivative::BackwardDifference,
        2.0,
        0.01,
    )
    .unwrap();
    let blown = run
        .rows
        .iter()
        .any(|r| !r[4].is_finite() || r[4].abs() > 1.0);
    assert!(
        blown,
        "the literal sampled derivative with K_D = 100 should be unstable"
    );
}
