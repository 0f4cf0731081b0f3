"""A user's script that ``mypy --strict`` accepts (``tests/test_typing.py``): the envs'
methods have real return types, and options, tasks and modes are checked by name."""

from __future__ import annotations

from typing import Any, assert_type

import latticeweld as lw
import numpy as np
from latticeweld.sb3 import LatticeWeldVecEnv
from latticeweld.types import EpisodeOptions
from stable_baselines3.common.vec_env.base_vec_env import VecEnvObs, VecEnvStepReturn


def main() -> None:
    env = lw.CornerTurnEnv(task="corner_turn_v3", action_mode="computed_torque", noise_range=(0.0, 0.5))
    assert_type(
        env.reset(seed=0, options={"v_ref": 0.006, "turn_offset": 0.2}), tuple[np.ndarray, dict[str, Any]]
    )
    step = env.step(np.zeros(3, np.float32))
    assert_type(step, tuple[np.ndarray, float, bool, bool, dict[str, Any]])
    options: EpisodeOptions = {"noise": {"x_s": 0.5}, "mismatch_range": (0.0, 0.2)}
    env.set_options(**options)
    frame = lw.CornerTurnEnv(render_mode="rgb_array").render()
    assert_type(frame, np.ndarray | None)

    venv = lw.CornerTurnVectorEnv(num_envs=2, task="corner_turn_v2")
    venv.reset(seed=0, options={"reset_mask": [True, False], "v_ref": 0.008})
    out = venv.step(np.zeros((2, 3), np.float32))
    assert_type(out, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]])

    sb3 = LatticeWeldVecEnv("LatticeWeld/CornerTurn-v2", num_envs=2)
    assert_type(sb3.reset(), VecEnvObs)
    sb3.step_async(np.zeros((2, 3), np.float32))
    assert_type(sb3.step_wait(), VecEnvStepReturn)


if __name__ == "__main__":
    main()
