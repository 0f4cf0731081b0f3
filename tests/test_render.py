"""Rendering: rgb_array frames and RecordVideo on the single env."""

import gymnasium as gym
import numpy as np


def test_rgb_array_frame_shows_the_scene():
    env = gym.make("LatticeWeld/CornerTurn-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame0 = env.render()
    assert frame0.dtype == np.uint8 and frame0.shape == (600, 600, 3)
    for _ in range(100):
        env.step(np.array([-0.002, 0.002, 0.0], np.float32))
    frame1 = env.render()
    # The robot turned and a bead was laid: the picture changed, and bead red is present.
    assert (frame0 != frame1).any()
    red = (frame1[..., 0] > 200) & (frame1[..., 1] < 90) & (frame1[..., 2] < 60)
    assert red.sum() > 20


def test_record_video_wrapper(tmp_path):
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(
        gym.make("LatticeWeld/StraightSeam-v0", render_mode="rgb_array", max_episode_steps=10),
        str(tmp_path / "videos"),
        episode_trigger=lambda e: True,
    )
    env.reset(seed=0)
    done = False
    while not done:
        *_, te, tr, _ = env.step(np.zeros(3, np.float32))
        done = te or tr
    env.close()
    assert list((tmp_path / "videos").glob("*.mp4"))


def test_render_without_mode_warns_and_returns_none():
    import pytest

    env = gym.make("LatticeWeld/CornerTurn-v0").unwrapped
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


def test_rgb_array_and_gymnasiums_checker_need_no_pygame():
    # A base install has no pygame: block it, then run Gymnasium's checker on every id.
    import subprocess
    import sys

    code = """
import sys
sys.modules["pygame"] = None
import gymnasium as gym
from gymnasium.utils.env_checker import check_env
import latticeweld
for t in latticeweld.spec.TASKS:
    env = gym.make(t.id, render_mode="rgb_array").unwrapped
    check_env(env, skip_render_check=False)
    env.reset(seed=0)
    assert env.render().shape[2] == 3
try:
    latticeweld.CornerTurnEnv(render_mode="human")
except ImportError as e:
    assert "latticeweld[render]" in str(e)
else:
    raise AssertionError("human rendering without pygame should name the extra")
print("ok")
"""
    out = subprocess.run(
        [sys.executable, "-W", "ignore", "-c", code], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0 and "ok" in out.stdout, out.stderr[-3000:]
