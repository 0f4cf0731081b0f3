"""Per-episode options (reset(options=...), set_options, SB3 set_attr), Gymnasium's time
limit honoured by the env, and concurrent use reported clearly."""

import pickle
import threading
import time

import gymnasium as gym
import latticeweld as lw
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from latticeweld.sb3 import LatticeWeldVecEnv

ENV_ID = "LatticeWeld/CornerTurn-v2"
CURRICULUM = {"noise": 1.0, "mismatch": 0.2, "v_ref_range": (0.006, 0.009), "turn_offset": 0.24}


def actions(seed, n, num_envs=None):
    rng = np.random.default_rng(seed)
    shape = (n, 3) if num_envs is None else (n, num_envs, 3)
    return rng.uniform(-0.3, 0.3, shape).astype(np.float32)


def rollout(env, seed, acts, options=None):
    obs, _ = env.reset(seed=seed, options=options)
    out = [obs]
    for a in acts:
        obs, r, te, tr, _ = env.step(a)
        out += [obs, np.float64(r)]
        if te or tr:
            break
    return out


def same(a, b):
    return len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_reset_options_equal_an_env_built_with_them_and_persist():
    acts = actions(0, 60)
    built = gym.make(ENV_ID, **CURRICULUM)
    changed = gym.make(ENV_ID)
    plain = rollout(changed, 4, acts)
    assert same(rollout(changed, 4, acts, options=CURRICULUM), rollout(built, 4, acts))
    assert not same(plain, rollout(built, 4, acts))
    # They stay in effect until changed.
    assert same(rollout(changed, 5, acts), rollout(built, 5, acts))
    assert changed.unwrapped.options["v_ref_range"] == (0.006, 0.009)
    # A value ends its draw.
    rollout(changed, 5, acts, options={"v_ref": 0.008})
    assert "v_ref_range" not in changed.unwrapped.options


@pytest.mark.parametrize(
    "options, match",
    [
        ({"control_dt": 0.05}, "control_dt is fixed at construction"),
        ({"action_mode": "computed_torque"}, "action_mode is fixed"),
        ({"params": {"m_c": 10.0}}, "params.m_c is fixed"),
        ({"noise": 1.0, "turn_offset": 0.9}, r"turn_offset = 0.9: valid range is \[0.16"),
        ({"mismatch": 0.7}, r"mismatch = 0.7: valid range is \[0, 0.5\]"),
    ],
)
def test_bad_reset_options_raise_and_change_nothing(options, match):
    acts = actions(1, 30)
    env = gym.make(ENV_ID)
    reference = rollout(env, 2, acts)
    with pytest.raises(ValueError, match=match):
        env.reset(seed=2, options=options)
    assert same(rollout(env, 2, acts), reference)


@pytest.mark.parametrize("limit", [5, 1500])
def test_gym_make_max_episode_steps_is_honoured_by_the_env(limit):
    env = gym.make(ENV_ID, max_episode_steps=limit)
    env.reset(seed=0)
    assert env.unwrapped.options["max_episode_steps"] == limit
    if limit == 5:
        for _ in range(5):
            _, _, terminated, truncated, info = env.step(np.zeros(3, np.float32))
        assert truncated and not terminated
        assert info["termination_reason"] == "time_limit"
        assert info["episode_metrics"]["steps"] == 5


def test_vector_reset_options_apply_to_the_masked_envs_and_to_autoresets():
    venv = lw.CornerTurnVectorEnv(num_envs=3, task="corner_turn_v1", autoreset_mode=AutoresetMode.DISABLED)
    venv.reset(seed=0)
    venv.reset(seed=[7, 8, 9], options={"reset_mask": np.array([False, True, False]), "noise": 1.0})
    noise = [venv._core.env_copy(i).env_spec.options()["noise"] for i in range(3)]
    assert noise == [0.0, 1.0, 0.0]
    # set_options: the next episode of env 2 matches a single env built with the options.
    venv = lw.CornerTurnVectorEnv(num_envs=3, task="corner_turn_v1")
    venv.set_options(indices=[2], **CURRICULUM)
    acts = actions(3, 40, 3)
    obs, _ = venv.reset(seed=[1, 2, 3])
    single = gym.make(ENV_ID, **CURRICULUM).unwrapped
    obs1, _ = single.reset(seed=3)
    assert np.array_equal(obs[2], obs1)
    for a in acts:
        obs, *_ = venv.step(a)
        obs1, _, terminated, truncated, _ = single.step(a[2])
        assert np.array_equal(obs[2], obs1)
        if terminated or truncated:
            break
    with pytest.raises(ValueError, match="indices"):
        venv.set_options(indices=[3], noise=1.0)
    with pytest.raises(ValueError, match="physics_dt is fixed"):
        venv.set_options(physics_dt=0.005)


def test_vector_env_pickles_bit_identically_after_set_options():
    venv = lw.CornerTurnVectorEnv(num_envs=2, task="corner_turn_v1")
    venv.set_options(indices=1, noise=1.0, v_ref_range=(0.006, 0.009))
    venv.reset(seed=0)
    acts = actions(4, 20, 2)
    for a in acts[:10]:
        venv.step(a)
    copy = pickle.loads(pickle.dumps(venv))
    for a in acts[10:]:
        x, y = venv.step(a)[0], copy.step(a)[0]
        assert np.array_equal(x, y)
    # The info masks shared between keys stay read-only after the round trip.
    info = copy.step(acts[0])[4]
    assert info["_seam_error_mm"] is info["_progress_m"] and not info["_progress_m"].flags.writeable


