"""Gymnasium envs: checkers, determinism, pickling, bad input, baselines, blow-up handling."""

import copy
import pickle

import gymnasium as gym
import latticeweld as lw
import numpy as np
import pytest
from conftest import ENV_IDS, OPTION_SETS
from gymnasium.utils.env_checker import check_env as gym_check_env

ALL = [(i, o) for i in ENV_IDS for o in OPTION_SETS]


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    trace = [obs.copy()]
    for a in actions:
        obs, r, te, tr, info = env.step(a)
        trace.append(np.concatenate([obs, [r, te, tr, info["seam_error_mm"]]]))
        if te or tr:
            break
    return np.stack([np.resize(t, 14) for t in trace])


@pytest.mark.parametrize("env_id, opt", ALL)
def test_gymnasium_checker_passes_without_warnings(env_id, opt):
    env = gym.make(env_id, **OPTION_SETS[opt])
    gym_check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.parametrize("env_id, opt", ALL)
def test_sb3_checker_passes_without_warnings(env_id, opt):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    sb3_check_env(gym.make(env_id, **OPTION_SETS[opt]).unwrapped, warn=True)


@pytest.mark.parametrize("env_id, opt", ALL)
def test_reset_seed_gives_bit_identical_rollouts(env_id, opt):
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.05, 0.05, size=(40, 3)).astype(np.float32)
    a = rollout(gym.make(env_id, **OPTION_SETS[opt]), 123, actions)
    b = rollout(gym.make(env_id, **OPTION_SETS[opt]), 123, actions)
    np.testing.assert_array_equal(a, b)
    c = rollout(gym.make(env_id, **OPTION_SETS[opt]), 124, actions)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("env_id, opt", ALL)
def test_pickle_and_deepcopy_round_trip(env_id, opt):
    env = gym.make(env_id, **OPTION_SETS[opt])
    env.reset(seed=5)
    for _ in range(7):
        env.step(np.full(3, 0.01, np.float32))
    for make_clone in (lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy):
        clone = make_clone(env)
        for _ in range(10):
            a = np.array([0.02, -0.01, 0.03], np.float32)
            o1, r1, *_ = env.unwrapped.step(a)
            o2, r2, *_ = clone.unwrapped.step(a)
            np.testing.assert_array_equal(o1, o2)
            assert r1 == r2
        env = clone


@pytest.mark.parametrize(
    "action, match",
    [
        ([0.0, float("nan"), 0.0], r"action\[1\]"),
        ([0.0, 0.0], r"shape \(3,\)"),
        ([[0.0, 0.0, 0.0]], r"shape \(3,\)"),
        (["a", "b", "c"], "invalid action"),
        ([np.inf, 0, 0], r"action\[0\]"),
    ],
)
def test_invalid_actions_raise_and_leave_state_unchanged(action, match):
    env = gym.make("LatticeWeld/CornerTurn-v0").unwrapped
    env.reset(seed=0)
    before = env._core.snapshot()
    with pytest.raises(ValueError, match=match):
        env.step(action)
    assert env._core.snapshot() == before
    env.step(np.zeros(3, np.float32))


def test_out_of_range_actions_are_clipped():
    a = gym.make("LatticeWeld/CornerTurn-v0").unwrapped
    b = gym.make("LatticeWeld/CornerTurn-v0").unwrapped
    a.reset(seed=1)
    b.reset(seed=1)
    o1 = a.step(np.array([5.0, -7.0, 2.0], np.float32))[0]
    o2 = b.step(np.array([1.0, -1.0, 1.0], np.float32))[0]
    np.testing.assert_array_equal(o1, o2)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"control_dt": 0.015}, "whole multiple"),
        ({"noise": -1.0}, "noise"),
        ({"noise": {"x_s": -1.0}}, "noise.x_s"),
        ({"mismatch": 0.7}, r"mismatch.*\[0, 0.5\]"),
        ({"action_mode": "fast"}, "computed_torque"),
        ({"params": {"m_c": 0.0}}, "m_c"),
        ({"tau_wheel_max": float("inf")}, "tau_wheel_max"),
        ({"bogus": 1}, "unknown name 'bogus'"),
    ],
)
def test_invalid_options_raise_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make("LatticeWeld/CornerTurn-v0", **kwargs)


def run_policy(env, policy, seed):
    obs, _ = env.reset(seed=seed)
    start = True
    while True:
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        start = False
        obs, _, te, tr, info = env.step(action)
        if te or tr:
            return info


@pytest.mark.parametrize(
    "env_id, variant",
    # The paper's supervisor loses a cell's seam after its first corner (tests/test_cell.py);
    # CornerTurn-v3 ends an unacceptable weld (test_v3_ends_the_analytic_welds_it_cannot_accept).
    [
        (i, v)
        for i in ENV_IDS
        for v in ("paper", "tuned")
        if not (v == "paper" and "LatticeCell" in i) and "CornerTurn-v3" not in i
    ],
)
def test_analytic_policies_complete_at_nominal(env_id, variant):
    env = gym.make(env_id)
    policy = lw.AnalyticPolicy(variant, env)
    for seed in range(3):
        info = run_policy(env, policy, seed)
        assert info["termination_reason"] == "success", info
        m = info["episode_metrics"]
        assert m["completed"] and m["constraint_violation_m_s"] < 1e-9


