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