def test_sb3_set_attr_reaches_the_envs_and_get_attr_reads_it():
    venv = LatticeWeldVecEnv(ENV_ID, num_envs=2)
    venv.set_attr("noise", 1.0, indices=[1])
    assert venv.get_attr("noise") == [0.0, 1.0]
    venv.seed(0)
    venv.reset()
    ref = LatticeWeldVecEnv(ENV_ID, num_envs=2, noise=1.0)
    ref.seed(0)
    ref.reset()
    acts = actions(5, 20, 2)
    for a in acts:
        venv.step_async(a)
        ref.step_async(a)
        x, y = venv.step_wait()[0], ref.step_wait()[0]
        assert np.array_equal(x[1], y[1]) and not np.array_equal(x[0], y[0])
    with pytest.raises(AttributeError, match="settable are the per-episode options"):
        venv.set_attr("gamma", 0.9)
    with pytest.raises(AttributeError, match="control_dt"):
        venv.set_attr("control_dt", 0.05)
    with pytest.raises(ValueError, match=r"noise = -1: valid range is \[0, inf\]"):
        venv.set_attr("noise", -1.0)
    assert venv.get_attr("noise") == [0.0, 1.0]
    # A range reads None until it is drawn from, then the range (no error).
    assert venv.get_attr("start_rotation_range") == [None, None]
    venv.set_attr("start_rotation_range", [0.0, 1.4], indices=[0])
    assert venv.get_attr("start_rotation_range") == [(0.0, 1.4), None]
    spec = venv.get_attr("spec", indices=[0])[0]
    assert spec.id == ENV_ID and spec.max_episode_steps == 1200
    assert "human" not in venv.metadata["render_modes"]


def test_a_second_thread_gets_a_clear_error_while_a_step_runs():
    # About a second per step: 64 envs x 10,000 substeps.
    batch = lw.BatchEnv("corner_turn_v1", 64, 1, "next_step", control_dt=1.0, physics_dt=1e-4)
    batch.reset(list(range(64)))
    started = threading.Event()
    a = np.zeros((64, 3), np.float32)

    def long_step():
        started.set()
        batch.step(a)

    worker = threading.Thread(target=long_step)
    worker.start()
    started.wait()
    time.sleep(0.05)
    with pytest.raises(RuntimeError, match="in use by another thread"):
        batch.step(a)
    worker.join()
    batch.step(a)  # usable afterwards


def test_control_step_sampling_keeps_the_observations_and_is_fixed():
    fine = gym.make(ENV_ID).unwrapped
    coarse = gym.make(ENV_ID, sampling="control_step").unwrapped
    policy = lw.AnalyticPolicy("tuned", ENV_ID)
    obs, _ = fine.reset(seed=5)
    obs_c, _ = coarse.reset(seed=5)
    for _ in range(200):
        a = policy(obs)
        obs, _, te, tr, info = fine.step(a)
        obs_c, _, te_c, tr_c, info_c = coarse.step(a)
        np.testing.assert_array_equal(obs, obs_c)
        assert (te, tr) == (te_c, tr_c) == (False, False)
        assert info["progress_m"] == info_c["progress_m"]
    with pytest.raises(ValueError, match="sampling is fixed"):
        coarse.reset(options={"sampling": "substep"})
    with pytest.raises(ValueError, match="sampling.*'control_step'"):
        gym.make(ENV_ID, sampling="sometimes")
    venv = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", sampling="control_step")
    assert venv.reset(seed=0)[0].shape == (2, fine.observation_space.shape[0])


def test_an_action_period_holds_each_action_over_its_control_steps_at_any_entry_point():
    # action_period 0.1 at the paper's 10 ms period: one step is ten 10 ms steps with the action
    # held (the MPC inside still acting at each), the TimeLimit counts the agent's steps, and the
    # batched env gives the same bits.
    kwargs = {"action_mode": "computed_torque", "residual": "mpc", "control_dt": 0.01, "noise": 1.0}
    held = gym.make("LatticeWeld/CornerTurn-v3", max_episode_steps=6, action_period=0.1, **kwargs)
    fine = gym.make("LatticeWeld/CornerTurn-v3", max_episode_steps=60, **kwargs)
    assert held.metadata["render_fps"] == 10 and fine.metadata["render_fps"] == 100
    acts = actions(3, 6)
    obs, _ = held.reset(seed=3)
    np.testing.assert_array_equal(obs, fine.reset(seed=3)[0])
    for i, a in enumerate(acts):
        obs, _, te, tr, info = held.step(a)
        for _ in range(10):
            obs_f, _, te_f, tr_f, info_f = fine.step(a)
        np.testing.assert_array_equal(obs, obs_f)
        assert (te, tr) == (te_f, tr_f) == (False, i == 5)
    assert info["episode_metrics"]["steps"] == info_f["episode_metrics"]["steps"] == 60
    vector = {"num_envs": 2, "vectorization_mode": "vector_entry_point"}
    venv = gym.make_vec("LatticeWeld/CornerTurn-v3", **vector, action_period=0.1, **kwargs)
    batched, _ = venv.reset(seed=3)
    for a in acts[:3]:
        batched, *_ = venv.step(np.stack([a, a]))
    one = lw.CornerTurnEnv(task="corner_turn_v3", action_period=0.1, **kwargs)
    obs, _ = one.reset(seed=3)
    for a in acts[:3]:
        obs, *_ = one.step(a)
    np.testing.assert_array_equal(batched[0], obs)
    with pytest.raises(ValueError, match="action_period is fixed"):
        one.reset(options={"action_period": 0.2})
    refused = r"invalid action_period = 0.015.*whole multiple of control_dt \(0.01 s\)"
    with pytest.raises(ValueError, match=refused):
        gym.make("LatticeWeld/CornerTurn-v3", control_dt=0.01, action_period=0.015)
