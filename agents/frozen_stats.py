"""Observation statistics that training does not update (SB3's VecNormalize ``obs_rms``)."""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.running_mean_std import RunningMeanStd


class FrozenRunningMeanStd(RunningMeanStd):
    """A policy fine-tuned from another reads its observations normalised as that one was
    trained on: VecNormalize would move the statistics, and the initial policy's inputs with
    them. Reward statistics stay VecNormalize's own."""

    def __init__(self, mean: np.ndarray, var: np.ndarray, count: float = 1.0):
        super().__init__(shape=np.shape(mean))
        self.mean = np.asarray(mean, np.float64).copy()
        self.var = np.asarray(var, np.float64).copy()
        self.count = float(count)

    def update(self, arr: np.ndarray) -> None:
        pass

    def update_from_moments(self, batch_mean: np.ndarray, batch_var: np.ndarray, batch_count: float) -> None:
        pass

    def copy(self) -> FrozenRunningMeanStd:
        return FrozenRunningMeanStd(self.mean, self.var, self.count)
