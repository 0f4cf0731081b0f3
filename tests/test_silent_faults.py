"""Every setting takes effect or is refused: the silent-wrong faults, each as a regression
test (option pairs, per-episode limits, SB3's set_options, foreign snapshots, env_method's
reach, seeds, metric keys, the option log, the thread guard)."""

from __future__ import annotations

import copy
import pickle
import threading
from pathlib import Path

import gymnasium as gym
import latticeweld as lw
import numpy as np
import pytest
from latticeweld.sb3 import LatticeWeldVecEnv

ENV_ID = "LatticeWeld/CornerTurn-v2"


def test_an_option_and_its_range_are_refused_together_on_every_path():
    with pytest.raises(ValueError, match="noise.*not both"):
        lw.CornerTurnEnv(noise_range=(0, 0), noise=1.0)
    env = lw.CornerTurnEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not both"):
        env.reset(seed=1, options={"noise_range": (0, 0), "noise": 1.0})
    assert env.options["noise"] == 0.0  # nothing changed, still usable
    env.step(np.zeros(3, np.float32))


def test_max_episode_steps_per_episode_is_applied_under_gym_make():
    env = gym.make(ENV_ID)
    env.reset(seed=0, options={"max_episode_steps": 5})
    steps = 0
    truncated = False
    while not truncated:
        *_, truncated, _ = env.step(np.zeros(3, np.float32))
        steps += 1
        assert steps <= 5
    assert steps == 5
    # It stays in effect for the next episode, as every option does.
    env.reset(seed=1)
    assert env.unwrapped.options["max_episode_steps"] == 5
    # Beyond the wrapper's limit it cannot be applied: refused, naming both limits.
    with pytest.raises(ValueError, match=r"max_episode_steps = 2000.*\[1, 1200\]"):
        env.reset(options={"max_episode_steps": 2000})


def test_sb3_set_options_takes_effect_or_is_refused():
    venv = LatticeWeldVecEnv(ENV_ID, num_envs=2, num_threads=1)
    venv.set_options({"noise": 3.0})
    venv.reset()
    assert venv.get_attr("noise") == [3.0, 3.0]
    venv.set_options([{"noise": 1.0}, {}])
    assert venv.get_attr("noise") == [1.0, 3.0]
    with pytest.raises(ValueError, match="nope"):
        venv.set_options({"nope": 1.0})
    with pytest.raises(ValueError, match="noise"):
        venv.env_method("reset", options={"noise": float("nan")})
    venv.env_method("reset", indices=[1], options={"noise": 2.0})
    assert venv.get_attr("noise") == [1.0, 2.0]


def test_foreign_and_corrupted_snapshots_are_refused():
    corner = lw.CoreEnv("corner_turn_v2")
    corner.reset(0)
    cell = lw.CoreEnv("lattice_cell")
    with pytest.raises(ValueError, match="belongs to another one"):
        cell.restore(corner.snapshot())
    straight = lw.CoreEnv("straight_seam")
    straight.reset(0)
    with pytest.raises(ValueError, match="belongs to another one"):
        corner.restore(straight.snapshot())
    batch = lw.BatchEnv("corner_turn_v2", 2, 1, "next_step")
    cells = lw.BatchEnv("lattice_cell", 2, 1, "next_step")
    with pytest.raises(ValueError, match="belongs to another one"):
        batch.restore(cells.snapshots())
    snap = bytearray(corner.snapshot())
    snap[20] ^= 0x01
    with pytest.raises(ValueError, match="corrupted"):
        corner.restore(bytes(snap))
    with pytest.raises(TypeError):
        corner.restore(np.zeros(4))  # type: ignore[arg-type]
    _, reward, *_ = corner.step(np.zeros(3, np.float32))
    assert np.isfinite(reward)


