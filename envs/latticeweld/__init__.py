"""latticeweld: the Jeon-Kim-Park lattice-welding mobile robot (KSME Int. J. 16(1), 2002) as
Gymnasium environments, with a Rust core.

Importing the package registers ``LatticeWeld/CornerTurn-v0`` and ``LatticeWeld/StraightSeam-v0``.
"""

from __future__ import annotations

import gymnasium

from ._core import (
    ACT_DIM,
    OBS_DIM,
    OBS_NAMES,
    BatchEnv,
    BatchPolicy,
    Cell,
    CoreEnv,
    Robot,
    RobotParams,
    __version__,
    paper_simulation,
)
from ._core import AnalyticPolicy as _CoreAnalyticPolicy
from .envs import CornerTurnEnv, LatticeWeldEnv, StraightSeamEnv
from .policies import AnalyticPolicy, PaperPolicy, TunedPolicy
from .vector import CornerTurnVectorEnv, LatticeWeldVectorEnv, StraightSeamVectorEnv

__all__ = [
    "ACT_DIM",
    "OBS_DIM",
    "OBS_NAMES",
    "AnalyticPolicy",
    "BatchEnv",
    "BatchPolicy",
    "Cell",
    "CoreEnv",
    "CornerTurnEnv",
    "CornerTurnVectorEnv",
    "LatticeWeldEnv",
    "LatticeWeldVectorEnv",
    "PaperPolicy",
    "Robot",
    "RobotParams",
    "StraightSeamEnv",
    "StraightSeamVectorEnv",
    "TunedPolicy",
    "__version__",
    "paper_simulation",
]

del _CoreAnalyticPolicy

_ENVS = {
    "LatticeWeld/CornerTurn-v0": ("CornerTurnEnv", "CornerTurnVectorEnv", 1200),
    "LatticeWeld/StraightSeam-v0": ("StraightSeamEnv", "StraightSeamVectorEnv", 800),
}
for _id, (_env, _vec, _steps) in _ENVS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(
            id=_id,
            entry_point=f"latticeweld.envs:{_env}",
            vector_entry_point=f"latticeweld.vector:{_vec}",
            max_episode_steps=_steps,
            # The env truncates itself at the same step, so its info carries the metrics.
            kwargs={"max_episode_steps": _steps},
        )
