"""The native VectorEnv: make_vec, spaces, autoreset modes, equivalence, bad input, wrappers."""

import gymnasium as gym
import latticeweld as lw
import numpy as np
import pytest
from conftest import ENV_IDS
from gymnasium.vector import AutoresetMode

CFG = {"noise": 1.0, "mismatch": 0.2, "init_spread": 1.0}


def actions_for(k, n):
    return np.random.default_rng(k).uniform(-0.05, 0.05, size=(n, 3)).astype(np.float32)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_make_vec_returns_native_vector_env_with_correct_spaces(env_id):
    venv = gym.make_vec(env_id, num_envs=4, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, lw.LatticeWeldVectorEnv)
    single = gym.make(env_id)
    assert venv.single_observation_space == single.observation_space
    assert venv.single_action_space == single.action_space
    d = lw.spec.TASK_BY_ID[env_id].obs_dim
    assert venv.observation_space.shape == (4, d) and venv.action_space.shape == (4, 3)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, info = venv.reset(seed=0)
    assert obs.shape == (4, d) and obs.dtype == np.float32 and venv.observation_space.contains(obs)
    assert info["seam_error_mm"].shape == (4,) and info["_seam_error_mm"].all()


@pytest.mark.parametrize("n, threads", [(1, 1), (5, 1), (5, 2), (9, 3), (16, 2)])
def test_batch_is_bit_identical_to_single_envs(n, threads):
    steps = 45  # crosses max_episode_steps = 30, so NEXT_STEP autoreset is exercised
    venv = lw.CornerTurnVectorEnv(num_envs=n, num_threads=threads, max_episode_steps=30, **CFG)
    singles = [lw.CornerTurnEnv(max_episode_steps=30, **CFG) for _ in range(n)]
    obs_v, _ = venv.reset(seed=[10 + i for i in range(n)])
    obs_s = np.stack([e.reset(seed=10 + i)[0] for i, e in enumerate(singles)])
    np.testing.assert_array_equal(obs_v, obs_s)
    done = np.zeros(n, bool)
    for k in range(steps):
        a = actions_for(k, n)
        obs_v, rew_v, te_v, tr_v, _ = venv.step(a)
        rows = []
        for i, e in enumerate(singles):
            if done[i]:
                o, _ = e.reset()
                rows.append((o, 0.0, False, False))
            else:
                o, r, te, tr, _ = e.step(a[i])
                rows.append((o, r, te, tr))
        np.testing.assert_array_equal(obs_v, np.stack([r[0] for r in rows]))
        np.testing.assert_array_equal(rew_v, np.array([r[1] for r in rows]))
        np.testing.assert_array_equal(te_v, [r[2] for r in rows])
        np.testing.assert_array_equal(tr_v, [r[3] for r in rows])
        done = te_v | tr_v


def test_thread_count_and_batch_split_do_not_change_results():
    def run(n, threads):
        venv = lw.StraightSeamVectorEnv(num_envs=n, num_threads=threads, **CFG)
        obs, _ = venv.reset(seed=[3 * i for i in range(n)])
        out = [obs]
        for k in range(20):
            out.append(venv.step(np.tile(actions_for(k, 1), (n, 1)))[0])
        return np.stack(out)

    full = run(8, 2)
    np.testing.assert_array_equal(full, run(8, 1))
    np.testing.assert_array_equal(full, run(8, 7))
    np.testing.assert_array_equal(full[:, :3], run(3, 2))


def test_int_seed_means_seed_plus_i():
    a = lw.CornerTurnVectorEnv(num_envs=3, **CFG)
    b = lw.CornerTurnVectorEnv(num_envs=3, **CFG)
    np.testing.assert_array_equal(a.reset(seed=7)[0], b.reset(seed=[7, 8, 9])[0])


