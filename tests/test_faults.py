"""Regression tests of the faults found by fuzzing: each once crashed, hung or misled."""

import gymnasium as gym
import latticeweld as lw
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode


def test_paper_simulation_with_a_tiny_dt_is_refused_not_an_abort():
    with pytest.raises(ValueError, match="dt"):
        lw.paper_simulation("straight", dt=1e-9, duration=3600)


@pytest.mark.parametrize("field", ["m_c", "i_w"])
def test_mismatch_that_would_overflow_a_parameter_is_refused_at_construction(field):
    with pytest.raises(ValueError, match="mismatch"):
        lw.CornerTurnEnv(params={field: 1.7e308}, mismatch=0.5)
    with pytest.raises(ValueError, match="mismatch"):
        lw.CornerTurnVectorEnv(num_envs=2, params={field: 1.7e308}, mismatch=0.5)


def test_stepping_envs_that_were_never_reset_steps_nothing():
    venv = lw.CornerTurnVectorEnv(num_envs=4, autoreset_mode=AutoresetMode.DISABLED)
    venv.reset(seed=0, options={"reset_mask": [True, True, False, False]})
    before = [venv.env_state(i).copy() for i in range(2)]
    with pytest.raises(RuntimeError, match="env 2 has never been reset"):
        venv.step(np.zeros((4, 3), np.float32))
    for i in range(2):
        np.testing.assert_array_equal(before[i], venv.env_state(i))


def test_a_tiny_physics_dt_is_refused_before_a_step_can_hang():
    with pytest.raises(ValueError, match="physics_dt"):
        lw.CornerTurnEnv(physics_dt=1e-9, control_dt=1.0)


def test_friction_in_params_is_refused_not_silently_overwritten():
    with pytest.raises(ValueError, match="top-level option wheel_friction"):
        lw.CornerTurnEnv(params={"wheel_friction": 5.0})


def test_out_of_float32_range_actions_are_clipped_and_non_numeric_ones_refused():
    env = gym.make("LatticeWeld/CornerTurn-v1").unwrapped
    env.reset(seed=0)
    env.step(np.array([1e39, 0.0, 0.0]))  # finite: clipped like any out-of-range value
    assert env._core.env_spec.obs_dim == 13
    for bad in (["a", "b", "c"], np.array([1 + 2j, 0, 0]), np.array([None, 0, 0], dtype=object)):
        state = env.state.copy()
        with pytest.raises(ValueError, match="action"):
            env.step(bad)
        np.testing.assert_array_equal(state, env.state)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([np.inf, 0.0, 0.0]))


@pytest.mark.parametrize("value", [-1, 1.5, "4", True])
def test_bad_num_envs_names_the_parameter(value):
    with pytest.raises(ValueError, match="num_envs"):
        lw.CornerTurnVectorEnv(num_envs=value)


@pytest.mark.parametrize("make", ["vector", "sb3"])
def test_vector_envs_pickle_bit_identically(make):
    import pickle

    if make == "vector":
        venv = lw.CornerTurnVectorEnv(num_envs=3, task="corner_turn_v1", noise=1.0)
        venv.reset(seed=4)

        def step(v, a):
            return v.step(a)[0]
    else:
        from latticeweld.sb3 import LatticeWeldVecEnv

        venv = LatticeWeldVecEnv("LatticeWeld/CornerTurn-v1", num_envs=3, noise=1.0)
        venv.seed(4)
        venv.reset()

        def step(v, a):
            v.step_async(a)
            return v.step_wait()[0]

    a = np.full((3, 3), 0.05, np.float32)
    for _ in range(5):
        step(venv, a)
    clone = pickle.loads(pickle.dumps(venv))
    for _ in range(20):
        np.testing.assert_array_equal(step(venv, a), step(clone, a))


def test_restore_refuses_a_corrupted_snapshot_and_policies_non_finite_observations():
    env = lw.CornerTurnEnv()
    env.reset(seed=0)
    snap = bytearray(env._core.snapshot())
    snap[40] ^= 0xFF
    with pytest.raises(ValueError, match="corrupted"):
        env._core.restore(bytes(snap))
    env.step(np.zeros(3, np.float32))  # still usable
    policy = lw.PaperPolicy(env)
    obs = np.zeros(env.observation_space.shape, np.float32)
    obs[3] = np.inf
    with pytest.raises(ValueError, match=r"observation\[3\]"):
        policy.predict(obs)


def test_close_releases_the_worker_threads():
    import os

    def threads() -> int:
        return len(os.listdir("/proc/self/task"))

    import time

    before = threads()
    kept = []
    for _ in range(10):
        venv = lw.CornerTurnVectorEnv(num_envs=2, num_threads=4)
        venv.reset(seed=0)
        venv.close()
        kept.append(venv)  # still referenced: only close() can have released the threads
    deadline = time.monotonic() + 5.0  # rayon's threads exit asynchronously after the drop
    while threads() > before + 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert threads() <= before + 2, (before, threads())


def test_cli_out_errors_are_one_line_and_non_zero(tmp_path, capsys):
    from latticeweld.cli import main

    a_file = tmp_path / "file"
    a_file.write_text("x")
    for out in (a_file, a_file / "under"):
        assert main(["paper", "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("latticeweld paper: cannot write to --out") and "\n" not in err
    with pytest.raises(SystemExit) as exc:
        main(["paper", "--out", ""])
    assert exc.value.code == 2


def test_sb3_env_method_reset_seeds_each_env_with_the_given_seed():
    from latticeweld.sb3 import LatticeWeldVecEnv

    venv = LatticeWeldVecEnv("LatticeWeld/CornerTurn-v1", num_envs=3)
    venv.reset()
    obs1 = venv.env_method("reset", seed=3, indices=[1])[0]
    single = gym.make("LatticeWeld/CornerTurn-v1").unwrapped
    np.testing.assert_array_equal(obs1, single.reset(seed=3)[0])
