"""Native batched Gymnasium ``VectorEnv``: all envs stepped in Rust in one call, GIL released."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, cast

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core, _episode_end
from ._checks import merge_options, replay_options, seeds_for
from ._shell import check_own_task, check_render_mode, render_fps, spaces_of
from .envs import as_float32_actions
from .spec import LATEST_BY_KIND, STEP_INFO_KEYS
from .types import (
    AutoresetModeName,
    EnvOptions,
    EpisodeOptions,
    SectionMetrics,
    TaskName,
    Unpack,
    VectorResetOptions,
)

# Each key with its Gymnasium mask key, built once rather than per step.
_STEP_INFO_KEYS = tuple((k, "_" + k) for k in STEP_INFO_KEYS)

__all__ = [
    "LatticeWeldVectorEnv",
    "CornerTurnVectorEnv",
    "LatticeCellVectorEnv",
    "StraightSeamVectorEnv",
    "check_actions",
    "env_mask",
    "seeds_for",
]

_MODES: dict[AutoresetMode, AutoresetModeName] = {
    AutoresetMode.NEXT_STEP: "next_step",
    AutoresetMode.SAME_STEP: "same_step",
    AutoresetMode.DISABLED: "disabled",
}


def check_actions(actions: Any, num_envs: int) -> np.ndarray:
    """Converts batched actions to C-contiguous float32 (num_envs, 3) or raises ValueError."""
    a = np.asarray(actions)
    if a.dtype.kind not in "fiu":
        raise ValueError(
            f"invalid actions: expected a numeric array of shape ({num_envs}, 3), got dtype {a.dtype}"
        )
    if a.shape != (num_envs, 3):
        raise ValueError(f"invalid actions: expected shape ({num_envs}, 3), got {a.shape}")
    return as_float32_actions(a)


class LatticeWeldVectorEnv(VectorEnv):
    """N lattice-welding envs stepped together in Rust across threads.

    Same dynamics, spaces, reward and episode end as the single env (see
    :class:`latticeweld.envs.CornerTurnEnv`), bit-identical to N single envs given the same
    seeds and actions, whatever ``num_threads``.

    Info: per-step arrays under the single env's keys (with ``_key`` masks). When episodes
    end, ``episode_metrics`` (a dict of arrays, masked per metric), ``termination_reason``
    (strings), ``termination_code`` and ``numerical_blowup``, masked by the envs that ended.

    Args:
        num_envs: number of envs.
        num_threads: worker threads (default: the available cores).
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (default), ``SAME_STEP`` (terminal
            observation in ``info["final_obs"]`` and metrics in ``info["final_info"]``) or
            ``DISABLED`` (reset finished envs with ``reset(options={"reset_mask": mask})``).
            Other ``reset`` options change per-episode options of the envs reset, as
            :meth:`set_options` does.
        render_mode: ``"rgb_array"`` renders env 0.
        task: the task version (e.g. ``"corner_turn_v2"``); the registered ids set it.
        **config: the single env's keyword arguments.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10, "autoreset_mode": AutoresetMode.NEXT_STEP}
    _task = LATEST_BY_KIND["corner_turn"].name

    def __init__(
        self,
        num_envs: int = 1,
        num_threads: int | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        render_mode: str | None = None,
        task: TaskName | None = None,
        **config: Unpack[EnvOptions],
    ):
        mode = AutoresetMode(autoreset_mode) if isinstance(autoreset_mode, str) else autoreset_mode
        if mode not in _MODES:
            raise ValueError(f"invalid autoreset_mode = {autoreset_mode!r}: valid values are {list(_MODES)}")
        check_render_mode(render_mode, type(self).metadata["render_modes"])
        if task is not None:
            if type(self) is not LatticeWeldVectorEnv:
                check_own_task(type(self), task, "vector_class")
            self._task = task
        self._core = _core.BatchEnv(cast(TaskName, self._task), num_envs, num_threads, _MODES[mode], **config)
        spec = self._core.env_spec
        self.num_envs = self._core.num_envs
        self.autoreset_mode = mode
        self.render_mode = render_mode
        self.metadata = {
            **type(self).metadata,
            "autoreset_mode": mode,
            "render_fps": render_fps(spec),
        }
        self.single_observation_space, self.single_action_space = spaces_of(spec)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._config = dict(config)
        self._option_log: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        self._seeded = False
        self._renderer: Any = None
        # One read-only "every env" mask, shared by the per-step info keys: no array per key
        # per step, and nobody can change it under another key.
        self._every_env = np.ones(self.num_envs, dtype=bool)
        self._every_env.flags.writeable = False
        if render_mode is not None:
            self._core.set_keep_bead(0, True)

    @property
    def num_threads(self) -> int:
        return self._core.num_threads

    @num_threads.setter
    def num_threads(self, n: int) -> None:
        self._core.num_threads = n

    def reset(  # type: ignore[override]  # options typed by name (VectorResetOptions)
        self, *, seed: int | list[int] | None = None, options: VectorResetOptions | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        self._check_open()
        seeds = seeds_for(seed, self.num_envs)
        super().reset(seed=seeds[0] if isinstance(seed, (int, np.integer)) and seeds else None)
        given: dict[str, Any] = dict(options or {})
        mask = given.pop("reset_mask", None)
        if seeds is None and not self._seeded:
            base = int(self.np_random.integers(0, 2**63 - 1))
            seeds = seeds_for(base, self.num_envs)
        self._seeded = True
        if mask is not None:
            mask = np.asarray(mask)
            if mask.dtype != bool or mask.shape != (self.num_envs,):
                raise ValueError(
                    f"invalid reset_mask: expected {self.num_envs} booleans, "
                    f"got shape {mask.shape} dtype {mask.dtype}"
                )
            mask = mask.tolist()
        if given:
            self._set_options(mask, given)
        obs, info = self._core.reset(seeds, mask)
        return obs, self._with_masks(info)

    def set_options(
        self, indices: int | Sequence[int] | None = None, **options: Unpack[EpisodeOptions]
    ) -> None:
        """Changes per-episode options (``latticeweld.spec.EPISODE_OPTIONS``) of the envs in
        ``indices`` (all when None) from their next reset on, autoresets included: a
        curriculum calls it between rollouts. ``reset(options=...)`` does the same for the
        envs it resets. Options fixed at construction raise ``ValueError``, changing nothing."""
        self._check_open()
        self._set_options(env_mask(indices, self.num_envs), dict(options))

    def _set_options(self, mask: list[bool] | None, options: dict[str, Any]) -> None:
        set_logged_options(self, mask, options)

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        self._check_open()
        a = check_actions(actions, self.num_envs)
        obs, rewards, terminated, truncated, raw, final_obs, _was_reset = self._core.step(a)
        info = self._with_masks(raw)
        done_mask = raw["_metrics"]
        if done_mask.any():
            end = _episode_end.columns(raw, done_mask)
            if self.autoreset_mode == AutoresetMode.SAME_STEP:
                fo = np.full(self.num_envs, None, dtype=object)
                for i in np.flatnonzero(done_mask):
                    fo[i] = final_obs[i]
                info["final_obs"] = fo
                info["_final_obs"] = done_mask.copy()
                info["final_info"] = end
                info["_final_info"] = done_mask.copy()
            else:
                info.update(end)
        return obs, rewards, terminated, truncated, info

    def _with_masks(self, info: dict[str, np.ndarray]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, masked in _STEP_INFO_KEYS:
            out[k] = info[k]
            out[masked] = self._every_env
        return out

    def _check_open(self) -> None:
        if getattr(self, "closed", False):
            raise RuntimeError("this vector env is closed; create a new one")

    def render(self) -> Sequence[np.ndarray] | None:  # type: ignore[override]  # lazy frames
        """One frame per env, drawn lazily when indexed (so recording env 0 draws env 0 only)."""
        if self.render_mode is None:
            return None
        from .render import TopViewRenderer

        if self._renderer is None:
            self._renderer = TopViewRenderer("rgb_array")
        return _LazyFrames(self, self._renderer)

    def close_extras(self, **kwargs: Any) -> None:
        # One thread means no pool: the worker threads exit now, not when the env is collected.
        self._core.num_threads = 1
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def section_metrics(self, i: int) -> list[SectionMetrics]:
        """Per-section metrics (straight runs and corners) of env ``i``'s current or just
        finished episode: read them right after the step that ended it."""
        return self._core.section_metrics(i)

    def env_state(self, i: int) -> np.ndarray:
        """True plant state of env ``i`` (for tests and analysis; not observed)."""
        return self._core.env_state(i)

    def __getstate__(self):
        return batch_getstate(self)

    def __setstate__(self, state):
        batch_setstate(self, state, _MODES[state["autoreset_mode"]])
        self._every_env.flags.writeable = False  # a pickle round trip makes arrays writeable


def batch_getstate(venv: Any) -> dict[str, Any]:
    """A batched env's pickle state: its attributes, with the core as (threads, per-env exact
    snapshots), so the round trip is bit-identical (subprocess or distributed workers)."""
    state = venv.__dict__.copy()
    state["_core"] = (venv._core.num_threads, venv._core.snapshots())
    state["_renderer"] = None
    return state


def batch_setstate(venv: Any, state: dict[str, Any], autoreset: AutoresetModeName) -> None:
    """Inverse of :func:`batch_getstate`: rebuilds the core from the config, then restores."""
    threads, snapshots = state.pop("_core")
    venv.__dict__.update(state)
    venv._core = _core.BatchEnv(cast(TaskName, venv._task), venv.num_envs, threads, autoreset, **venv._config)
    for i, log in enumerate(venv._option_log):
        only_i = [j == i for j in range(venv.num_envs)]
        for call in replay_options(log):
            venv._core.set_options(only_i, **call)
    venv._core.restore(snapshots)


def set_logged_options(venv: Any, mask: list[bool] | None, options: dict[str, Any]) -> None:
    """Sets options of the envs in ``mask`` (all when None) and logs the latest value per
    option and env, for pickles (:func:`batch_setstate` replays the log)."""
    venv._core.set_options(mask, **options)
    for i, log in enumerate(venv._option_log):
        if mask is None or mask[i]:
            merge_options(log, options)


def env_mask(indices: Any, num_envs: int) -> list[bool] | None:
    """A boolean mask of the envs in ``indices`` (an index, a sequence of them, or None for
    all), or ValueError naming ``indices``."""
    if indices is None:
        return None
    idx = [indices] if isinstance(indices, (int, np.integer)) else list(indices)
    mask = [False] * num_envs
    for i in idx:
        if isinstance(i, (bool, np.bool_)) or not isinstance(i, (int, np.integer)) or not 0 <= i < num_envs:
            raise ValueError(
                f"invalid indices = {indices!r}: valid values are whole numbers in [0, {num_envs - 1}]"
            )
        mask[int(i)] = True
    return mask


class _LazyFrames(Sequence):
    def __init__(self, venv: LatticeWeldVectorEnv, renderer: Any):
        self._venv, self._renderer = venv, renderer

    def __len__(self) -> int:
        return self._venv.num_envs

    def __getitem__(self, i):  # type: ignore[override]
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        return self._renderer.draw(self._venv._core.env_copy(i % len(self)))


class CornerTurnVectorEnv(LatticeWeldVectorEnv):
    """Batched ``LatticeWeld/CornerTurn-v0`` to ``-v3`` (the latest by default); see
    :class:`LatticeWeldVectorEnv`."""

    _task = LATEST_BY_KIND["corner_turn"].name


class LatticeCellVectorEnv(LatticeWeldVectorEnv):
    """Batched ``LatticeWeld/LatticeCell-v0``; see :class:`LatticeWeldVectorEnv`."""

    _task = LATEST_BY_KIND["lattice_cell"].name


class StraightSeamVectorEnv(LatticeWeldVectorEnv):
    """Batched ``LatticeWeld/StraightSeam-v0``; see :class:`LatticeWeldVectorEnv`."""

    _task = LATEST_BY_KIND["straight_seam"].name
