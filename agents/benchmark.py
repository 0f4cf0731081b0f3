"""The learned-vs-analytic benchmark: every policy on the same seeded episodes of every
scenario, scored by the env's own metrics. The project's main job.

    .venv/bin/python -m agents.benchmark [--episodes 100] [--out out/benchmark] [--train]

Policies: the paper's controllers, the tuned analytic controller and its band-holding
variant, the MPC on measurements (``mpc``) and on the true state (``mpc_oracle``, an upper
reference, never a fair competitor), and each learned policy in agents/pretrained/
(``--train`` retrains them first from agents/configs/). The headline is the acceptable-weld
rate (completed, peak seam error within ``--seam-tolerance-mm``, weld speed within
``--speed-band`` of v_ref after the start-up window). Writes summary.md, summary.csv,
episodes.csv, timeseries.png (one nominal episode per policy in the paper's Fig. 6 layout),
boxplots.png and tradeoff.png (vertex seam error against the weld-speed error after start-up,
with the MPC at several speed weights) to the output directory.
"""

from __future__ import annotations

import argparse
import csv
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from latticeweld import markdown

from agents import distributed
from agents.cli_args import add_jobs_argument, positive_int, run_command
from agents.common import (
    AGENTS,
    DEFAULT_ENV,
    IMITATED,
    IMITATION_ENV,
    env_name,
    imitated_dir,
    plain_doc,
    pretrained_dir,
    progress,
    run_files,
)
from agents.evaluate import (
    CELL_STATS,
    STAT_BY_NAME,
    SUMMARY,
    apply_tolerance,
    evaluate,
    evaluate_pairs,
    summarize,
    summary_table,
)
from agents.policies import ANALYTIC, ORACLES, load_policy, parse_mpc, policy_env
from agents.scenarios import GENERALISATION, SCENARIOS, SEED_BASE

if TYPE_CHECKING:
    from latticeweld.envs import LatticeWeldEnv
    from latticeweld.types import TaskName

#: The report's columns: every summary statistic but the duration and the cell's own.
COLUMNS = [st for st in SUMMARY if st.name != "duration_s" and st.name not in CELL_STATS]
#: What "learned ≥ the paper's controller on every metric" and "ahead of tuned" compare.
COMPARED = (
    "completion_rate",
    "seam_rms_mm",
    "seam_max_mm",
    "speed_rmse_mm_s",
    "speed_max_err_mm_s",
    "p0_drift_max_mm",
    "energy_j",
    "episode_return",
)
#: The MPC's speed weights the trade-off picture sweeps (nominal episodes).
TRADEOFF_MPC = ("mpc:w_speed=0.3", "mpc:w_speed=1", "mpc:w_speed=3", "mpc:w_speed=15")


def label(policy: str) -> str:
    """A policy's name in the tables: an oracle says that it reads the true state; a
    CornerTurn-v3 policy that it runs there (the same seeded episodes, ended where a welding
    tolerance breaks, so its completion is its acceptable-weld rate)."""
    if policy in ORACLES:
        return f"{policy} (true state: upper reference)"
    agent = AGENTS.get(policy)
    if policy in IMITATED or (agent is not None and agent.env_id == IMITATION_ENV):
        return f"{policy} (on CornerTurn-v3)"
    return policy


def better(stat: str, a: float, b: float) -> bool:
    """Whether value `a` of statistic `stat` is strictly better than `b` (beyond rounding)."""
    tol = 1e-9 * max(abs(a), abs(b), 1.0)
    return a > b + tol if STAT_BY_NAME[stat].higher_is_better else a < b - tol