def test_env_method_reaches_only_valid_envs_of_an_open_vecenv():
    venv = LatticeWeldVecEnv(ENV_ID, num_envs=2, num_threads=1)
    venv.reset()
    with pytest.raises(ValueError, match="indices"):
        venv.env_method("reset", indices=-1)
    with pytest.raises(ValueError, match="indices"):
        venv.get_attr("noise", indices=[2])
    venv.close()
    with pytest.raises(RuntimeError, match="closed"):
        venv.env_method("reset")
    with pytest.raises(RuntimeError, match="closed"):
        venv.get_attr("noise")


@pytest.mark.parametrize("bad", [-1, 1.5, "1", True, 2**64])
def test_seeds_are_non_negative_integers_everywhere(bad):
    env = lw.CornerTurnEnv()
    with pytest.raises((ValueError, TypeError), match="seed"):
        env.reset(seed=bad)
    venv = lw.CornerTurnVectorEnv(num_envs=3, num_threads=1)
    with pytest.raises((ValueError, TypeError), match="seed"):
        venv.reset(seed=[bad, 0, 1])
    sb3 = LatticeWeldVecEnv(ENV_ID, num_envs=2, num_threads=1)
    with pytest.raises((ValueError, TypeError), match="seed"):
        sb3.seed(bad)
    with pytest.raises((ValueError, TypeError), match="seed"):
        sb3.env_method("reset", seed=bad)
    # Everything stays usable.
    env.reset(seed=0)
    venv.reset(seed=[0, 1, 2])
    sb3.seed(3)
    sb3.reset()


def _first_end(venv, actions):
    for _ in range(2000):
        _, _, terminated, truncated, info = venv.step(actions)
        if (terminated | truncated).any():
            return info
    raise AssertionError("no episode ended")


def test_vector_episode_metrics_have_the_single_envs_keys():
    single = lw.CornerTurnEnv(max_episode_steps=3)
    single.reset(seed=0)
    for _ in range(3):
        *_, info = single.step(np.zeros(3, np.float32))
    venv = lw.CornerTurnVectorEnv(num_envs=2, num_threads=1, max_episode_steps=3)
    venv.reset(seed=0)
    info = _first_end(venv, np.zeros((2, 3), np.float32))
    keys = {k for k in info["episode_metrics"] if not k.startswith("_")}
    assert "termination_reason" in single.episode_metrics()
    assert keys == set(single.episode_metrics())
    assert info["episode_metrics"]["termination_reason"][0] == "time_limit"
    sb3 = LatticeWeldVecEnv(ENV_ID, num_envs=2, num_threads=1, max_episode_steps=3)
    sb3.reset()
    for _ in range(3):
        _, _, dones, infos = sb3.step(np.zeros((2, 3), np.float32))
    assert dones.all() and infos[0]["episode_metrics"]["termination_reason"] == "time_limit"


def test_the_option_log_keeps_the_latest_value_per_option():
    env = lw.CornerTurnEnv()
    for k in range(2000):
        env.reset(seed=k % 7, options={"noise": (k % 5) / 4, "v_ref": 0.006 + (k % 3) * 1e-3})
    env.set_options(noise_range=(0.0, 1.0))
    assert len(env._option_log) <= 3
    clone = pickle.loads(pickle.dumps(env))
    assert len(pickle.dumps(env)) < 20_000
    a = np.full(3, 0.1, np.float32)
    np.testing.assert_array_equal(env.step(a)[0], clone.step(a)[0])
    np.testing.assert_array_equal(env.reset(seed=9)[0], clone.reset(seed=9)[0])
    venv = lw.CornerTurnVectorEnv(num_envs=2, num_threads=1)
    for k in range(500):
        venv.set_options(indices=k % 2, noise=k / 500)
    assert all(len(log) == 1 for log in venv._option_log)
    back = pickle.loads(pickle.dumps(venv))
    np.testing.assert_array_equal(venv.reset(seed=4)[0], back.reset(seed=4)[0])


