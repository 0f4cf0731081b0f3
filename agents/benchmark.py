"""The learned-vs-analytic benchmark: every policy on the same seeded episodes of every
scenario, scored by the env's own metrics. The project's main job.

    .venv/bin/python -m agents.benchmark [--episodes 100] [--out out/benchmark] [--train]

Policies: the paper's controllers, the tuned analytic controller and each learned policy in
agents/pretrained/ (``--train`` retrains them first from agents/configs/). Writes
summary.md, summary.csv, episodes.csv, timeseries.png (one nominal episode per policy in the
paper's Fig. 6 layout) and boxplots.png to the output directory.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path
from typing import Any

import numpy as np

from agents import distributed
from agents.common import AGENTS, DEFAULT_ENV, env_name, plain_doc, pretrained_dir, run_files
from agents.evaluate import (
    CELL_STATS,
    GENERALISATION,
    SCENARIOS,
    SEED_BASE,
    STAT_BY_NAME,
    SUMMARY,
    evaluate,
    load_policy,
    summarize,
    summary_table,
)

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
ANALYTIC = ("paper", "tuned")


def better(stat: str, a: float, b: float) -> bool:
    """Whether value `a` of statistic `stat` is strictly better than `b` (beyond rounding)."""
    tol = 1e-9 * max(abs(a), abs(b), 1.0)
    return a > b + tol if STAT_BY_NAME[stat].higher_is_better else a < b - tol


def comparison_lines(rows: list[dict[str, Any]], scenarios: list[str]) -> list[str]:
    """Per learned policy and scenario: the statistics on which it is worse than the paper's
    controller, and those on which it is ahead of the tuned one."""
    at = {(r["policy"], r["scenario"]): r for r in rows}
    learned = [p for p in dict.fromkeys(r["policy"] for r in rows) if p not in ANALYTIC]
    lines = [
        "## Learned against analytic, statistic by statistic",
        "",
        "Compared: " + ", ".join(STAT_BY_NAME[s].header for s in COMPARED) + ".",
        "",
        "| policy | scenario | worse than the paper's controller on | ahead of the tuned controller on |",
        "|---|---|---|---|",
    ]
    for p in learned:
        for s in scenarios:
            mine, paper, tuned = at.get((p, s)), at.get(("paper", s)), at.get(("tuned", s))
            if mine is None or paper is None or tuned is None:
                continue
            worse = [STAT_BY_NAME[k].header for k in COMPARED if better(k, paper[k], mine[k])]
            ahead = [STAT_BY_NAME[k].header for k in COMPARED if better(k, mine[k], tuned[k])]
            lines.append(f"| {p} | {s} | {', '.join(worse) or '—'} | {', '.join(ahead) or '—'} |")
    return lines


def available_policies(env_id: str) -> list[str]:
    learned = [a for a in AGENTS if run_files(pretrained_dir(a, env_id))[0].exists()]
    return ["paper", "tuned", *learned]


def timeseries(policy_name: str, env_id: str, seed: int) -> dict[str, np.ndarray]:
    """One nominal episode with the signals of the paper's Fig. 6, all from the env's public
    API: the step info (true weld speed, applied torques), the observation (measured x_s) and
    the documented true state (yaw rate, slider)."""
    import gymnasium as gym

    policy = load_policy(policy_name, env_id)
    env = gym.make(env_id, **getattr(policy, "env_kwargs", {})).unwrapped
    if policy_name in ("paper", "tuned"):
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


def plot_timeseries(series: dict[str, dict[str, np.ndarray]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(3, 2, figsize=(12, 10), constrained_layout=True)
    ax = ax.ravel()
    for name, d in series.items():
        t = d["t"]
        ax[0].plot(t, d["v_weld"], label=name)
        ax[1].plot(t, d["phi_dot"], label=name)
        ax[2].plot(t, d["tau_r"], label=f"{name} right")
        ax[3].plot(t, d["x_s_mm"], label=name)
        ax[4].plot(t, d["x_ts_mm"], label=name)
        ax[5].plot(t, d["tau_s"], label=name)
    ax[0].axhline(7.5, color="k", ls=":", lw=1)
    ax[3].axhline(80, color="k", ls=":", lw=1)
    titles = [
        ("(a) weld speed (true, from geometry)", "mm/s"),
        ("(b) angular velocity", "rad/s"),
        ("(c) right-wheel torque", "N m"),
        ("(d) seam sensor x_s (measured)", "mm"),
        ("(e) slider x_ts", "mm"),
        ("(f) slider input tau_s", "N m (paper units)"),
    ]
    for a, (title, unit) in zip(ax, titles, strict=True):
        a.set(title=title, ylabel=unit, xlabel="t (s)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(f"{env_name(DEFAULT_ENV)}, nominal, seed {SEED_BASE}: one episode per policy")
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


def apex_bound_mm(v_ref: float = 0.0075) -> float:
    """The seam error's lower bound at the apex, v²/(8 a_max), a_max = C_m τ_s,max (docs/model.md §8.4)."""
    import latticeweld as lw

    p = lw.RobotParams()
    a_max = p.r_p / p.j_slider * 400.0
    return v_ref**2 / (8 * a_max) * 1e3