def test_tuned_beats_paper_on_the_corner():
    env = gym.make("LatticeWeld/CornerTurn-v0")
    paper = run_policy(env, lw.PaperPolicy(env), 0)["episode_metrics"]
    tuned = run_policy(env, lw.TunedPolicy(env), 0)["episode_metrics"]
    assert tuned["seam_rms_mm"] < paper["seam_rms_mm"] / 3
    assert tuned["speed_rmse_mm_s"] < paper["speed_rmse_mm_s"]


def test_timelimit_from_make_truncates_and_metrics_stay_available():
    env = gym.make("LatticeWeld/StraightSeam-v0", max_episode_steps=5)
    env.reset(seed=0)
    for _ in range(5):
        *_, te, tr, info = env.step(np.zeros(3, np.float32))
    assert tr and not te
    m = env.unwrapped.episode_metrics()
    assert m["duration_s"] == pytest.approx(0.5) and m["completed"] is False


def test_info_every_step_and_metrics_at_the_end():
    env = lw.StraightSeamEnv(max_episode_steps=5)
    _, info = env.reset(seed=0)
    for key in ["seam_error_mm", "weld_speed_mm_s", "tip_position", "phase"]:
        assert key in info
    for _ in range(5):
        *_, te, tr, info = env.step(np.zeros(3, np.float32))
    assert tr and not te
    assert info["termination_reason"] == "time_limit"
    assert set(info["episode_metrics"]) >= {
        "completed",
        "seam_rms_mm",
        "seam_max_mm",
        "speed_rmse_mm_s",
        "speed_max_err_mm_s",
        "duration_s",
        "energy_j",
        "constraint_violation_m_s",
    }


def test_failure_reasons_are_reported():
    # Full slider push: the slider head hits the wall (or leaves its stroke) and the episode ends.
    env = gym.make("LatticeWeld/CornerTurn-v0")
    env.reset(seed=0)
    for _ in range(300):
        *_, te, tr, info = env.step(np.array([0.0, 0.0, 1.0], np.float32))
        if te:
            break
    assert te and info["termination_reason"] in {"wall_contact", "slider_limit", "seam_lost"}
    assert info["episode_metrics"]["completed"] is False


def test_numerical_blowup_ends_the_episode_with_finite_observations():
    # A plant with an almost massless wheel and a huge step makes RK4 diverge.
    env = gym.make(
        "LatticeWeld/CornerTurn-v0",
        physics_dt=0.05,
        control_dt=0.05,
        tau_wheel_max=1e6,
        params={"i_w": 1e-9, "m_c": 1e-6, "m_w": 1e-6, "i_c": 1e-9, "i_m": 1e-9},
    )
    env.reset(seed=0)
    info = {}
    for _ in range(50):
        obs, _, te, tr, info = env.step(np.array([1.0, -1.0, 0.0], np.float32))
        assert np.all(np.isfinite(obs))
        if te:
            break
    assert te and info["numerical_blowup"] is True
    assert info["termination_reason"] == "numerical_blowup"
    # The env stays usable.
    obs, _ = env.reset(seed=1)
    assert np.all(np.isfinite(obs))


def test_policy_rejects_badly_shaped_observations():
    policy = lw.PaperPolicy("LatticeWeld/CornerTurn-v0")
    with pytest.raises(ValueError, match=r"\(10,\) or \(N, 10\)"):
        policy.predict(np.zeros((5, 2), np.float32))
    assert policy.predict(np.zeros((3, 10), np.float32))[0].shape == (3, 3)


def test_the_start_up_window_excuses_a_start_never_a_fast_weld():
    # The tuned controller told a job of 2 x v_ref: it welds at 15 mm/s from its start. The
    # window ends once the bead has covered v_ref x 5 s (37.5 mm), not at 5 s: a policy
    # racing inside the window (one did: the whole corner in 4.8 s) fails there.
    channel = lw.spec.OBS_CHANNEL_INDEX
    env = gym.make("LatticeWeld/CornerTurn-v3")
    policy = lw.AnalyticPolicy("tuned", env)
    obs, _ = env.reset(seed=0)
    steps, done = 0, False
    while not done:
        told = obs.copy()
        told[channel["v_ref"]] *= 2.0
        told[channel["v_weld"]] /= 2.0
        obs, _, te, tr, info = env.step(policy.predict(told, episode_start=np.array([steps == 0]))[0])
        steps, done = steps + 1, te or tr
    assert info["termination_reason"] == "speed_out_of_band"
    assert steps * 0.1 < lw.spec.WELD_TOLERANCES["startup_window_s"]
    assert info["weld_speed_mm_s"] > 1.9 * 7.5


def test_v3_ends_the_welds_it_cannot_accept_and_completes_the_acceptable_ones():
    env = gym.make("LatticeWeld/CornerTurn-v3")
    reasons = []
    for variant in ("paper", "tuned"):
        for seed in range(4):
            info = run_policy(env, lw.AnalyticPolicy(variant, env), seed)
            ok = info["termination_reason"] == "success"
            assert ok == info["episode_metrics"]["acceptable_weld"], info
            reasons.append((variant, info["termination_reason"]))
    assert ("paper", "success") not in reasons
    assert {"seam_out_of_tolerance", "speed_out_of_band"} & {r for _, r in reasons}
    info = run_policy(env, lw.MpcPolicy(env), 0)
    assert info["termination_reason"] == "success"
    assert info["episode_metrics"]["acceptable_weld"]