def comparison_lines(rows: list[dict[str, Any]], scenarios: list[str]) -> list[str]:
    """Per learned policy and scenario: the statistics on which it is worse than the paper's
    controller, and those on which it is ahead of the tuned one."""
    at = {(r["policy"], r["scenario"]): r for r in rows}
    learned = [p for p in dict.fromkeys(r["policy"] for r in rows) if p not in ANALYTIC]
    table = []
    for p in learned:
        for s in scenarios:
            mine, paper, tuned = at.get((p, s)), at.get(("paper", s)), at.get(("tuned", s))
            if mine is None or paper is None or tuned is None:
                continue
            worse = [STAT_BY_NAME[k].header for k in COMPARED if better(k, paper[k], mine[k])]
            ahead = [STAT_BY_NAME[k].header for k in COMPARED if better(k, mine[k], tuned[k])]
            table.append([p, s, ", ".join(worse) or "—", ", ".join(ahead) or "—"])
    header = [
        "policy",
        "scenario",
        "worse than the paper's controller on",
        "ahead of the tuned controller on",
    ]
    return [
        "## Learned against analytic, statistic by statistic",
        "",
        "Compared: " + ", ".join(STAT_BY_NAME[s].header for s in COMPARED) + ".",
        "",
        *markdown.table(header, table),
    ]


def available_policies(env_id: str) -> list[str]:
    # An agent with an env of its own runs there (policy_env); the others only on their envs.
    mine = [a for a, agent in AGENTS.items() if agent.env_id or env_id in agent.envs]
    learned = [a for a in mine if run_files(pretrained_dir(a, env_id))[0].exists()]
    imitated = [a for a in IMITATED if run_files(imitated_dir(a))[0].exists()]
    return [*ANALYTIC, *learned, *imitated]


def timeseries(policy_name: str, env_id: str, seed: int) -> dict[str, np.ndarray]:
    """One nominal episode with the signals of the paper's Fig. 6, all from the env's public
    API: the step info (true weld speed, applied torques), the observation (measured x_s) and
    the documented true state (yaw rate, slider)."""
    import gymnasium as gym

    policy = load_policy(policy_name, env_id)
    env = cast(
        "LatticeWeldEnv", gym.make(policy_env(policy, env_id), **getattr(policy, "env_kwargs", {})).unwrapped
    )
    if policy_name in ANALYTIC or parse_mpc(policy_name) is not None:
        policy = load_policy(policy_name, env_id, env)
    obs, info = env.reset(seed=seed)
    p = env.plant_params
    c = p.r_w / (2 * p.b)  # yaw rate = c (dθ_r − dθ_l), eq (8)
    rows = []
    start, done, t = True, False, 0.0
    dt = 1.0 / env.metadata["render_fps"]
    while not done:
        action, _ = policy.predict(obs, episode_start=np.array([start]), deterministic=True)
        start = False
        obs_before = obs
        obs, _, te, tr, info = env.step(action)
        done = te or tr
        x = env.state
        tau = info["torque"]
        rows.append(
            [
                t,
                info["weld_speed_mm_s"],
                c * (x[5] - x[6]),
                tau[0],
                tau[1],
                env.measured(obs_before)["x_s"] * 1e3,
                x[7] * 1e3,
                tau[2],
            ]
        )
        t += dt
    names = ["t", "v_weld", "phi_dot", "tau_r", "tau_l", "x_s_mm", "x_ts_mm", "tau_s"]
    arr = np.array(rows)
    return {n: arr[:, i] for i, n in enumerate(names)}