def test_same_step_autoreset_reports_final_obs_and_info():
    venv = lw.CornerTurnVectorEnv(num_envs=3, autoreset_mode=AutoresetMode.SAME_STEP, max_episode_steps=4)
    ref = lw.CornerTurnEnv(max_episode_steps=4)
    venv.reset(seed=0)
    ref.reset(seed=0)
    for _ in range(3):
        _, _, _, tr, info = venv.step(np.zeros((3, 3), np.float32))
        ref.step(np.zeros(3, np.float32))
        assert not tr.any() and "final_obs" not in info
    obs, _, _, tr, info = venv.step(np.zeros((3, 3), np.float32))
    last, *_ = ref.step(np.zeros(3, np.float32))
    assert tr.all() and info["_final_obs"].all()
    np.testing.assert_array_equal(info["final_obs"][0], last)
    assert info["final_info"]["episode_metrics"]["_completed"].all()
    assert list(info["final_info"]["termination_reason"]) == ["time_limit"] * 3
    # obs is already the first observation of the next episode.
    assert not np.array_equal(obs[0], last)


def test_next_step_autoreset_resets_on_the_following_step():
    venv = lw.CornerTurnVectorEnv(num_envs=2, max_episode_steps=2)
    venv.reset(seed=0)
    venv.step(np.zeros((2, 3), np.float32))
    _, _, _, tr, info = venv.step(np.zeros((2, 3), np.float32))
    assert tr.all() and info["_episode_metrics"].all()
    _, rew, te, tr, info = venv.step(np.ones((2, 3), np.float32))
    assert not (te | tr).any() and (rew == 0).all() and "episode_metrics" not in info


def test_disabled_autoreset_with_reset_mask():
    venv = lw.CornerTurnVectorEnv(num_envs=2, autoreset_mode=AutoresetMode.DISABLED, max_episode_steps=1)
    venv.reset(seed=0)
    venv.step(np.zeros((2, 3), np.float32))
    with pytest.raises(RuntimeError, match="env 0 has ended"):
        venv.step(np.zeros((2, 3), np.float32))
    venv.reset(options={"reset_mask": np.array([True, True])})
    venv.step(np.zeros((2, 3), np.float32))


@pytest.mark.parametrize(
    "actions, match",
    [
        (np.zeros((3, 3), np.float32), r"shape \(4, 3\)"),
        (np.zeros((4, 2), np.float32), r"shape \(4, 3\)"),
        (np.array([["a"] * 3] * 4), "numeric"),
    ],
)
def test_bad_actions_raise_value_error(actions, match):
    venv = lw.CornerTurnVectorEnv(num_envs=4)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        venv.step(actions)


def test_nan_action_names_the_env_and_steps_nothing():
    venv = lw.CornerTurnVectorEnv(num_envs=4)
    venv.reset(seed=0)
    before = [venv.env_state(i) for i in range(4)]
    a = np.zeros((4, 3), np.float32)
    a[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"env 2: action\[1\]"):
        venv.step(a)
    for i in range(4):
        np.testing.assert_array_equal(before[i], venv.env_state(i))


def test_step_after_close_raises():
    venv = lw.CornerTurnVectorEnv(num_envs=2)
    venv.reset(seed=0)
    venv.close()
    with pytest.raises(RuntimeError, match="closed"):
        venv.step(np.zeros((2, 3), np.float32))


def test_vector_wrappers_compose(tmp_path):
    from gymnasium.wrappers.vector import NormalizeObservation, RecordEpisodeStatistics, RecordVideo

    venv = lw.CornerTurnVectorEnv(num_envs=3, max_episode_steps=5, render_mode="rgb_array")
    venv = RecordEpisodeStatistics(venv)
    venv = NormalizeObservation(venv)
    venv = RecordVideo(venv, str(tmp_path / "videos"), episode_trigger=lambda e: e == 0, video_length=8)
    venv.reset(seed=0)
    seen_episode = False
    for _ in range(12):
        *_, info = venv.step(np.zeros((3, 3), np.float32))
        seen_episode |= "episode" in info
    venv.close()
    assert seen_episode
    assert list((tmp_path / "videos").glob("*.mp4"))


def test_batched_policy_runs_in_rust_and_matches_single():
    n = 4
    venv = lw.CornerTurnVectorEnv(num_envs=n)
    obs, _ = venv.reset(seed=0)
    batched = lw.TunedPolicy(venv)
    singles = [lw.TunedPolicy(lw.spec.LATEST_CORNER_ID) for _ in range(n)]
    for _ in range(20):
        a, _ = batched.predict(obs)
        for i in range(n):
            np.testing.assert_array_equal(a[i], singles[i].predict(obs[i])[0])
        obs, *_ = venv.step(a)
