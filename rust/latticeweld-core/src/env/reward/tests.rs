use super::*;

const K: RewardScales = RewardScales {
    v_ref: 0.0075,
    control_dt: 0.1,
    seam_lost_bound: 0.015,
};

fn step(progress_delta: f64, seam_error: f64) -> StepSummary {
    StepSummary {
        front_delta: progress_delta.max(0.0),
        substeps: 10,
        front_rate_err_sum: 10.0
            * speed_penalty_v1(progress_delta.max(0.0) / K.control_dt, K.v_ref),
        progress_delta,
        weld_samples: 10,
        seam_sq_sum: 10.0 * seam_error * seam_error,
        speed_sq_sum: 0.0,
        seam_log_sum: 10.0 * seam_penalty_v1(seam_error, K.seam_lost_bound),
        effort: 0.0,
        outcome: Outcome::Running,
        steps: 10,
        max_episode_steps: 1200,
    }
}

#[test]
fn standing_still_never_beats_welding_at_any_positive_speed_anywhere() {
    // Any seam error, any positive speed up to 100 × v_ref: the per-step reward of
    // moving beats that of standing still with the same seam error (and so does any
    // sum over steps). Position on the seam does not enter the v1 reward at all.
    for e_mm in [0.0, 0.5, 2.0, 7.0, 14.9] {
        let still = reward(RewardVersion::V1, &K, &step(0.0, e_mm * 1e-3));
        for v_over_ref in [1e-6, 1e-3, 0.1, 0.5, 1.0, 1.5, 2.0, 10.0, 100.0] {
            let ds = v_over_ref * K.v_ref * K.control_dt;
            let moving = reward(RewardVersion::V1, &K, &step(ds, e_mm * 1e-3));
            assert!(
                moving > still,
                "e = {e_mm} mm, v = {v_over_ref} v_ref: {moving} <= {still}"
            );
        }
        // Going back scores no better than standing still.
        let back = reward(RewardVersion::V1, &K, &step(-0.001, e_mm * 1e-3));
        assert!(back <= still);
    }
}

#[test]
fn ending_early_never_beats_continuing() {
    // Failing at step k scores at most the best step reward minus the failure cost;
    // continuing scores at least the worst step reward on every step left, this one
    // included. The first must be below the second for every k.
    let best_step = W_PROGRESS;
    let worst_step = -max_step_loss_v1();
    for k in [1u32, 2, 100, 1199, 1200] {
        let mut s = step(0.00075, 0.0);
        s.steps = k;
        s.outcome = Outcome::SeamLost;
        let fail = reward(RewardVersion::V1, &K, &s);
        assert!(
            fail <= best_step - FAILURE_PENALTY - max_step_loss_v1() * (1200 - k) as f64 + 1e-9
        );
        let continue_worst = worst_step * (1200 - k + 1) as f64;
        assert!(
            fail < continue_worst,
            "k = {k}: fail {fail} >= continue {continue_worst}"
        );
        // The worst step really is the worst: a step at the bound, standing still.
        let w = reward(RewardVersion::V1, &K, &step(0.0, K.seam_lost_bound));
        assert!((w - worst_step).abs() < 1e-12);
    }
}

#[test]
fn going_back_and_welding_the_same_seam_again_earns_nothing() {
    // Behind the front, the front does not move: same score as standing still.
    let mut rewelding = step(0.0, 0.0);
    rewelding.progress_delta = K.v_ref * K.control_dt; // moving forward at v_ref, behind the front
    let still = step(0.0, 0.0);
    assert_eq!(
        reward(RewardVersion::V1, &K, &rewelding),
        reward(RewardVersion::V1, &K, &still)
    );
}

#[test]
fn a_weld_cycle_that_goes_back_and_forth_scores_below_steady_welding() {
    // Forward 10 steps at 2 v_ref, back 10 steps: the front advances 10 steps' worth of
    // 2 v_ref in 20 steps, and the 10 steps behind the front pay the standstill penalty.
    let dt_ref = K.v_ref * K.control_dt;
    let cycle: f64 = (0..10)
        .map(|_| reward(RewardVersion::V1, &K, &step(2.0 * dt_ref, 0.0)))
        .sum::<f64>()
        + (0..10)
            .map(|_| reward(RewardVersion::V1, &K, &step(0.0, 0.0)))
            .sum::<f64>();
    let steady: f64 = (0..20)
        .map(|_| reward(RewardVersion::V1, &K, &step(dt_ref, 0.0)))
        .sum();
    assert!(cycle < steady - 10.0, "{cycle} vs {steady}");
}

