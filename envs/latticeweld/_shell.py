"""What the single env, the vector env and the SB3 ``VecEnv`` share around their core: the
render-mode and task checks, the spaces and the frame rate, each read from the core."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
from gymnasium import spaces

from . import _core
from .spec import TASK_BY_NAME


def check_render_mode(render_mode: str | None, valid: Sequence[str]) -> None:
    """Refuses a render mode outside ``valid`` (``None``, no rendering, is always valid)."""
    if render_mode is not None and render_mode not in valid:
        listed = ", ".join(["None", *(repr(m) for m in valid)])
        raise ValueError(f"invalid render_mode = {render_mode!r}: valid values are {listed}")


def check_own_task(cls: type, task: str, role: Literal["env_class", "vector_class"]) -> None:
    """Refuses a task whose registered class (its ``role``) is not ``cls``."""
    own = [t.name for t in TASK_BY_NAME.values() if getattr(t, role) == cls.__name__]
    if task not in own:
        raise ValueError(f"invalid task = {task!r}: valid values for {cls.__name__} are {own}")


def spaces_of(spec: _core.EnvSpec) -> tuple[spaces.Box, spaces.Box]:
    """One env's observation space (the core's bounds) and action space ([-1, 1]^3)."""
    observation = spaces.Box(spec.obs_low, spec.obs_high, (spec.obs_dim,), np.float32)
    action = spaces.Box(-1.0, 1.0, (_core.ACT_DIM,), np.float32)
    return observation, action


def render_fps(spec: _core.EnvSpec) -> int:
    """Frames per second of a rendering: one frame per step (control or action period)."""
    return round(1.0 / spec.step_dt)
