"""A stable-baselines3 ``VecEnv`` over the native batched env: ``PPO("MlpPolicy", venv)`` works directly."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from typing import Any, cast

import gymnasium
import numpy as np

from . import _core, _episode_end
from ._checks import check_seed
from ._shell import check_render_mode, render_fps, spaces_of
from .spec import EPISODE_OPTIONS, LATEST_CORNER_ID, task_of
from .types import TaskName
from .vector import batch_getstate, batch_setstate, check_actions, env_mask, set_logged_options

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvObs, VecEnvStepReturn
except ImportError as exc:  # pragma: no cover - depends on the install
    raise ImportError("latticeweld.sb3 needs stable-baselines3: pip install latticeweld[agents]") from exc

__all__ = ["LatticeWeldVecEnv"]


class LatticeWeldVecEnv(VecEnv):
    """SB3 ``VecEnv`` stepping N envs in Rust (same-step autoreset, as SB3 expects).

    On done, ``infos[i]`` holds ``terminal_observation``, ``TimeLimit.truncated`` (True when
    the time limit, not a termination, ended the episode, so PPO bootstraps), and the single
    env's end info: ``episode_metrics``, ``termination_reason``, ``termination_code`` and
    ``numerical_blowup``.

    ``set_attr(option, value, indices)`` changes a per-episode option (a curriculum), from
    the next reset of those envs on; ``get_attr(option)`` reads it. ``evaluate_policy`` warns
    that the env is not wrapped in a ``Monitor``: wrap this VecEnv in SB3's ``VecMonitor``.

    Args:
        env: env id (``"LatticeWeld/CornerTurn-v1"``) or core task name.
        num_envs: number of envs; num_threads: worker threads (default: all cores).
        render_mode: ``"rgb_array"`` renders env 0.
        **config: the single env's keyword arguments (``max_episode_steps`` included).
    """

    def __init__(
        self,
        env: str = LATEST_CORNER_ID,
        num_envs: int = 8,
        num_threads: int | None = None,
        render_mode: str | None = None,
        **config: Any,
    ):
        task, base = task_of(env)
        base.update(config)
        check_render_mode(render_mode, ["rgb_array"])
        self._task = task.name
        self._env_class = task.env_class
        self._config = base
        self._core = _core.BatchEnv(cast(TaskName, task.name), num_envs, num_threads, "same_step", **base)
        spec = self._core.env_spec
        self.render_mode = render_mode
        self._option_log: list[dict[str, Any]] = [{} for _ in range(num_envs)]
        self._spec = dataclasses.replace(gymnasium.spec(task.id), kwargs={"task": task.name, **base})
        self._actions: np.ndarray | None = None
        self._closed = False
        self._rng = np.random.default_rng()
        self._renderer: Any = None
        if render_mode is not None:
            self._core.set_keep_bead(0, True)
        super().__init__(self._core.num_envs, *spaces_of(spec))
        # SB3 lists "human" for rgb_array envs (its tiling viewer); this VecEnv renders env 0
        # as an array only.
        self.metadata: dict[str, Any] = {
            "render_modes": ["rgb_array"] if render_mode else [],
            "render_fps": render_fps(spec),
        }

    # -- core VecEnv API ---------------------------------------------------------------
    def reset(self) -> VecEnvObs:
        self._check_open()
        given = list(self._seeds)
        if all(s is None for s in given):
            base = int(self._rng.integers(0, 2**63 - 1))
            seeds = [base + i for i in range(self.num_envs)]
        else:
            seeds = [int(s) if s is not None else int(self._rng.integers(0, 2**63 - 1)) for s in given]
        obs, _info = self._core.reset([s % 2**64 for s in seeds], None)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        if seed is None:
            seed = int(np.random.default_rng().integers(0, 2**31 - 1))
        seed = check_seed(seed)
        self._rng = np.random.default_rng(seed)
        return super().seed(seed)

    def set_options(self, options: list[dict] | dict | None = None) -> None:
        """SB3's per-env reset options, applied to the envs now (from their next reset on, as
        ``reset(options=...)`` does for a single env): an unknown option or an invalid value
        raises ``ValueError`` here, changing nothing. A list gives one dict per env."""
        self._check_open()
        if options is None:
            return
        per_env = [options] * self.num_envs if isinstance(options, dict) else list(options)
        if len(per_env) != self.num_envs or not all(isinstance(o, dict) for o in per_env):
            raise ValueError(f"invalid options: expected a dict or a list of {self.num_envs} dicts")
        for o in per_env:
            self._core.env_copy(0).set_options(**o)  # validate every dict before changing any env
        for i, o in enumerate(per_env):
            if o:
                set_logged_options(self, [j == i for j in range(self.num_envs)], o)

    def step_async(self, actions: np.ndarray) -> None:
        self._check_open()
        self._actions = check_actions(actions, self.num_envs)

    def step_wait(self) -> VecEnvStepReturn:
        self._check_open()
        if self._actions is None:
            raise RuntimeError("step_wait() called without step_async()")
        obs, rewards, terminated, truncated, raw, final_obs, _ = self._core.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i] = {
                "terminal_observation": final_obs[i].copy(),
                "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                **_episode_end.row(raw, int(i)),
            }
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self._closed = True
        self._core.num_threads = 1  # no pool: the worker threads exit now

    def __getstate__(self):
        return batch_getstate(self)

    def __setstate__(self, state):
        batch_setstate(self, state, "same_step")

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("this VecEnv is closed; create a new one")

    # -- attributes and methods --------------------------------------------------------
    def _view(self, i: int):
        from . import envs

        view = getattr(envs, self._env_class)(task=self._task, **self._config)
        view._core = self._core.env_copy(i)
        return view

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """An attribute of each env: ``render_mode``, an option's current value (e.g.
        ``"noise"``; an ``<option>_range`` reads ``None`` while no draw is set), or any
        attribute of a copy of the single env (``spec``, ``state``...)."""
        self._check_open()
        out = []
        for i in self._get_indices(indices):
            if attr_name == "render_mode":
                out.append(self.render_mode)
            elif attr_name == "spec":
                out.append(self._spec)
            else:
                view = self._view(i)
                options = view.options
                if attr_name in options:
                    out.append(options[attr_name])
                elif attr_name in EPISODE_OPTIONS:  # an `<option>_range` with no draw set
                    out.append(None)
                else:
                    out.append(getattr(view, attr_name))
        return out

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Sets a per-episode option (``latticeweld.spec.EPISODE_OPTIONS``) of the envs in
        ``indices``, from their next reset on: ``venv.set_attr("noise", 1.0)``. Anything
        else raises ``AttributeError``, since the envs live in Rust and would never see it."""
        if not isinstance(attr_name, str):
            raise TypeError(f"invalid attr_name = {attr_name!r} ({type(attr_name).__name__}): expected a str")
        if attr_name == "noise" and isinstance(value, dict):
            raise ValueError(
                "invalid noise = a dict: set_attr sets one option; use set_attr('noise.<channel>', std) "
                "per channel, or a scale set_attr('noise', 1.0)"
            )
        if attr_name not in EPISODE_OPTIONS and not attr_name.startswith("noise."):
            raise AttributeError(
                f"cannot set {attr_name!r} on LatticeWeldVecEnv envs: settable are the per-episode "
                f"options {list(EPISODE_OPTIONS)} and noise.<channel>"
            )
        self._check_open()
        mask = env_mask(None if indices is None else list(self._get_indices(indices)), self.num_envs)
        set_logged_options(self, mask, {attr_name: value})

    def env_method(self, method_name: str, *method_args, indices: Any = None, **method_kwargs) -> list[Any]:
        """Calls a method on env views. ``reset`` resets the real env i (optionally seeded);
        other methods run on a copy of env i, so they can read but not change it. ``reset``
        takes the single env's ``seed`` and ``options``, and nothing else."""
        self._check_open()
        idx = list(self._get_indices(indices))
        if method_name == "reset":
            unknown = set(method_kwargs) - {"seed", "options"}
            if method_args or unknown:
                raise TypeError(f"reset() takes only the keywords seed and options, got {sorted(unknown)}")
            seed = method_kwargs.get("seed")
            mask = [i in idx for i in range(self.num_envs)]
            seeds = None
            if seed is not None:
                # As env_method calls each env's reset with the same arguments: the same seed.
                seeds = [check_seed(seed)] * self.num_envs
            options = method_kwargs.get("options") or {}
            if options:
                set_logged_options(self, mask, dict(options))
            obs, _ = self._core.reset(seeds, mask)
            return [obs[i] for i in idx]
        return [getattr(self._view(i), method_name)(*method_args, **method_kwargs) for i in idx]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            return [None for _ in range(self.num_envs)]
        from .render import TopViewRenderer

        if self._renderer is None:
            self._renderer = TopViewRenderer("rgb_array")
        images: list[np.ndarray | None] = [self._renderer.draw(self._core.env_copy(0))]
        return images + [None for _ in range(self.num_envs - 1)]

    def render(self, mode: str | None = None) -> np.ndarray | None:
        if mode not in (None, "rgb_array"):
            raise ValueError(f"invalid mode = {mode!r}: this VecEnv renders env 0 as an 'rgb_array' only")
        if self.render_mode is None:
            return None
        return self.get_images()[0]

    def _get_indices(self, indices: Any) -> Iterable[int]:
        """The env indices of SB3's ``indices`` (None, an int or a sequence of ints), each in
        [0, num_envs - 1], or ValueError naming ``indices``."""
        mask = env_mask(indices, self.num_envs)
        if mask is None:
            return range(self.num_envs)
        seen = [int(i) for i in ([indices] if isinstance(indices, (int, np.integer)) else indices)]
        return seen