def run(
    episodes: int,
    out: Path,
    env_id: str,
    policies: list[str] | None,
    scenarios: list[str] | None,
    generalisation: bool = True,
    ray_address: str | None = None,
    ray_block: int = 25,
) -> Path:
    """Runs the benchmark; with `ray_address` ("local" or a cluster's address) every
    (policy, scenario, block of `ray_block` seeds) is a Ray task (agents.distributed)."""
    out.mkdir(parents=True, exist_ok=True)
    policies = policies or available_policies(env_id)
    scenarios = scenarios or list(SCENARIOS)
    if generalisation:
        scenarios = scenarios + [g for g in GENERALISATION if g not in scenarios]
    per_episode: dict[tuple[str, str], list[dict[str, Any]]] = {}
    summary_rows = []
    t0 = time.perf_counter()
    work = [(p, s) for s in scenarios for p in policies]
    if ray_address is not None:
        distributed.init(ray_address)
        results = distributed.evaluate_many(work, episodes, env_id, ray_block)
    else:
        results = (evaluate(p, s, episodes, env_id) for p, s in work)
    for (p, s), rows in zip(work, results, strict=True):
        per_episode[(p, s)] = rows
        summary_rows.append({"scenario": s, "policy": p, **summarize(rows)})
        print(f"{s:>15} {p:>6}: completion {summary_rows[-1]['completion_rate']:.0%}", flush=True)
    elapsed = time.perf_counter() - t0

    with open(out / "episodes.csv", "w", newline="") as f:
        keys = ["scenario", "policy", *per_episode[next(iter(per_episode))][0].keys()]
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for (p, s), rows in per_episode.items():
            for r in rows:
                w.writerow({"scenario": s, "policy": p, **r})
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(summary_rows[0].keys()))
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
    lines += [
        f"Apex lower bound v²/(8 a_max) at 7.5 mm/s: {apex_bound_mm():.3f} mm (docs/model.md §8.4);"
        " `seam max` of a completed corner is its apex peak.",
        "",
    ]
    for s in scenarios:
        kind = "generalisation, outside the training distribution" if s in GENERALISATION else "scenario"
        lines += [f"## {s} ({kind}): `{SCENARIOS.get(s, GENERALISATION.get(s))}`", ""]
        lines += summary_table([r for r in summary_rows if r["scenario"] == s], COLUMNS)
        lines.append("")
    lines += comparison_lines(summary_rows, scenarios) + [""]
    (out / "summary.md").write_text("\n".join(lines))
    series = {p: timeseries(p, env_id, SEED_BASE) for p in policies}
    plot_timeseries(series, out / "timeseries.png")
    plot_boxes(per_episode, out / "boxplots.png")
    print(f"wrote {out / 'summary.md'}, summary.csv, episodes.csv, timeseries.png, boxplots.png")
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        description=plain_doc(__doc__), formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--episodes", type=int, default=100, help="seeded episodes per policy and scenario (default 100)"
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
    ap.add_argument("--train", action="store_true", help="retrain the shipped agents from the configs first")
    distributed.add_arguments(ap)
    args = ap.parse_args(argv)
    if args.train:
        from agents.train import train

        for agent in available_policies(args.env)[2:]:
            train(agent, args.env, seed=0, export=True, progress_bar=False)
    run(
        args.episodes,
        args.out,
        args.env,
        args.policies,
        args.scenarios,
        not args.no_generalisation,
        args.ray,
        args.ray_block,
    )


if __name__ == "__main__":
    main()
