"""SAC's MlpPolicy with a mean head a PPO actor copies into exactly.

SAC squashes its Gaussian through tanh: its deterministic action is tanh(mean). A PPO
Gaussian's deterministic action is its linear head clipped to the action box. Here the
mean head is that linear head followed by atanh of its output clamped just inside (−1, 1),
so that tanh(mean) is the clamped linear output: a PPO actor's layers and head, copied in,
act as the PPO policy does (to float32 rounding). The algorithm is SAC's own: only the
parametrisation of the Gaussian's mean changes. Imported by name when such a run is loaded.
"""

from __future__ import annotations

from typing import Any

import torch as th
from stable_baselines3.sac.policies import Actor, SACPolicy
from torch import nn

#: The clamp inside (−1, 1): atanh(±LIMIT) ≈ ±7.25, which float32's tanh maps back to ±LIMIT.
LIMIT = 1.0 - 1e-6


class InverseTanh(nn.Module):
    """atanh of the input clamped to [−LIMIT, LIMIT]."""

    def forward(self, x: th.Tensor) -> th.Tensor:
        return th.atanh(x.clamp(-LIMIT, LIMIT))


class ClippedMeanActor(Actor):
    """SB3's SAC Actor whose ``mu`` is ``Sequential(Linear, InverseTanh)``."""

    def __init__(self, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        if self.use_sde:
            raise ValueError("invalid use_sde = True: the clipped-mean actor has no gSDE head")
        self.mu = nn.Sequential(self.mu, InverseTanh())


class ClippedMeanSACPolicy(SACPolicy):
    """SAC's MlpPolicy with :class:`ClippedMeanActor` as its actor."""

    def make_actor(self, features_extractor: Any = None) -> Actor:
        actor_kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        return ClippedMeanActor(**actor_kwargs).to(self.device)
