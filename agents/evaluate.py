"""Evaluate a policy on seeded episodes of the native batched env, with the env's own metrics.

    .venv/bin/python -m agents.evaluate --policy tuned [--episodes 100] [--scenario nominal]
    .venv/bin/python -m agents.evaluate --policy agents/pretrained/ppo/LatticeWeld-CornerTurn-v2_1

A policy is ``paper``, ``tuned``, ``tuned_band``, ``mpc``, ``mpc_oracle`` (the MPC on the
true state: an upper reference, not a fair competitor), an MPC with settings
(``mpc:w_speed=1,horizon_blocks=20``), an agent name (its pretrained model), an RL Zoo run
directory (from ``agents.train``), or on LatticeCell a hybrid (``hybrid_mpc`` and the other
``agents.policies.HYBRIDS``, or ``hybrid:<skill>`` with any of those as its corner skill).
Every policy sees the same observations and is scored on the same seeds and metrics; a
learned policy's env also gets the options it was trained with (action mode, residual).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import numpy as np
from latticeweld import markdown

from agents import distributed
from agents.cli_args import json_options, positive_int, run_command
from agents.common import DEFAULT_ENV, plain_doc, progress
from agents.policies import load_policy, one_torch_thread, policy_env
from agents.scenarios import GENERALISATION, SCENARIOS, SEED_BASE


def episode_limit(env_id: str, options: dict[str, Any]) -> int:
    """The registered episode length in seconds, in steps of `options`' period (the action
    period when it is set, else the control period)."""
    import gymnasium as gym
    import latticeweld as lw

    steps = gym.spec(env_id).max_episode_steps or 1
    # The task's own step, from the core (the registered limit is in its steps).
    registered_dt = lw.CoreEnv(cast(Any, lw.spec.TASK_BY_ID[env_id].name)).env_spec.step_dt
    step_dt = options.get("action_period") or options.get("control_dt", registered_dt)
    return int(round(steps * registered_dt / step_dt))


def evaluate(
    policy: str | Any,
    scenario: str | dict[str, Any] = "nominal",
    episodes: int = 100,
    env_id: str = DEFAULT_ENV,
    num_threads: int | None = None,
    seed_base: int = SEED_BASE,
    sections: bool = False,
    solve_times: list[float] | None = None,
    show_progress: bool = False,
) -> list[dict[str, Any]]:
    """Runs `episodes` seeded episodes in parallel; returns one metrics dict per episode
    (with ``sections``, the per-section metrics too, under "sections"). `policy` is a name
    (see :func:`load_policy`) or a predictor with ``env_kwargs``. An MPC's rows carry its
    solver counts (``mpc_solves``, ``mpc_fallbacks``, ``mpc_unconverged``); its solve times
    (µs) are appended to `solve_times`."""
    import gymnasium as gym
    import latticeweld as lw

    if isinstance(scenario, str):
        named = SCENARIOS | GENERALISATION
        if scenario not in named:
            raise ValueError(f"invalid scenario = {scenario!r}: valid values are {sorted(named)}")
        scenario = named[scenario]
    options = dict(scenario)
    predictor = load_policy(policy, env_id) if isinstance(policy, str) else policy
    env_id = policy_env(predictor, env_id)
    options = {**getattr(predictor, "env_kwargs", {}), **options}
    options.setdefault("max_episode_steps", episode_limit(env_id, options))
    venv = gym.make_vec(
        env_id, num_envs=episodes, vectorization_mode="vector_entry_point", num_threads=num_threads, **options
    )
    bind = getattr(predictor, "bind", None)
    if bind is not None:  # analytic (and hybrid) policies configure themselves for this env
        predictor = bind(venv)
    obs, _ = venv.reset(seed=seed_base)
    results: list[dict[str, Any] | None] = [None] * episodes
    start = np.ones(episodes, bool)
    bar = progress(
        total=options["max_episode_steps"], desc="evaluate", unit="step", disable=not show_progress
    )
    with one_torch_thread():
        while any(r is None for r in results):
            bar.update()
            action, _ = predictor.predict(obs, episode_start=start, deterministic=True)
            obs, _, te, tr, info = venv.step(action)
            start = te | tr
            if "episode_metrics" in info:
                m = info["episode_metrics"]
                for i in np.flatnonzero(info["_episode_metrics"]):
                    if results[i] is None:
                        row: dict[str, Any] = {k: m[k][i].item() for k in lw.spec.METRIC_NAMES}
                        row["termination_reason"] = info["termination_reason"][i]
                        row["seed"] = seed_base + int(i)
                        if sections:  # read before the next step resets env i
                            row["sections"] = cast(Any, venv.unwrapped).section_metrics(int(i))
                        results[i] = row
    bar.close()
    stats = getattr(predictor, "stats", None)
    if stats is not None:  # the MPC: solver counts per env's first episode
        st = stats()
        for k, done in enumerate(results):
            if done is not None:
                done["mpc_solves"] = int(st["solves"][k])
                done["mpc_fallbacks"] = int(st["fallbacks"][k])
                done["mpc_unconverged"] = int(st["unconverged"][k])
        if solve_times is not None:
            solve_times.extend(st["solve_us"].tolist())
    venv.close()
    return [r for r in results if r is not None]


def _evaluate_pair(task: tuple[Any, Any, int, str, bool, int]) -> tuple[list[dict[str, Any]], list[float]]:
    policy, scenario, episodes, env_id, sections, seed_base = task
    solve_times: list[float] = []
    rows = evaluate(
        policy, scenario, episodes, env_id, seed_base=seed_base, sections=sections, solve_times=solve_times
    )
    return rows, solve_times


def evaluate_pairs(
    work: list[tuple[Any, Any]],
    episodes: int,
    env_id: str,
    jobs: int = 1,
    sections: bool = False,
    seed_base: int = SEED_BASE,
) -> Iterator[tuple[list[dict[str, Any]], list[float]]]:
    """Each (policy, scenario) pair of `work` evaluated as :func:`evaluate` does, yielded in
    order as (rows, the MPC's solve times in µs): in this process, or with `jobs` > 1 in that
    many worker processes, one pair at a time each. The rows are the same either way: an
    episode depends on its seed alone, and a learned policy's inference not on the batch."""
    if jobs < 1:
        raise ValueError(f"invalid jobs = {jobs}: valid values are whole numbers >= 1")
    tasks = [(p, s, episodes, env_id, sections, seed_base) for p, s in work]
    if jobs == 1:
        yield from map(_evaluate_pair, tasks)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # Spawned, not forked: a fork would copy the parent's torch and thread-pool state.
    pool = ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn"))
    try:
        yield from pool.map(_evaluate_pair, tasks)
    finally:  # a run that stops (an error, Ctrl-C, a consumer that stops reading) drops the queue
        pool.shutdown(wait=True, cancel_futures=True)


@dataclass(frozen=True)
class Stat:
    """One summary statistic over episodes: ``reduce`` ("mean", "max" or "cvar10", the mean
    of the worst 10%) of the episode metric ``metric`` (a name of latticeweld.spec.METRICS)."""

    name: str
    metric: str
    reduce: str
    header: str
    fmt: str
    #: Whether a larger value is better (completion, return); otherwise a smaller one is.
    higher_is_better: bool = False


#: Every summary statistic, in report order: the one table summarize(), the benchmark's
#: columns and the learning curves read.
SUMMARY: tuple[Stat, ...] = (
    Stat("acceptable_rate", "acceptable_weld", "mean", "acceptable weld", "{:.0%}", higher_is_better=True),
    Stat("completion_rate", "completed", "mean", "completion", "{:.0%}", higher_is_better=True),
    Stat("seam_rms_mm", "seam_rms_mm", "mean", "seam RMS (mm)", "{:.3f}"),
    Stat("seam_max_mm", "seam_max_mm", "mean", "seam max (mm)", "{:.3f}"),
    Stat("seam_max_settled_mm", "seam_max_settled_mm", "mean", "seam max after start-up (mm)", "{:.3f}"),
    Stat("seam_rms_cvar10_mm", "seam_rms_mm", "cvar10", "seam RMS CVaR10 (mm)", "{:.3f}"),
    Stat("speed_rmse_mm_s", "speed_rmse_mm_s", "mean", "speed RMSE (mm/s)", "{:.3f}"),
    Stat("speed_max_err_mm_s", "speed_max_err_mm_s", "mean", "speed max err (mm/s)", "{:.3f}"),
    Stat(
        "speed_max_err_settled_mm_s",
        "speed_max_err_settled_mm_s",
        "mean",
        "speed max err after start-up (mm/s)",
        "{:.3f}",
    ),
    Stat("speed_rmse_cvar10_mm_s", "speed_rmse_mm_s", "cvar10", "speed RMSE CVaR10 (mm/s)", "{:.3f}"),
    Stat("p0_drift_max_mm", "p0_drift_max_mm", "max", "P0 drift max (mm)", "{:.2f}"),
    Stat("episode_return", "episode_return", "mean", "return", "{:.1f}", higher_is_better=True),
    Stat("energy_j", "energy_j", "mean", "energy (J)", "{:.2f}"),
    Stat(
        "constraint_violation_max_m_s", "constraint_violation_m_s", "max", "constraint viol. (m/s)", "{:.1e}"
    ),
    Stat("straight_seam_rms_mm", "straight_seam_rms_mm", "mean", "straight seam RMS (mm)", "{:.3f}"),
    Stat("apex_seam_max_mm", "apex_seam_max_mm", "mean", "apex seam max (mm)", "{:.3f}"),
    Stat("vertex_seam_max_mm", "vertex_seam_max_mm", "mean", "vertex seam max (mm)", "{:.3f}"),
    Stat("apex_over_bound", "apex_over_bound", "mean", "vertex / bound", "{:.2f}"),
    Stat("corners_done", "corners_done", "mean", "corners", "{:.2f}"),
    Stat("closure_gap_mm", "closure_gap_mm", "mean", "closure gap (mm)", "{:.1f}"),
    Stat("duration_s", "duration_s", "mean", "duration (s)", "{:.1f}"),
)
#: The statistics that only a whole cell makes meaningful.
CELL_STATS = ("corners_done", "closure_gap_mm")
STAT_BY_NAME = {st.name: st for st in SUMMARY}
#: How a validation ranks checkpoints and seeds, wherever a run is chosen by evaluation: the
#: acceptable-weld rate first (docs/model.md §11), then completion, then the return.
SELECTION_STATS = ("acceptable_rate", "completion_rate", "episode_return")
#: The statistics of a learning-curve row: the selection's, then the weld's quality.
CURVE_STATS = (*SELECTION_STATS, "seam_rms_mm", "speed_rmse_mm_s", "p0_drift_max_mm")


def write_curve(path: Path, rows: list[dict[str, Any]]) -> None:
    """A run's learning curve (eval.csv): one row per validation."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def selection_key(validation: Mapping[str, Any] | None) -> tuple[float, ...]:
    """The rank of a validation (a summary or a learning-curve row; larger is better). No
    validation ranks last; a row without the acceptable-weld rate (a run validated before the
    metric existed) counts it as 0."""
    if not validation:
        return (-math.inf,) * len(SELECTION_STATS)
    return tuple(
        float(validation.get(k, -math.inf if k == "episode_return" else 0.0)) for k in SELECTION_STATS
    )


def summary_table(rows: list[dict[str, Any]], columns: list[Stat]) -> list[str]:
    """Markdown lines of a table of summaries (one row per policy) over `columns`."""
    return markdown.table(
        ["policy", *(c.header for c in columns)],
        ([r["policy"], *(c.fmt.format(r[c.name]) for c in columns)] for r in rows),
    )


def _reduce(values: np.ndarray, how: str) -> float:
    if how == "mean":
        return float(values.mean())
    if how == "max":
        return float(values.max())
    worst = np.sort(values)[::-1]  # cvar10: larger is worse for every metric it is used on
    return float(worst[: max(1, int(np.ceil(0.1 * len(worst))))].mean())


def summarize(rows: list[dict[str, Any]]) -> dict[str, float]:
    """Every statistic of SUMMARY over the episodes, plus their number (and an MPC's solver
    counts, summed)."""
    out: dict[str, float] = {"episodes": len(rows)}
    for st in SUMMARY:
        out[st.name] = _reduce(np.array([r[st.metric] for r in rows], float), st.reduce)
    for key in ("mpc_solves", "mpc_fallbacks", "mpc_unconverged"):
        if rows and key in rows[0]:
            out[key] = float(sum(r[key] for r in rows))
    return out


def apply_tolerance(rows: list[dict[str, Any]], seam_mm: float, speed_band: float) -> None:
    """Re-scores ``acceptable_weld`` of every row under the given tolerances (the core's rule)."""
    from latticeweld import _core

    for r in rows:
        r["acceptable_weld"] = _core.acceptable_weld(
            bool(r["completed"]),
            r["seam_max_settled_mm"],
            r["speed_max_err_settled_mm_s"],
            r["v_ref_mm_s"] * 1e-3,
            seam_mm,
            speed_band,
        )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m agents.evaluate",
        description=plain_doc(__doc__),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "--policy",
        required=True,
        help="paper, tuned, tuned_band, mpc, mpc_oracle, mpc:<name>=<value>,..., an agent name "
        "(its shipped model) or an RL Zoo run directory",
    )
    ap.add_argument(
        "--scenario",
        choices=sorted(SCENARIOS | GENERALISATION),
        default="nominal",
        help="scenario (default nominal)",
    )
    ap.add_argument(
        "--options",
        type=json_options,
        default={},
        metavar="JSON",
        help='env options on top of the scenario\'s, e.g. \'{"measurement_delay": 1, "actuator_lag": 0.01}\'',
    )
    ap.add_argument("--episodes", type=positive_int, default=100, help="seeded episodes (default 100)")
    ap.add_argument("--env", default=DEFAULT_ENV, help=f"env id (default {DEFAULT_ENV})")
    distributed.add_arguments(ap)
    args = ap.parse_args(argv)
    if args.options:
        args.scenario = {**(SCENARIOS | GENERALISATION)[args.scenario], **args.options}
    if args.ray is not None:
        distributed.init(args.ray)
        rows = distributed.evaluate_many(
            [(args.policy, args.scenario)], args.episodes, args.env, args.ray_block, evaluate=evaluate
        )[0]
    else:
        rows = evaluate(args.policy, args.scenario, args.episodes, args.env, show_progress=True)
    print(json.dumps(summarize(rows), indent=1))


if __name__ == "__main__":
    run_command(main, "python -m agents.evaluate")