def test_a_second_thread_gets_the_documented_message_on_every_entry_point():
    # v0: zero actions keep its episode going (v3's would end out of the speed band).
    env = lw.CornerTurnEnv(task="corner_turn", max_episode_steps=100_000)
    env.reset(seed=0)
    core = env._core
    stop = threading.Event()

    def stepping():
        a = np.zeros(3, np.float32)
        while not stop.is_set():
            core.step(a)

    worker = threading.Thread(target=stepping)
    worker.start()
    calls = {
        "set_options": lambda: core.set_options(noise=1.0),
        "snapshot": lambda: core.snapshot(),
        "deepcopy": lambda: copy.deepcopy(core),
        "episode_metrics": lambda: core.episode_metrics(),
    }
    try:
        seen = {name: set() for name in calls}
        for _ in range(3000):
            for name, call in calls.items():
                try:
                    call()
                except RuntimeError as e:
                    seen[name].add(str(e))
        messages = set().union(*seen.values())
        assert messages, "never raced: the test did not exercise the guard"
        assert all("in use by another thread" in m for m in messages), messages
    finally:
        stop.set()
        worker.join()


@pytest.mark.parametrize(
    ("make", "says"),
    [
        (lambda: lw.CornerTurnEnv(turn_offset=0.2652), r"turn_offset = 0.2652.*\[0.160000, 0.265165\]"),
        (lambda: lw.CornerTurnEnv(turn_offset=0.265166), r"0.265165"),
        (lambda: lw.CornerTurnVectorEnv(num_envs="4"), r"num_envs = '4' \(str\).*an int"),
        (lambda: lw.CornerTurnEnv(max_episode_steps=True), r"max_episode_steps = True \(bool\)"),
        (lambda: lw.CornerTurnEnv().reset(options={"reset_mask": [True]}), r"reset_mask.*vector-env option"),
        (lambda: lw.CornerTurnEnv(v_ref=1e300), r"v_ref = 1e300: valid range is \(0, 0.05\]"),
        (lambda: lw.CornerTurnEnv(params={"m_c": 1.7e308}, mismatch=0.5), r"params.m_c = 1.7e308"),
        (lambda: lw.PaperPolicy("LatticeWeld/CornerTurn-v0").predict(np.full(10, 1e300)), r"exceeds float32"),
        (lambda: lw.PaperPolicy("LatticeWeld/CornerTurn-v0").predict(np.zeros((0, 10))), r"empty batch"),
        (lambda: LatticeWeldVecEnv(ENV_ID, num_envs=1).set_attr(123, 1), r"attr_name = 123 \(int\)"),
        (lambda: LatticeWeldVecEnv(ENV_ID, num_envs=1).set_attr("noise", {"x_s": 1e-4}), r"noise.<channel>"),
    ],
)
def test_messages_name_the_parameter_the_value_and_the_valid_range(make, says):
    with pytest.raises((ValueError, TypeError), match=says):
        make()


def test_the_documented_bounds_are_the_ones_applied():
    # docs/envs.md prints the feasible turning offsets as the error message does.
    docs = (Path(__file__).parents[1] / "docs" / "envs.md").read_text()
    assert "[0.160000, 0.265165] m" in docs
    lw.CornerTurnEnv(turn_offset=0.265165)
    lw.CornerTurnEnv(turn_offset=0.16)
    lw.CornerTurnEnv(seam_lost_bound=0.08)  # the options table's closed bound
    lw.CornerTurnEnv(v_ref_range=np.array([0.006, 0.009]))  # numpy pairs are pairs
    venv = lw.CornerTurnVectorEnv(num_envs=2, num_threads=1)
    with pytest.raises(RuntimeError, match=r"call reset\(\) before step\(\)"):
        venv.step(np.zeros((2, 3), np.float32))


def test_a_policy_names_the_version_an_observation_belongs_to():
    with pytest.raises(ValueError, match=r"got \(13,\).*LatticeWeld/CornerTurn-v1.*PaperPolicy\(env\)"):
        lw.PaperPolicy().predict(np.zeros(13, np.float32))
