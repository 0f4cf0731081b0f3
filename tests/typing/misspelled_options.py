"""Misspellings that ``mypy --strict`` must reject (``tests/test_typing.py``): every line
marked ``# rejected`` has to carry an error, and no other line may."""

from __future__ import annotations

import latticeweld as lw
import numpy as np

env = lw.CornerTurnEnv(task="corner_turn_v9")  # rejected
env = lw.CornerTurnEnv(action_mode="torq")  # rejected
env = lw.CornerTurnEnv(nosie=1.0)  # rejected
env = lw.CornerTurnEnv(v_ref="fast")  # rejected
env = lw.CornerTurnEnv()
env.reset(options={"nosie": 1.0})  # rejected
env.reset(options={"action_mode": "torque"})  # rejected
env.set_options(turn_ofset=0.2)  # rejected
venv = lw.CornerTurnVectorEnv(num_envs=2, sampling="per_step")  # rejected
venv.reset(options={"reset_mask": [True, False], "v_reff": 0.01})  # rejected
venv.step(np.zeros((2, 3), np.float32))
