"""latticeweld: the Jeon-Kim-Park lattice-welding mobile robot (KSME Int. J. 16(1), 2002) as
Gymnasium environments, with a Rust core.

Importing the package registers every task of the core's table (``latticeweld.spec.TASKS``):
``LatticeWeld/CornerTurn-v0`` to ``-v3``, ``LatticeWeld/StraightSeam-v0`` and
``LatticeWeld/LatticeCell-v0``. The classes build their family's latest version by default.
"""

from __future__ import annotations

import gymnasium

from . import spec
from ._core import (
    ACT_DIM,
    BatchEnv,
    BatchPolicy,
    Cell,
    CoreEnv,
    Robot,
    RobotParams,
    __version__,
    paper_simulation,
)
from .envs import CornerTurnEnv, LatticeCellEnv, LatticeWeldEnv, StraightSeamEnv
from .policies import AnalyticPolicy, MpcPolicy, PaperPolicy, TunedPolicy
from .vector import CornerTurnVectorEnv, LatticeCellVectorEnv, LatticeWeldVectorEnv, StraightSeamVectorEnv

__all__ = [
    "ACT_DIM",
    "AnalyticPolicy",
    "BatchEnv",
    "BatchPolicy",
    "Cell",
    "CoreEnv",
    "CornerTurnEnv",
    "CornerTurnVectorEnv",
    "LatticeCellEnv",
    "LatticeCellVectorEnv",
    "LatticeWeldEnv",
    "LatticeWeldVectorEnv",
    "MpcPolicy",
    "PaperPolicy",
    "Robot",
    "RobotParams",
    "StraightSeamEnv",
    "StraightSeamVectorEnv",
    "TunedPolicy",
    "__version__",
    "paper_simulation",
    "spec",
]

for _task in spec.TASKS:
    if _task.id not in gymnasium.registry:
        gymnasium.register(
            id=_task.id,
            entry_point=f"latticeweld.envs:{_task.env_class}",
            vector_entry_point=f"latticeweld.vector:{_task.vector_class}",
            max_episode_steps=_task.max_episode_steps,
            # The task's own limit is the same, so the env truncates itself at that step and its
            # info carries the metrics; a user's max_episode_steps keyword is then the user's.
            kwargs={"task": _task.name},
        )
