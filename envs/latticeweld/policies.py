"""The analytic controllers as policies with stable-baselines3's ``predict`` signature.

They act on the env's observation only (the robot's measurements), through the same action
space as a learned policy; the control law runs in Rust, batched across threads.
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np

from . import _core
from .spec import LATEST_CORNER_ID, TASKS, task_of
from .types import TaskName, Variant

__all__ = ["AnalyticPolicy", "MpcPolicy", "PaperPolicy", "TunedPolicy"]


def as_batch(observation: Any, obs_dim: int) -> tuple[np.ndarray, bool]:
    """A contiguous float32 (N, obs_dim) batch of one observation or a batch, and whether it
    was one; anything else is a ValueError naming the expected shapes."""
    if isinstance(observation, dict):
        raise ValueError("invalid observation: latticeweld observations are arrays, not dicts")
    raw = np.asarray(observation)
    d = obs_dim
    if raw.shape != (d,) and not (raw.ndim == 2 and raw.shape[1] == d):
        got = raw.shape[-1] if raw.ndim in (1, 2) else None
        versions = [t.id for t in TASKS if t.obs_dim == got]
        hint = (
            f": a {got}-channel observation is that of {versions}; build the policy with that env "
            "(e.g. PaperPolicy(env)) or its id, as the policy's observation is its env's"
            if versions
            else ""
        )
        raise ValueError(f"invalid observation: expected shape ({d},) or (N, {d}), got {raw.shape}{hint}")
    if raw.ndim == 2 and raw.shape[0] == 0:
        raise ValueError(f"invalid observation: an empty batch (shape {raw.shape}); give at least one row")
    if raw.dtype.kind not in "fiub":
        raise ValueError(f"invalid observation: expected numbers, got dtype {raw.dtype}")
    if raw.dtype != np.float32:
        wide = raw.astype(np.float64)
        beyond = np.isfinite(wide) & (np.abs(wide) > np.finfo(np.float32).max)
        if beyond.any():
            k = int(np.flatnonzero(beyond.reshape(-1))[0])
            raise ValueError(
                f"invalid observation[{k % d}] = {float(wide.reshape(-1)[k])!r}: "
                "exceeds float32's range (observations are float32)"
            )
    obs = raw.astype(np.float32, copy=False)
    return np.ascontiguousarray(obs.reshape(-1, d)), obs.ndim == 1


class AnalyticPolicy:
    """An analytic controller (``variant="paper"``, ``"tuned"`` or ``"tuned_band"``) as an
    SB3-style policy.

    Args:
        variant: ``"paper"`` (the paper's laws and Table 2 gains, with documented sign fixes),
            ``"tuned"`` (geometric slider feed-forward, measured turning radius, faster loops)
            or ``"tuned_band"`` (tuned with the constant-weld-speed turning law and a parabolic
            slider blend through the apex).
        env: an env id, task name, or env instance; its keyword arguments (action mode,
            limits, control period, nominal parameters) configure the policy so that its
            actions mean what the env expects.
        **config: extra env keyword arguments (when ``env`` is an id).

    ``predict(obs)`` accepts one observation (obs_dim,) or a batch (N, obs_dim). The controller has
    internal state (integrator, previous errors, phase); pass ``episode_start`` (as SB3's
    ``evaluate_policy`` does) or call :meth:`reset` at each new episode.
    """

    def __init__(self, variant: Variant = "paper", env: Any = LATEST_CORNER_ID, **config: Any):
        if variant not in _core.VARIANTS:
            raise ValueError(
                f"invalid variant = {variant!r}: valid values are "
                + ", ".join(repr(v) for v in _core.VARIANTS)
            )
        task, env_config = task_of(env)
        env_config.update(config)
        env_config.pop("max_episode_steps", None)
        self.variant = variant
        self.task = task.name
        self.obs_dim = task.obs_dim
        self.config = env_config
        self._batch: _core.BatchPolicy | None = None
        self._n = 0

    def bind(self, env: Any) -> AnalyticPolicy:
        """The same controller configured for another env (its action mode, limits, period)."""
        return AnalyticPolicy(self.variant, env)

    def reset(self) -> None:
        """Forget the controllers' internal state (start of new episodes)."""
        self._batch = None
        self._n = 0

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Actions for one observation or a batch (SB3's ``PolicyPredictor`` protocol).
        Analytic controllers are deterministic and hold no recurrent state."""
        batch, single = as_batch(observation, self.obs_dim)
        n = batch.shape[0]
        starts = None if episode_start is None else np.asarray(episode_start, dtype=bool).reshape(-1).tolist()
        if self._batch is None or self._n != n:
            self._batch = _core.BatchPolicy(
                self.variant, cast(TaskName, self.task), n, 1 if n < 64 else None, **self.config
            )
            self._n = n
            starts = None
        actions = self._batch.predict(batch, starts)
        return (actions[0] if single else actions), None

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        return self.predict(observation)[0]


class PaperPolicy(AnalyticPolicy):
    """The paper's controllers: ``AnalyticPolicy("paper", env)``."""

    def __init__(self, env: Any = LATEST_CORNER_ID, **config: Any):
        super().__init__("paper", env, **config)


class TunedPolicy(AnalyticPolicy):
    """The tuned analytic baseline: ``AnalyticPolicy("tuned", env)``."""

    def __init__(self, env: Any = LATEST_CORNER_ID, **config: Any):
        super().__init__("tuned", env, **config)


class MpcPolicy:
    """The nonlinear model-predictive controller (PANOC, in Rust) as an SB3-style policy.

    Args:
        env: an env id, task name, or env instance (a CornerTurn task); its keyword arguments
            (action mode, limits, control period, nominal parameters) configure the policy.
            The oracle needs the env itself: pass the instance, or call :meth:`bind`.
        oracle: plan from the env's true state instead of the robot's measurements. An upper
            reference only, never a fair competitor: it reads what no sensor gives.
        settings: MPC settings by name (``latticeweld.spec.MPC_SETTINGS``: horizon, weights,
            solver limits); unknown names and values out of range raise ``ValueError``.
        **config: extra env keyword arguments (when ``env`` is an id).

    ``predict(obs)`` takes one observation or a batch (N, obs_dim), as SB3's
    ``PolicyPredictor``; pass ``episode_start`` at each new episode. The model is always the
    nominal robot (the env's ``params`` and defaults), never an episode's perturbed plant.
    :meth:`stats` gives the solver's counts per env (solves, fallbacks, unconverged) and
    every solve's wall time.
    """

    def __init__(
        self,
        env: Any = LATEST_CORNER_ID,
        oracle: bool = False,
        settings: dict[str, float] | None = None,
        **config: Any,
    ):
        task, env_config = task_of(env)
        env_config.update(config)
        env_config.pop("max_episode_steps", None)
        self.variant = "mpc_oracle" if oracle else "mpc"
        self.oracle = bool(oracle)
        self.task = task.name
        self.obs_dim = task.obs_dim
        self.config = env_config
        self.settings = dict(settings or {})
        self._env = None if isinstance(env, str) else getattr(env, "unwrapped", env)
        self._batch: _core.MpcPolicy | None = None
        self._n = 0
        # Build one policy now, so that bad settings or an unsupported task fail here.
        self._make(1)

    def _make(self, n: int) -> _core.MpcPolicy:
        return _core.MpcPolicy(
            self.variant, cast(TaskName, self.task), n, 1 if n < 64 else None, self.settings, **self.config
        )

    def bind(self, env: Any) -> MpcPolicy:
        """The same MPC (variant and settings) configured for another env, bound to it."""
        return MpcPolicy(env, self.oracle, self.settings)

    def reset(self) -> None:
        """Forget the plans and estimates (start of new episodes); the counts restart too."""
        self._batch = None
        self._n = 0

    def stats(self) -> dict[str, np.ndarray]:
        """Per env since the last (re)build: ``solves``, ``fallbacks``, ``unconverged`` and
        ``iterations``; and ``solve_us``, the wall time of every solve (µs)."""
        if self._batch is None:
            raise RuntimeError("no solves yet: call predict first")
        return self._batch.stats()

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """Actions for one observation or a batch (SB3's ``PolicyPredictor`` protocol)."""
        batch, single = as_batch(observation, self.obs_dim)
        n = batch.shape[0]
        starts = None if episode_start is None else np.asarray(episode_start, dtype=bool).reshape(-1).tolist()
        if self._batch is None or self._n != n:
            self._batch = self._make(n)
            self._n = n
            starts = None
        if self.oracle:
            core = getattr(self._env, "_core", None)
            if core is None:
                raise ValueError(
                    "invalid env: mpc_oracle reads the true state, so it needs the env instance: "
                    "MpcPolicy(env, oracle=True) or policy.bind(env)"
                )
            actions = self._batch.predict_true(core, starts)
        else:
            actions = self._batch.predict(batch, starts)
        return (actions[0] if single else actions), None

    def record_applied(self, actions: np.ndarray) -> None:
        """Records the actions actually applied to the observations of the last
        :meth:`predict` (N, 3), when another controller acted on them (a DAgger learner): the
        measured MPC's observer (wheel-speed filter, delay prediction) and its input-change
        term then follow the robot's real commands. Recording its own actions changes
        nothing. Measured variant in computed-torque action mode only."""
        if self.oracle:
            raise ValueError(
                "invalid variant: mpc_oracle reads the true state; it has no observer to record into"
            )
        if self._batch is None:
            raise RuntimeError("no observations yet: call predict first")
        acts = np.ascontiguousarray(np.asarray(actions, dtype=np.float32))
        self._batch.record_applied(acts[None] if acts.ndim == 1 else acts)

    def predict_active(
        self, observation: np.ndarray, episode_start: np.ndarray, active: np.ndarray
    ) -> np.ndarray:
        """Actions for a batch (N, obs_dim) where only the envs ``active`` marks act (the
        others get 0 and keep their plans and estimates); ``episode_start`` resets first. A
        supervisor that uses the MPC as its corner skill calls this while turning only."""
        if self.oracle:
            raise ValueError("invalid variant: predict_active is for the measured MPC, not mpc_oracle")
        obs = np.ascontiguousarray(np.asarray(observation, dtype=np.float32))
        if obs.ndim != 2 or obs.shape[1] != self.obs_dim:
            raise ValueError(f"invalid observation: expected shape (N, {self.obs_dim}), got {obs.shape}")
        n = obs.shape[0]
        if self._batch is None or self._n != n:
            self._batch = self._make(n)
            self._n = n
        starts = np.asarray(episode_start, dtype=bool).reshape(-1).tolist()
        mask = np.asarray(active, dtype=bool).reshape(-1).tolist()
        return self._batch.predict(obs, starts, mask)

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        return self.predict(observation)[0]
