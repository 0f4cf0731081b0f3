"""The data model, read from the Rust core's tables (``_core``): tasks, options, observation
channels, metrics, outcomes and info keys. Every other module imports it from here, so no
name is spelled twice; the Rust tables are the one source.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from . import _core

__all__ = [
    "LATEST_BY_KIND",
    "LATEST_CORNER_ID",
    "CLASSES_BY_KIND",
    "TASKS",
    "TASK_BY_ID",
    "TASK_BY_NAME",
    "TaskSpec",
    "OBS_CHANNELS",
    "OBS_CHANNEL_INDEX",
    "V_REF_CHANNEL",
    "V_WELD_CHANNEL",
    "METRIC_NAMES",
    "METRICS",
    "OUTCOME_NAMES",
    "STEP_INFO_KEYS",
    "SECTION_METRICS",
    "OPTIONS",
    "EPISODE_OPTIONS",
    "MPC_SETTINGS",
    "MPC_DEFAULTS",
    "WELD_TOLERANCES",
    "task_of",
    "obs_table",
    "options_table",
    "metrics_table",
    "outcomes_table",
    "mpc_settings_table",
    "tolerances_table",
]


#: The Python classes of each task family (``TaskSpec.kind``): the single env in
#: :mod:`latticeweld.envs`, the vector env in :mod:`latticeweld.vector`. The core knows the
#: families, this package owns the classes (and registers the ids from both).
CLASSES_BY_KIND: dict[str, tuple[str, str]] = {
    "corner_turn": ("CornerTurnEnv", "CornerTurnVectorEnv"),
    "straight_seam": ("StraightSeamEnv", "StraightSeamVectorEnv"),
    "lattice_cell": ("LatticeCellEnv", "LatticeCellVectorEnv"),
}


@dataclass(frozen=True)
class TaskSpec:
    """One registered task: its Gymnasium id, core name, family and limits."""

    name: str
    id: str
    kind: str
    max_episode_steps: int
    obs_dim: int
    turning_point: bool
    summary: str

    @property
    def env_class(self) -> str:
        return CLASSES_BY_KIND[self.kind][0]

    @property
    def vector_class(self) -> str:
        return CLASSES_BY_KIND[self.kind][1]


TASKS: tuple[TaskSpec, ...] = tuple(TaskSpec(**t) for t in _core.TASKS)
#: The latest version of each family (the last of its kind in the core's table): what a class
#: builds, and a policy assumes, when no task or env is given.
LATEST_BY_KIND: dict[str, TaskSpec] = {t.kind: t for t in TASKS}
LATEST_CORNER_ID = LATEST_BY_KIND["corner_turn"].id
TASK_BY_ID = {t.id: t for t in TASKS}
TASK_BY_NAME = {t.name: t for t in TASKS}

#: (name, meaning, unit, scale, low, high) of every observation channel, in order.
OBS_CHANNELS: tuple[tuple[str, str, str, str, float, float], ...] = tuple(_core.OBS_CHANNELS)
OBS_CHANNEL_INDEX: dict[str, int] = {ch[0]: i for i, ch in enumerate(OBS_CHANNELS)}
# The weld-speed channel is scaled by the episode's v_ref, which the v_ref channel shows.
V_WELD_CHANNEL = OBS_CHANNEL_INDEX["v_weld"]
V_REF_CHANNEL = OBS_CHANNEL_INDEX["v_ref"]
#: (name, unit, kind, meaning) of every episode metric.
METRICS: tuple[tuple[str, str, str, str], ...] = tuple(_core.METRICS)
METRIC_NAMES: tuple[str, ...] = tuple(m[0] for m in METRICS)
#: Termination reasons, indexed by ``termination_code``.
OUTCOME_NAMES: tuple[str, ...] = tuple(o[0] for o in _core.OUTCOMES)
STEP_INFO_KEYS: tuple[str, ...] = tuple(k for k, *_ in _core.STEP_INFO)
#: (name, unit, meaning) of every per-section metric (LatticeCell's straight runs and corners).
SECTION_METRICS: tuple[tuple[str, str, str], ...] = tuple(_core.SECTION_METRICS)
#: (name, unit, valid range, meaning, per-episode draw, fixed at construction) of every env option.
OPTIONS: tuple[tuple[str, str, str, str, bool, bool], ...] = tuple(_core.OPTIONS)
#: Options that ``reset(options=...)``, ``set_options`` and SB3's ``set_attr`` may change
#: between episodes (``noise.<channel>`` too); the others define the spaces, the timing or
#: the action's meaning and are fixed at construction.
EPISODE_OPTIONS: tuple[str, ...] = tuple(
    name for n, _, _, _, draw, fixed in OPTIONS if not fixed for name in ([n, n + "_range"] if draw else [n])
)

#: (name, default, valid range, meaning) of every MPC setting (``latticeweld.MpcPolicy``).
MPC_SETTINGS: tuple[tuple[str, float, str, str], ...] = tuple(_core.MPC_SETTINGS)
MPC_DEFAULTS: dict[str, float] = {n: d for n, d, _, _ in MPC_SETTINGS}
#: name -> default of the acceptable-weld tolerances (``seam_mm``, ``speed_band``,
#: ``startup_window_s``); the rule is ``_core.acceptable_weld``.
WELD_TOLERANCES: dict[str, float] = {n: v for n, v, _, _ in _core.WELD_TOLERANCES}


def task_of(env_or_id: Any) -> tuple[TaskSpec, dict[str, Any]]:
    """(task, config) of an env id, a core task name, a (wrapped) single env or a vector env."""
    if isinstance(env_or_id, str):
        task = TASK_BY_ID.get(env_or_id) or TASK_BY_NAME.get(env_or_id)
        if task is None:
            valid = sorted(TASK_BY_ID) + sorted(TASK_BY_NAME)
            raise ValueError(f"invalid env id or task = {env_or_id!r}: valid values are {valid}")
        return task, {}
    env = getattr(env_or_id, "unwrapped", env_or_id)
    name = getattr(env, "_task", None)
    if name in TASK_BY_NAME:
        return TASK_BY_NAME[name], dict(getattr(env, "_config", {}))
    # Any other vector env of latticeweld envs (SB3's DummyVecEnv / SubprocVecEnv / VecNormalize,
    # RL Zoo's, Gymnasium's SyncVectorEnv): its envs' task and options, read through get_attr.
    get_attr = getattr(env_or_id, "get_attr", None)
    if callable(get_attr):
        try:
            names, configs = list(get_attr("_task")), list(get_attr("_config"))
        except (AttributeError, TypeError, ValueError):
            names, configs = [], []
        if names and all(n == names[0] for n in names) and names[0] in TASK_BY_NAME:
            if any(c != configs[0] for c in configs):
                raise ValueError(f"invalid env: the envs of {env_or_id!r} have different options")
            return TASK_BY_NAME[names[0]], dict(configs[0])
    raise ValueError(f"invalid env: {env_or_id!r} is not a latticeweld env (nor a vector env of them)")


def _table(header: tuple[str, ...], rows: list[tuple[Any, ...]], indent: str = "    ") -> str:
    from .markdown import table

    return "\n".join(indent + line for line in table(header, rows))


def obs_table(obs_dim: int, indent: str = "    ") -> str:
    """Markdown table of the first ``obs_dim`` observation channels."""
    rows = [
        (i, f"``{n}``: {meaning}", unit, scale, f"[{lo:g}, {hi:g}]")
        for i, (n, meaning, unit, scale, lo, hi) in enumerate(OBS_CHANNELS[:obs_dim])
    ]
    return _table(("Index", "Observation", "Unit", "Scale", "Bounds"), rows, indent)


def options_table(indent: str = "    ") -> str:
    """Markdown table of every env option."""
    rows = [
        (
            f"``{n}``" + (" (also ``_range``)" if draw else ""),
            unit,
            valid,
            "construction" if fixed else "any reset",
            doc,
        )
        for n, unit, valid, doc, draw, fixed in OPTIONS
    ]
    return _table(("Option", "Unit", "Valid", "Set at", "Meaning"), rows, indent)


def metrics_table(indent: str = "    ") -> str:
    """Markdown table of the episode metrics."""
    return _table(("Metric", "Unit", "Meaning"), [(f"``{n}``", u, d) for n, u, _, d in METRICS], indent)


def outcomes_table(indent: str = "    ") -> str:
    """Markdown table of the termination reasons."""
    rows = [(i, f"``{n}``", d) for i, (n, d) in enumerate(_core.OUTCOMES)]
    return _table(("Code", "termination_reason", "Meaning"), rows, indent)


def mpc_settings_table(indent: str = "    ") -> str:
    """Markdown table of the MPC's settings."""
    rows = [(f"``{n}``", f"{d:g}", valid, doc) for n, d, valid, doc in MPC_SETTINGS]
    return _table(("Setting", "Default", "Valid", "Meaning"), rows, indent)


def tolerances_table(indent: str = "    ") -> str:
    """Markdown table of the acceptable-weld tolerances."""
    rows = [(f"``{n}``", f"{v:g}", u, d) for n, v, u, d in _core.WELD_TOLERANCES]
    return _table(("Tolerance", "Default", "Unit", "Meaning"), rows, indent)