def robust_limits(values: dict[str, np.ndarray], spread: float = 3.0) -> tuple[float, float, set[str]]:
    """A panel's y range that one outlier does not flatten: the union of the policies'
    1st-99th percentile ranges, after setting aside, widest first, each policy whose range is
    more than `spread` times the union of the rest (at most half of them). Returns the range
    (with a margin) and the policies set aside, which leave the panel."""
    ranges = {n: np.percentile(v, [1, 99]) for n, v in values.items() if len(v)}

    def union(names: set[str]) -> tuple[float, float]:
        return min(ranges[n][0] for n in names), max(ranges[n][1] for n in names)

    kept = set(ranges)
    while len(kept) > max(2, len(ranges) // 2):
        widest = max(kept, key=lambda n: ranges[n][1] - ranges[n][0])
        lo, hi = union(kept - {widest})
        if ranges[widest][1] - ranges[widest][0] <= spread * (hi - lo):
            break
        kept.discard(widest)
    lo, hi = union(kept)
    margin = 0.08 * (hi - lo) or 1e-3
    return float(lo - margin), float(hi + margin), set(ranges) - kept


def plot_timeseries(series: dict[str, dict[str, np.ndarray]], path: Path) -> None:
    """The paper's Fig. 6 panels, one nominal episode per policy. Each panel's y range is
    robust (:func:`robust_limits`), so a policy that races or rings does not flatten the
    others; a policy off a panel's scale is marked so in that panel's legend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [
        ("v_weld", "(a) weld speed (true, from geometry)", "mm/s", 7.5),
        ("phi_dot", "(b) angular velocity", "rad/s", None),
        ("tau_r", "(c) right-wheel torque", "N m", None),
        ("x_s_mm", "(d) seam sensor x_s (measured)", "mm", 80.0),
        ("x_ts_mm", "(e) slider x_ts", "mm", None),
        ("tau_s", "(f) slider input tau_s", "N m (paper units)", None),
    ]
    fig, ax = plt.subplots(3, 2, figsize=(12, 10), constrained_layout=True)
    for a, (key, title, unit, reference) in zip(ax.ravel(), panels, strict=True):
        lo, hi, off = robust_limits({name: d[key] for name, d in series.items()})
        for name, d in series.items():
            label = f"{name} (off scale)" if name in off else name
            a.plot(d["t"], d[key], label=label, lw=1.2)
        if reference is not None:
            a.axhline(reference, color="k", ls=":", lw=1)
        a.set_ylim(lo, hi)
        a.set(title=title, ylabel=unit, xlabel="t (s)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7, ncols=2)
    fig.suptitle(
        f"{env_name(DEFAULT_ENV)}, nominal, seed {SEED_BASE}: one episode per policy "
        "(robust y ranges: policies off scale are marked)"
    )
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_boxes(per_episode: dict[tuple[str, str], list[dict[str, Any]]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenarios = sorted({s for _, s in per_episode}, key=[*SCENARIOS, *GENERALISATION].index)
    policies = list(dict.fromkeys(p for p, _ in per_episode))
    fig, ax = plt.subplots(
        2, len(scenarios), figsize=(3.2 * len(scenarios), 7), constrained_layout=True, squeeze=False
    )
    for j, s in enumerate(scenarios):
        for i, (key, label) in enumerate(
            (("seam_rms_mm", "seam RMS (mm)"), ("speed_rmse_mm_s", "speed RMSE (mm/s)"))
        ):
            data = [[r[key] for r in per_episode[(p, s)]] for p in policies]
            ax[i][j].boxplot(data, tick_labels=policies, showfliers=True)
            ax[i][j].set_yscale("log")
            ax[i][j].set_title(f"{s}: {label}", fontsize=9)
            ax[i][j].tick_params(axis="x", labelrotation=45, labelsize=8)
            ax[i][j].grid(alpha=0.3)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def apex_bound_mm(env_id: str, **options: Any) -> float:
    """The seam error's lower bound at the apex, v²/(8 a_max), a_max = C_m τ_s,max
    (docs/model.md §8.4), for an env's nominal config and `options`, mm."""
    import latticeweld as lw

    return lw._core.apex_bound_mm(cast("TaskName", lw.spec.task_of(env_id)[0].name), **options)


def plot_tradeoff(
    rows: dict[str, list[dict[str, Any]]], env_id: str, band_mm_s: float, tol_mm: float, path: Path
):
    """Vertex seam error against the weld-speed error after start-up, one marker per policy
    (median, with the 10th-90th percentile whiskers), nominal episodes; the apex bound, the
    bound's achievable manoeuvre and the tolerances drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bound = apex_bound_mm(env_id)
    fig, ax = plt.subplots(figsize=(11, 6.5), constrained_layout=True)
    colors = plt.get_cmap("tab20")(np.linspace(0, 1, 20))
    for k, (name, episodes) in enumerate(rows.items()):
        x = np.array([r["speed_max_err_settled_mm_s"] for r in episodes])
        y = np.array([r["vertex_seam_max_mm"] for r in episodes])
        xm, ym = float(np.median(x)), float(np.median(y))
        # Whiskers from the 10th to the 90th percentile (clamped: rounding can put a
        # percentile a hair on the wrong side of the median).
        xe = [[max(0.0, xm - np.percentile(x, 10))], [max(0.0, np.percentile(x, 90) - xm)]]
        ye = [[max(0.0, ym - np.percentile(y, 10))], [max(0.0, np.percentile(y, 90) - ym)]]
        marker = "s" if name.startswith("mpc") else ("^" if name in ANALYTIC else "o")
        ax.errorbar(
            xm, ym, xerr=xe, yerr=ye, fmt=marker, capsize=3, color=colors[k % len(colors)], label=label(name)
        )
    ax.axhline(bound, color="k", ls=":", lw=1, label=f"apex lower bound {bound:.3f} mm")
    ax.axhline(
        bound * np.sqrt(2),
        color="k",
        ls="--",
        lw=1,
        label=f"achievable manoeuvre {bound * np.sqrt(2):.3f} mm",
    )
    ax.axhline(tol_mm, color="r", ls="-", lw=1, label=f"seam tolerance {tol_mm:g} mm")
    ax.axvline(band_mm_s, color="r", ls="-.", lw=1, label=f"speed band {band_mm_s:.2f} mm/s")
    ax.set(
        xscale="log",
        yscale="log",
        xlabel="weld-speed max error after start-up (mm/s)",
        ylabel="seam error max within 10 mm of the vertex (mm)",
        title=f"{env_name(env_id)}, nominal: the apex against the weld speed",
    )
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.savefig(path, dpi=100)
    plt.close(fig)


def run(
    episodes: int,
    out: Path,
    env_id: str,
    policies: list[str] | None,
    scenarios: list[str] | None,
    generalisation: bool = True,
    ray_address: str | None = None,
    ray_block: int = 25,
    seam_tolerance_mm: float | None = None,
    speed_band: float | None = None,
    tradeoff: bool = True,
    jobs: int = 1,
) -> Path:
    """Runs the benchmark; with `ray_address` ("local" or a cluster's address) every
    (policy, scenario, block of `ray_block` seeds) is a Ray task (agents.distributed), else
    each (policy, scenario) pair runs in one of `jobs` processes (``evaluate_pairs``).
    The tolerances default to the core's (``latticeweld.spec.WELD_TOLERANCES``)."""
    import latticeweld as lw

    tol = lw.spec.WELD_TOLERANCES
    seam_tol = tol["seam_mm"] if seam_tolerance_mm is None else seam_tolerance_mm
    band = tol["speed_band"] if speed_band is None else speed_band
    out.mkdir(parents=True, exist_ok=True)
    policies = policies or available_policies(env_id)
    scenarios = scenarios or list(SCENARIOS)
    if generalisation:
        scenarios = scenarios + [g for g in GENERALISATION if g not in scenarios]
    per_episode: dict[tuple[str, str], list[dict[str, Any]]] = {}
    summary_rows = []
    t0 = time.perf_counter()
    work = [(p, s) for s in scenarios for p in policies]
    # The trade-off picture's MPC settings, evaluated after the benchmark's pairs.
    sweep = [(name, "nominal") for name in TRADEOFF_MPC] if tradeoff and "nominal" in scenarios else []
    solve_times: dict[tuple[str, str], list[float]] = {}
    results: Iterable[list[dict[str, Any]]]
    swept: Iterator[tuple[list[dict[str, Any]], list[float]]]
    if ray_address is not None:
        distributed.init(ray_address)
        results = distributed.evaluate_many(work, episodes, env_id, ray_block, evaluate=evaluate)
        swept = evaluate_pairs(sweep, episodes, env_id, jobs)
    else:
        # One pool for both, so that the sweep fills the cores the benchmark's last pairs leave.
        swept = evaluate_pairs(work + sweep, episodes, env_id, jobs)

        def in_order() -> Iterator[list[dict[str, Any]]]:
            for pair in work:
                rows, times = next(swept)
                solve_times[pair] = times
                yield rows

        results = in_order()  # lazily, so that each pair's line is printed as it finishes
    bar = progress(total=len(work), desc="benchmark", unit="pair")
    for (p, s), rows in zip(work, results, strict=True):
        apply_tolerance(rows, seam_tol, band)
        per_episode[(p, s)] = rows
        summary_rows.append({"scenario": s, "policy": p, **summarize(rows)})
        r = summary_rows[-1]
        bar.update()
        bar.write(
            f"{s:>15} {p:>10}: acceptable {r['acceptable_rate']:.0%}, completion {r['completion_rate']:.0%}"
        )
    bar.close()
    elapsed = time.perf_counter() - t0
    swept_rows = [rows for rows, _ in swept]  # the rest of the pool's pairs; it then shuts down

    with open(out / "episodes.csv", "w", newline="") as f:
        # Every key of every row (the MPC's rows add its solver counts), blank where absent.
        keys = list(
            dict.fromkeys(
                ["scenario", "policy", *(k for rows in per_episode.values() for r in rows for k in r)]
            )
        )
        w = csv.DictWriter(f, fieldnames=keys, restval="")
        w.writeheader()
        for (p, s), rows in per_episode.items():
            for r in rows:
                w.writerow({"scenario": s, "policy": p, **r})
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(dict.fromkeys(k for r in summary_rows for k in r)), restval="")
        w.writeheader()
        w.writerows(summary_rows)
    lines = [
        f"# Benchmark: {env_id}, {episodes} seeded episodes per policy and scenario",
        "",
        f"Seeds {SEED_BASE}..{SEED_BASE + episodes - 1}, the same for every policy."
        " CVaR10 = mean of the worst 10% of episodes."
        f" Weld-speed errors include the start from rest. Evaluation took {elapsed:.0f} s.",
        "",
    ]
    startup = tol["startup_window_s"]
    lines += [
        f"**Acceptable weld**: completed and, after the first {startup:g} s (where the arc is struck;"
        f" or once the bead has advanced v_ref × {startup:g} s, if that is first),"
        f" |seam error| ≤ {seam_tol:g} mm and |weld speed − v_ref| ≤ {band:.0%} of v_ref"
        " (outside 2 mm of the vertex; in a cell the speed also gets the window after each handover).",
        f"Apex lower bound v²/(8 a_max) at 7.5 mm/s: {apex_bound_mm(env_id):.3f} mm (docs/model.md §8.4);"
        " `vertex seam max` is the largest |seam error| within 10 mm of the vertex, `vertex / bound` its"
        " ratio to the bound. `mpc_oracle` reads the true state: an upper reference, not a competitor.",
        "",
    ]
    for s in scenarios:
        kind = "generalisation, outside the training distribution" if s in GENERALISATION else "scenario"
        lines += [f"## {s} ({kind}): `{SCENARIOS.get(s, GENERALISATION.get(s))}`", ""]
        table_rows = [{**r, "policy": label(str(r["policy"]))} for r in summary_rows if r["scenario"] == s]
        lines += summary_table(table_rows, COLUMNS)
        lines.append("")
    lines += solver_lines(summary_rows, solve_times) + [""]
    lines += comparison_lines(summary_rows, scenarios) + [""]
    (out / "summary.md").write_text("\n".join(lines))
    series = {p: timeseries(p, env_id, SEED_BASE) for p in policies}
    plot_timeseries(series, out / "timeseries.png")
    plot_boxes(per_episode, out / "boxplots.png")
    if sweep:
        picture = {p: per_episode[(p, "nominal")] for p in policies}
        for (name, _), rows in zip(sweep, swept_rows, strict=True):
            apply_tolerance(rows, seam_tol, band)
            picture[name] = rows
        v_ref_mm_s = picture[policies[0]][0]["v_ref_mm_s"]
        plot_tradeoff(picture, env_id, band * v_ref_mm_s, seam_tol, out / "tradeoff.png")
        lines += tradeoff_lines(picture)
        (out / "summary.md").write_text("\n".join(lines))
    print(
        f"wrote {out / 'summary.md'}, summary.csv, episodes.csv, timeseries.png, boxplots.png, tradeoff.png"
    )
    return out


def solver_lines(
    summary_rows: list[dict[str, Any]], solve_times: dict[tuple[str, str], list[float]]
) -> list[str]:
    """The MPC's solver table: solves, fallbacks, unconverged solves and solve times."""
    lines = [
        "## The MPC's solver, per scenario",
        "",
        "Wall time of one PANOC solve on one thread of the benchmark's pool (the other core busy:"
        " the pool's other thread, or with --jobs another pair's process).",
        "",
        "| policy | scenario | solves | fallbacks | unconverged | solve median (µs) | solve p99 (µs) |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in summary_rows:
        if "mpc_solves" not in r:
            continue
        t = np.array(solve_times.get((r["policy"], r["scenario"]), []), float)
        med, p99 = (f"{np.median(t):.0f}", f"{np.percentile(t, 99):.0f}") if t.size else ("—", "—")
        lines.append(
            f"| {label(r['policy'])} | {r['scenario']} | {r['mpc_solves']:.0f} | {r['mpc_fallbacks']:.0f}"
            f" | {r['mpc_unconverged']:.0f} | {med} | {p99} |"
        )
    return lines


def tradeoff_lines(picture: dict[str, list[dict[str, Any]]]) -> list[str]:
    """The trade-off picture's numbers: per policy, the means it plots."""
    lines = [
        "",
        "## The trade-off (tradeoff.png), nominal",
        "",
        "| policy | acceptable weld | vertex seam max (mm) | vertex / bound"
        " | speed max err after start-up (mm/s) |",
        "|---|---|---|---|---|",
    ]
    for name, rows in picture.items():
        s = summarize(rows)
        lines.append(
            f"| {label(name)} | {s['acceptable_rate']:.0%} | {s['vertex_seam_max_mm']:.3f} |"
            f" {s['apex_over_bound']:.2f} | {s['speed_max_err_settled_mm_s']:.3f} |"
        )
    return lines


#: The scenario ``--aggregate`` leaves out of the worst case and the mean: a cell's handover,
#: which no corner policy but the handover recipes trained on.
AGGREGATE_EXCLUDES = ("rolling_start",)


def acceptable_table(summaries: list[Path], stat: str = "acceptable_rate", aggregate: bool = False) -> str:
    """A scenario x policy markdown table of one statistic from benchmark summary.csv files
    (several runs of the benchmark side by side, e.g. one per training seed). With
    ``aggregate``, two more rows: each policy's worst case and mean over its scenarios but
    AGGREGATE_EXCLUDES."""
    cells: dict[str, dict[str, float]] = {}
    policies: list[str] = []
    fmt = STAT_BY_NAME[stat].fmt
    for path in summaries:
        with open(path) as f:
            for r in csv.DictReader(f):
                policies += [] if r["policy"] in policies else [r["policy"]]
                cells.setdefault(r["scenario"], {})[r["policy"]] = float(r[stat])
    rows = [[s, *(fmt.format(row[p]) if p in row else "—" for p in policies)] for s, row in cells.items()]
    if aggregate:
        kept = {
            p: [row[p] for s, row in cells.items() if s not in AGGREGATE_EXCLUDES and p in row]
            for p in policies
        }
        without = ", ".join(AGGREGATE_EXCLUDES)
        rows.append([f"worst case (without {without})", *(fmt.format(min(kept[p])) for p in policies)])
        rows.append([f"mean (without {without})", *(fmt.format(float(np.mean(kept[p]))) for p in policies)])
    return "\n".join(markdown.table(["scenario", *policies], rows))


#: The residual target's apex statistics (≥ 10% below the base's in every scenario) and the
#: statistics none of which may be more than RESIDUAL_SLACK worse than the base's. The return
#: is left out: a CornerTurn-v3 policy's reward is not the analytic controllers' v2 reward.
RESIDUAL_APEX = ("vertex_seam_max_mm", "apex_seam_max_mm")
RESIDUAL_GAIN = 0.10
RESIDUAL_SLACK = 0.05
#: A share within float rounding of a threshold is at it (0.9 / 1 - 1 is -0.0999...98).
ROUNDING = 1e-9
RESIDUAL_KEPT = (
    "acceptable_rate",
    "completion_rate",
    "seam_rms_mm",
    "seam_max_settled_mm",
    "speed_rmse_mm_s",
    "speed_max_err_settled_mm_s",
    "p0_drift_max_mm",
    "energy_j",
)


def worsening(stat: str, mine: float, base: float) -> float:
    """How much worse `mine` is than `base` on `stat`: a share of the base's value (negative:
    better); for a rate, the points it is below the base's rate."""
    if STAT_BY_NAME[stat].higher_is_better:
        return base - mine
    return (mine - base) / abs(base) if base else (0.0 if mine == base else float("inf"))


def against_table(summaries: list[Path], base: str) -> str:
    """Each policy of benchmark summary.csv files against `base`, scenario by scenario, as the
    residual target reads: the apex statistics' change (target: ≤ -RESIDUAL_GAIN) and every
    RESIDUAL_KEPT statistic worse by more than RESIDUAL_SLACK."""
    rows_by: dict[tuple[str, str], dict[str, str]] = {}
    for path in summaries:
        with open(path) as f:
            for r in csv.DictReader(f):
                rows_by[(r["policy"], r["scenario"])] = r
    scenarios = list(dict.fromkeys(s for _, s in rows_by))
    policies = [p for p in dict.fromkeys(p for p, _ in rows_by) if p != base]
    if not any(p == base for p, _ in rows_by):
        raise ValueError(f"invalid base = {base!r}: no row of it in {[str(p) for p in summaries]}")
    out = []
    for policy in policies:
        table, met = [], 0
        for scenario in scenarios:
            mine, ref = rows_by.get((policy, scenario)), rows_by.get((base, scenario))
            if mine is None or ref is None:
                continue
            apex = [worsening(k, float(mine[k]), float(ref[k])) for k in RESIDUAL_APEX]
            worse = {k: worsening(k, float(mine[k]), float(ref[k])) for k in RESIDUAL_KEPT}
            over = [
                f"{STAT_BY_NAME[k].header} {_worse_text(k, w)}"
                for k, w in worse.items()
                if w > RESIDUAL_SLACK + ROUNDING
            ]
            ok = all(a <= -RESIDUAL_GAIN + ROUNDING for a in apex) and not over
            met += ok
            table.append(
                [scenario, *(f"{100 * a:+.0f}%" for a in apex), "; ".join(over) or "—", "yes" if ok else "no"]
            )
        header = [
            "scenario",
            *(f"{STAT_BY_NAME[k].header} vs {base}" for k in RESIDUAL_APEX),
            f"worse than {base} by > {RESIDUAL_SLACK:.0%}",
            "target met",
        ]
        out += [f"### {policy} against {base}: target met in {met} of {len(table)} scenarios", ""]
        out += [*markdown.table(header, table), ""]
    return "\n".join(out).rstrip() + "\n"


def _worse_text(stat: str, w: float) -> str:
    return f"{100 * w:.0f} points lower" if STAT_BY_NAME[stat].higher_is_better else f"+{100 * w:.0f}%"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m agents.benchmark",
        description=plain_doc(__doc__),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "--episodes",
        type=positive_int,
        default=100,
        help="seeded episodes per policy and scenario (default 100)",
    )
    ap.add_argument(
        "--out", type=Path, default=Path("out/benchmark"), help="output directory (default out/benchmark)"
    )
    ap.add_argument("--env", default=DEFAULT_ENV, help=f"env id (default {DEFAULT_ENV})")
    ap.add_argument(
        "--policies", nargs="*", default=None, help="default: paper, tuned and every pretrained algo"
    )
    ap.add_argument(
        "--scenarios",
        nargs="*",
        default=None,
        choices=list(SCENARIOS) + list(GENERALISATION),
        help="scenarios to run (default: all)",
    )
    ap.add_argument("--no-generalisation", action="store_true", help="skip the generalisation table")
    ap.add_argument(
        "--no-tradeoff", action="store_true", help="skip the trade-off picture's MPC weight sweep"
    )
    ap.add_argument(
        "--seam-tolerance-mm",
        type=float,
        default=None,
        help="acceptable weld's seam tolerance (default 1.5 mm)",
    )
    ap.add_argument(
        "--speed-band",
        type=float,
        default=None,
        help="acceptable weld's weld-speed band, a share of v_ref (default 0.1)",
    )
    ap.add_argument("--train", action="store_true", help="retrain the shipped agents from the configs first")
    ap.add_argument(
        "--table",
        type=Path,
        nargs="+",
        metavar="SUMMARY_CSV",
        help="only print the acceptable-weld rates of earlier runs' summary.csv, side by side",
    )
    ap.add_argument("--stat", default="acceptable_rate", choices=sorted(STAT_BY_NAME), help="with --table")
    ap.add_argument(
        "--aggregate",
        action="store_true",
        help="with --table: add each run's worst case and mean over its scenarios "
        f"but {', '.join(AGGREGATE_EXCLUDES)}",
    )
    ap.add_argument(
        "--against",
        metavar="BASE",
        help="with --table: each policy against BASE scenario by scenario, as the residual target "
        f"reads (apex ≥ {100 * RESIDUAL_GAIN:.0f}%% lower, "
        f"no other statistic > {100 * RESIDUAL_SLACK:.0f}%% worse)",
    )
    add_jobs_argument(ap)
    distributed.add_arguments(ap)
    args = ap.parse_args(argv)
    if args.against is not None and not args.table:
        ap.error("--against needs --table")
    if args.jobs > 1 and args.ray is not None:
        ap.error("--jobs and --ray are exclusive: Ray places the work itself")
    if args.table and args.against is not None:
        print(against_table(args.table, args.against))
        return
    if args.table:
        print(acceptable_table(args.table, args.stat, args.aggregate))
        return
    if args.train:
        from agents.train import train

        # The RL agents, each on its own env; the imitated policies' recipes are agents.imitate's.
        for agent in available_policies(args.env)[len(ANALYTIC) :]:
            if agent in AGENTS:
                train(agent, AGENTS[agent].env_id or args.env, seed=0, export=True, progress_bar=False)
    run(
        args.episodes,
        args.out,
        args.env,
        args.policies,
        args.scenarios,
        not args.no_generalisation,
        args.ray,
        args.ray_block,
        args.seam_tolerance_mm,
        args.speed_band,
        not args.no_tradeoff,
        args.jobs,
    )


if __name__ == "__main__":
    run_command(main, "python -m agents.benchmark")