#[test]
fn seam_penalty_has_a_gradient_up_to_the_seam_lost_bound() {
    let mut prev = f64::NEG_INFINITY;
    for i in 0..=150 {
        let e = i as f64 * 1e-4; // 0 .. 15 mm in 0.1 mm steps
        let r = -reward(RewardVersion::V1, &K, &step(0.00075, e));
        assert!(r > prev, "no gradient at {e} m");
        prev = r;
    }
    // v0 was flat beyond 2 mm: the fault this fixes.
    let a = reward(RewardVersion::V0, &K, &step(0.00075, 0.003));
    let b = reward(RewardVersion::V0, &K, &step(0.00075, 0.010));
    assert_eq!(a, b);
}

#[test]
fn finishing_at_the_reference_speed_is_the_best_return_and_slow_welding_is_worse() {
    // 510 mm of seam, 1200 steps: at v_ref the weld takes 680 steps and the success term
    // pays for the other 520.
    let limit = 1200u32;
    let total = |v_over_ref: f64| {
        let ds = v_over_ref * K.v_ref * K.control_dt;
        let (mut s_done, mut ret) = (0.0, 0.0);
        for k in 1..=limit {
            s_done += ds;
            let mut st = step(ds, 0.0);
            st.steps = k;
            st.max_episode_steps = limit;
            st.outcome = if s_done >= 0.51 - 1e-12 {
                Outcome::Success
            } else {
                Outcome::Running
            };
            ret += reward(RewardVersion::V1, &K, &st);
            if st.outcome == Outcome::Success {
                break;
            }
        }
        ret
    };
    // At v_ref: 680 steps at 1 per step, then 0.5 for each of the 520 left.
    let at_ref = total(1.0);
    assert!(
        (at_ref - (680.0 + SUCCESS_PER_STEP_LEFT * 520.0)).abs() < 1e-6,
        "{at_ref}"
    );
    for v in [0.3, 0.55, 0.6, 0.8, 0.95, 1.05, 1.2, 1.4, 2.0] {
        assert!(total(v) < at_ref, "v = {v} v_ref: {} >= {at_ref}", total(v));
    }
}

#[test]
fn v1_counts_every_step_left_and_v0_keeps_its_off_by_one() {
    let mut s = step(0.0, 0.0);
    s.outcome = Outcome::SliderLimit;
    s.steps = 1199;
    s.max_episode_steps = 1200;
    let loss = max_step_loss_v1();
    let r1 = reward(RewardVersion::V1, &K, &s);
    assert!((r1 - (-W_SPEED - FAILURE_PENALTY - loss)).abs() < 1e-9);
    let r0 = reward(RewardVersion::V0, &K, &s);
    assert!((r0 - (-FAILURE_PENALTY)).abs() < 1e-9);
    // Truncation is not a failure.
    s.outcome = Outcome::TimeLimit;
    assert!((reward(RewardVersion::V1, &K, &s) + W_SPEED).abs() < 1e-12);
}

/// Discounted return of welding 510 mm at a constant `v_over_ref` × v_ref with a constant
/// seam error, 1200 steps allowed.
fn discounted(version: RewardVersion, v_over_ref: f64, seam_error: f64, gamma: f64) -> f64 {
    let ds = v_over_ref * K.v_ref * K.control_dt;
    let (mut s_done, mut ret, mut w) = (0.0, 0.0, 1.0);
    for k in 1..=1200u32 {
        s_done += ds;
        let mut st = step(ds, seam_error);
        st.steps = k;
        st.outcome = if s_done >= 0.51 - 1e-12 {
            Outcome::Success
        } else {
            Outcome::Running
        };
        ret += w * reward(version, &K, &st);
        w *= gamma;
        if st.outcome == Outcome::Success {
            break;
        }
    }
    ret
}

#[test]
fn v2_welding_at_the_reference_speed_is_best_for_any_seam_error_and_discount() {
    for e_mm in [0.0, 1.0, 3.0, 6.0, 14.0] {
        for gamma in [1.0, 0.999, 0.995] {
            let at_ref = discounted(RewardVersion::V2, 1.0, e_mm * 1e-3, gamma);
            for v in [0.5, 0.8, 0.95, 1.05, 1.2, 1.5, 2.0, 4.0] {
                let other = discounted(RewardVersion::V2, v, e_mm * 1e-3, gamma);
                assert!(
                    other < at_ref,
                    "e = {e_mm} mm, gamma {gamma}, v = {v} v_ref: {other} >= {at_ref}"
                );
            }
        }
    }
}

#[test]
fn v1_pays_for_racing_once_the_seam_error_is_a_few_mm() {
    // The fault v2 fixes: with PPO's discount, 0.5 per step left makes finishing sooner
    // worth about as much as welding well: at 3 mm of seam error 10% too fast scores within
    // 0.5% of the reference speed, and at 6 mm racing pays.
    let gamma = 0.999;
    let at_ref = discounted(RewardVersion::V1, 1.0, 0.003, gamma);
    let racing = discounted(RewardVersion::V1, 1.1, 0.003, gamma);
    assert!(
        (at_ref - racing).abs() < 0.005 * at_ref,
        "{racing} vs {at_ref}"
    );
    let at_ref = discounted(RewardVersion::V1, 1.0, 0.006, gamma);
    let racing = discounted(RewardVersion::V1, 1.1, 0.006, gamma);
    assert!(racing > at_ref, "{racing} <= {at_ref}");
    // With a clean seam v1 still prefers the reference speed.
    assert!(
        discounted(RewardVersion::V1, 1.2, 0.0, gamma)
            < discounted(RewardVersion::V1, 1.0, 0.0, gamma)
    );
}

