"""The SB3 VecEnv adapter and short SB3 training runs."""

import gymnasium as gym
import latticeweld as lw
import numpy as np
import pytest
from latticeweld.sb3 import LatticeWeldVecEnv

pytest.importorskip("stable_baselines3")
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize  # noqa: E402


def test_ppo_trains_directly_on_the_batched_env(tmp_path):
    venv = LatticeWeldVecEnv("LatticeWeld/CornerTurn-v0", num_envs=4)
    venv.seed(0)
    model = PPO("MlpPolicy", venv, n_steps=256, batch_size=256, n_epochs=2, seed=0, device="cpu")
    model.learn(total_timesteps=2048)
    model.save(tmp_path / "ppo")
    action, _ = PPO.load(tmp_path / "ppo", device="cpu").predict(venv.reset(), deterministic=True)
    assert action.shape == (4, 3)


def test_ppo_on_the_single_env_via_make():
    env = gym.make("LatticeWeld/StraightSeam-v0")
    PPO("MlpPolicy", env, n_steps=512, batch_size=128, n_epochs=1, seed=0, device="cpu").learn(1024)


def test_terminal_observation_and_timelimit_truncated():
    venv = LatticeWeldVecEnv("LatticeWeld/CornerTurn-v0", num_envs=2, max_episode_steps=3)
    venv.seed(1)
    venv.reset()
    ref = lw.CornerTurnEnv(task="corner_turn", max_episode_steps=3)
    ref.reset(seed=1)
    for _ in range(2):
        _, _, dones, infos = venv.step(np.zeros((2, 3), np.float32))
        ref.step(np.zeros(3, np.float32))
        assert not dones.any()
    obs, _, dones, infos = venv.step(np.zeros((2, 3), np.float32))
    last, *_ = ref.step(np.zeros(3, np.float32))
    assert dones.all()
    assert infos[0]["TimeLimit.truncated"] is True
    np.testing.assert_array_equal(infos[0]["terminal_observation"], last)
    assert infos[0]["termination_reason"] == "time_limit"
    assert not np.array_equal(obs[0], last)


def test_termination_is_not_marked_as_truncation():
    venv = LatticeWeldVecEnv("LatticeWeld/CornerTurn-v0", num_envs=1)
    venv.seed(0)
    venv.reset()
    for _ in range(400):
        _, _, dones, infos = venv.step(np.array([[0.0, 0.0, 1.0]], np.float32))
        if dones[0]:
            break
    assert dones[0] and infos[0]["TimeLimit.truncated"] is False


def test_env_method_get_set_attr_seed_render():
    venv = LatticeWeldVecEnv("LatticeWeld/CornerTurn-v0", num_envs=3, render_mode="rgb_array")
    assert venv.seed(5) == [5, 6, 7]
    first = venv.reset()
    venv.seed(5)
    np.testing.assert_array_equal(first, venv.reset())
    assert venv.get_attr("render_mode") == ["rgb_array"] * 3
    states = venv.get_attr("state", indices=[1])
    assert states[0].shape == (9,)
    venv.set_attr("turn_point_tolerance", 0.01, indices=0)
    assert venv.get_attr("turn_point_tolerance") == [0.01, 0.0, 0.0]
    metrics = venv.env_method("episode_metrics", indices=[0, 2])
    assert len(metrics) == 2 and "seam_rms_mm" in metrics[0]
    obs = venv.env_method("reset", seed=11, indices=[0])
    ref, _ = lw.CornerTurnEnv(task="corner_turn").reset(seed=11)
    np.testing.assert_array_equal(obs[0], ref)
    frame = venv.render()
    assert frame.ndim == 3 and frame.shape[2] == 3
    assert venv.env_is_wrapped(gym.Wrapper) == [False] * 3


def test_composes_with_vecnormalize_and_vecmonitor():
    venv = VecNormalize(
        VecMonitor(LatticeWeldVecEnv("LatticeWeld/StraightSeam-v0", num_envs=2, max_episode_steps=4))
    )
    venv.seed(0)
    venv.reset()
    episodes = 0
    for _ in range(8):
        _, rewards, dones, infos = venv.step(np.zeros((2, 3), np.float32))
        episodes += sum("episode" in i for i in infos)
        assert np.all(np.isfinite(rewards))
    assert episodes == 4


def test_bad_actions_and_closed_env():
    venv = LatticeWeldVecEnv("LatticeWeld/CornerTurn-v0", num_envs=2)
    venv.reset()
    with pytest.raises(ValueError, match=r"shape \(2, 3\)"):
        venv.step(np.zeros((3, 3), np.float32))
    a = np.zeros((2, 3), np.float32)
    a[1, 0] = np.nan
    with pytest.raises(ValueError, match="env 1"):
        venv.step(a)
    venv.close()
    with pytest.raises(RuntimeError, match="closed"):
        venv.step(np.zeros((2, 3), np.float32))


def test_analytic_baselines_read_their_config_from_sb3s_own_vecenvs():
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    kwargs = {"action_mode": "computed_torque"}
    venv = make_vec_env("LatticeWeld/CornerTurn-v2", n_envs=2, env_kwargs=kwargs)
    for target in (venv, VecNormalize(venv)):
        policy = lw.PaperPolicy(target)
        assert policy.config["action_mode"] == "computed_torque"
    # Its actions are those of the policy built on the native VecEnv with the same options.
    native = lw.PaperPolicy(LatticeWeldVecEnv("LatticeWeld/CornerTurn-v2", num_envs=2, **kwargs))
    obs = venv.reset()
    np.testing.assert_array_equal(lw.PaperPolicy(venv).predict(obs)[0], native.predict(obs)[0])
    with pytest.raises(ValueError, match="not a latticeweld env"):
        lw.PaperPolicy(make_vec_env("CartPole-v1", n_envs=1))
