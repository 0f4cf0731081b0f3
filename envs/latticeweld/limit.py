"""The wrapper ``gym.make`` adds around every latticeweld env: it tells the env the step
limit of the ``TimeLimit`` inside it, so that the env ends the episode at that step itself,
with its episode metrics in ``info`` (a ``TimeLimit`` alone truncates without them).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from gymnasium.wrappers import TimeLimit

__all__ = ["TimeLimitToEnv"]


class TimeLimitToEnv(gym.Wrapper[Any, Any, Any, Any], gym.utils.RecordConstructorArgs):
    """Reads the smallest ``TimeLimit`` limit among the wrappers it wraps and hands it to
    the latticeweld env at their core; without a ``TimeLimit`` it changes nothing."""

    def __init__(self, env: gym.Env[Any, Any]):
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.Wrapper.__init__(self, env)
        limit: int | None = None
        inner: Any = env
        while isinstance(inner, gym.Wrapper):
            if isinstance(inner, TimeLimit):
                k = int(inner._max_episode_steps)
                limit = k if limit is None else min(limit, k)
            inner = inner.env
        base = env.unwrapped
        if not hasattr(base, "_wrapper_limit"):
            raise TypeError(f"TimeLimitToEnv wraps latticeweld envs, not {type(base).__name__}")
        base._wrapper_limit = limit