/// One v3 step at `speed` × v_ref (steady over its 10 substeps) with seam error e.
fn step_v3(speed: f64, seam_error: f64, outcome: Outcome, steps: u32) -> StepSummary {
    let rate = speed * K.v_ref;
    StepSummary {
        front_delta: rate * K.control_dt,
        progress_delta: rate * K.control_dt,
        substeps: 10,
        front_rate_err_sum: 10.0 * speed_penalty_v3(rate, K.v_ref),
        weld_samples: 10,
        seam_log_sum: 10.0 * seam_penalty_v3(seam_error),
        outcome,
        steps,
        max_episode_steps: 1200,
        ..Default::default()
    }
}

fn r3(speed: f64, e_mm: f64) -> f64 {
    reward(
        RewardVersion::V3,
        &K,
        &step_v3(speed, e_mm * 1e-3, Outcome::Running, 10),
    )
}

const IN_BAND: [f64; 5] = [0.9, 0.95, 1.0, 1.05, 1.1];
const TOLERATED_MM: [f64; 5] = [0.0, 0.3, 0.8, 1.2, 1.5];

#[test]
fn v3_slowing_or_parking_never_beats_welding_in_the_band() {
    for e in TOLERATED_MM {
        let in_band_worst = IN_BAND
            .iter()
            .map(|v| r3(*v, e))
            .fold(f64::INFINITY, f64::min);
        for slow in [0.0, 0.1, 0.5, 0.8, 0.89] {
            assert!(r3(slow, e) < in_band_worst, "e {e} mm, speed {slow}");
        }
        // Parking scores the same everywhere: the full speed penalty and no progress.
        assert_eq!(r3(0.0, e), -W_SPEED - W_SEAM * seam_penalty_v3(e * 1e-3));
    }
}

#[test]
fn v3_leaving_the_band_never_pays() {
    for e in TOLERATED_MM {
        // No step outside the band scores above the reference speed's step ...
        for out in [0.0, 0.5, 0.89, 1.11, 1.5, 3.0, 10.0] {
            assert!(r3(out, e) <= r3(1.0, e), "e {e} mm, speed {out}");
        }
        // ... and inside, the closer to v_ref the better.
        assert!(r3(1.0, e) > r3(1.05, e) && r3(1.05, e) > r3(1.1, e));
        assert!(r3(1.0, e) > r3(0.95, e) && r3(0.95, e) > r3(0.9, e));
    }
    // The seam: closer to it is better, all the way to the tolerance.
    for w in TOLERATED_MM.windows(2) {
        assert!(r3(1.0, w[0]) > r3(1.0, w[1]));
    }
}

#[test]
fn v3_failing_early_never_beats_continuing() {
    // Leaving a tolerance ends the episode: from any step k, ending it then (any reason
    // v3 adds, or any other failure) scores below welding on at the worst in-band step
    // until the time limit, and below finishing.
    for k in [1u32, 50, 400, 1000, 1199] {
        for fault in [
            Outcome::SeamOutOfTolerance,
            Outcome::SpeedOutOfBand,
            Outcome::SeamLost,
        ] {
            let fail = reward(RewardVersion::V3, &K, &step_v3(1.0, 0.0, fault, k));
            let worst_continue: f64 = (k..=1200)
                .map(|t| {
                    reward(
                        RewardVersion::V3,
                        &K,
                        &step_v3(0.9, 1.5e-3, Outcome::Running, t),
                    )
                })
                .sum();
            assert!(fail < worst_continue, "k {k} {fault:?}");
            let finish = reward(
                RewardVersion::V3,
                &K,
                &step_v3(1.0, 0.0, Outcome::Success, k),
            );
            assert!(fail < finish);
        }
    }
}

#[test]
fn v3_penalties_are_bounded_and_zero_on_target() {
    assert_eq!(speed_penalty_v3(K.v_ref, K.v_ref), 0.0);
    assert_eq!(seam_penalty_v3(0.0), 0.0);
    assert!((speed_penalty_v3(1.1 * K.v_ref, K.v_ref) - 1.0).abs() < 1e-12);
    assert!((seam_penalty_v3(1.5e-3) - 1.0).abs() < 1e-12);
    for x in [0.0, 0.01, 1.0, 1e9] {
        assert!((0.0..=1.0).contains(&speed_penalty_v3(x, K.v_ref)));
        assert!((0.0..=1.0).contains(&seam_penalty_v3(x)));
    }
}
