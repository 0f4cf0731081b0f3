"""Multi-seed study: train one agent with several seeds, then report every seed's learning
curve (validation completion and return against steps), its time to 95% completion and the
selected checkpoint, as a Markdown table and a PNG.

    .venv/bin/python -m agents.study --agent ppo --seeds 0 1 2 3 4 [--parallel 2] [--out out/study]

Each seed is ``python -m agents.train --agent <agent> --seed <s>`` (same config, same
budget); ``--parallel 2`` runs two at a time on this machine's two cores (wall times are then
those of a shared machine, and the table says so). ``--report-only`` re-reads existing runs.
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from latticeweld import markdown

from agents import common
from agents.cli_args import existing_dir, non_negative_int, positive_int, run_command
from agents.common import AGENTS, DEFAULT_ENV, agent_env, env_name, plain_doc, progress
from agents.evaluate import selection_key


def run_dir(out: Path, agent: str, env_id: str, seed: int) -> Path:
    """Seed s's run, in RL Zoo's layout with exp id s + 1: out/<agent>/<algo>/<EnvName>_<s+1>."""
    return common.run_dir(out / agent, AGENTS[agent].algo, env_id, seed + 1)


def train_seeds(
    agent: str,
    env_id: str,
    seeds: list[int],
    out: Path,
    parallel: int,
    config: Path | None = None,
    timesteps: int | None = None,
) -> None:
    """Trains each seed as its own `agents.train` process, `parallel` at a time (one core each),
    its output in the run's train.log; a failed seed is an error once every seed has ended."""
    from concurrent.futures import ThreadPoolExecutor

    def one(s: int) -> int:
        d = run_dir(out, agent, env_id, s)
        d.mkdir(parents=True, exist_ok=True)
        cmd = [
            sys.executable,
            "-m",
            "agents.train",
            "--agent",
            agent,
            "--env",
            env_id,
            "--seed",
            str(s),
            "--out",
            str(d),
            "--no-progress-bar",
            *(["--config", str(config)] if config else []),
            *(["--timesteps", str(timesteps)] if timesteps else []),
        ]
        print(f"started seed {s}: {' '.join(cmd)}", flush=True)
        with open(d / "train.log", "w") as log:
            return subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT, check=False).returncode

    with ThreadPoolExecutor(max_workers=parallel) as pool:
        codes = dict(zip(seeds, progress(pool.map(one, seeds), len(seeds), "study", "seed"), strict=True))
    failed = {s: c for s, c in codes.items() if c != 0}
    if failed:
        logs = ", ".join(str(run_dir(out, agent, env_id, s) / "train.log") for s in failed)
        raise RuntimeError(f"training failed for seeds {sorted(failed)} (exit codes {failed}); see {logs}")


def read_curve(d: Path) -> list[dict[str, float]]:
    """A run's validations (its eval.csv): an agents.train run, or a directory holding
    eval.csv itself (agents.rllib_ppo's)."""
    path = d / "eval.csv" if (d / "eval.csv").exists() else common.run_files(d)[1] / "eval.csv"
    with open(path) as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def report(agent: str, env_id: str, seeds: list[int], out: Path, parallel: int) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = []
    curves: list[list[dict[str, float]]] = []
    fig, ax = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    # The validation the runs actually used (their configs), not an assumed 100 episodes.
    episodes: set[int] = set()
    for s in seeds:
        d = run_dir(out, agent, env_id, s)
        curve = read_curve(d)
        meta = json.loads((common.run_files(d)[1] / "meta.json").read_text())
        episodes.add(int(meta["config"].get("eval_episodes", 100)))
        curves.append(curve)
        steps = [r["timesteps"] for r in curve]
        style = {"marker": ".", "lw": 0.8, "alpha": 0.6, "label": f"seed {s}"}
        line = ax[0].plot(steps, [100 * r["completion_rate"] for r in curve], **style)[0]
        if all("acceptable_rate" in r for r in curve):
            acceptable = [100 * r["acceptable_rate"] for r in curve]
            ax[0].plot(steps, acceptable, ls="--", lw=0.8, color=line.get_color(), alpha=0.6)
        ax[1].plot(steps, [r["episode_return"] for r in curve], **style)
        first = next((r for r in curve if r["completion_rate"] >= 0.95), None)
        best = max(curve, key=selection_key)
        rows.append(
            {
                "seed": s,
                "steps_to_95": int(first["timesteps"]) if first else None,
                "wall_s_to_95": first["wall_s"] if first else None,
                "selected_steps": int(meta["selected_timesteps"]),
                "selected_acceptable": best.get("acceptable_rate"),
                "selected_completion": best["completion_rate"],
                "selected_seam_rms_mm": best["seam_rms_mm"],
                "selected_speed_rmse_mm_s": best["speed_rmse_mm_s"],
                "final_completion": curve[-1]["completion_rate"],
                "budget_steps": int(meta["timesteps"]),
                "wall_s": meta["wall_time_s"],
            }
        )
    # Every seed validated at the same steps: their median and min-max band over the seeds.
    steps = [r["timesteps"] for r in curves[0]] if curves else []
    if len(curves) > 1 and all([r["timesteps"] for r in c] == steps for c in curves):
        for a, key, scale in ((ax[0], "completion_rate", 100.0), (ax[1], "episode_return", 1.0)):
            values = scale * np.array([[r[key] for r in c] for c in curves])
            band = {"color": "0.5", "alpha": 0.2, "label": "seeds' range"}
            a.fill_between(steps, values.min(axis=0), values.max(axis=0), **band)
            a.plot(steps, np.median(values, axis=0), color="k", lw=2, label="median over seeds")
    n_eval = "/".join(str(e) for e in sorted(episodes))
    ax[0].set(
        xlabel="training steps",
        ylabel="validation completion (%); dashed: acceptable welds",
        title=f"{agent} on {env_id}",
    )
    ax[1].set(xlabel="training steps", ylabel=f"validation return ({n_eval} seeded episodes)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    png = out / f"{agent}-{env_name(env_id)}-curves.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)

    def f(v, fmt):
        return "—" if v is None else format(v, fmt)

    lines = [
        f"# {agent} on {env_id}: {len(seeds)} training seeds",
        "",
        f"Validation: {n_eval} seeded nominal episodes (seeds from 20000) every `eval_freq` steps; the"
        " selected checkpoint is the best (acceptable-weld rate, completion, return) among them."
        + (
            f" Seeds ran {parallel} at a time on 2 cores, so wall times are those of a shared machine."
            if parallel > 1
            else ""
        ),
        "",
    ]
    lines += markdown.table(
        [
            "seed",
            "steps to ≥95%",
            "wall s to ≥95%",
            "selected at",
            "selected acceptable",
            "selected completion",
            "seam RMS (mm)",
            "speed RMSE (mm/s)",
            "final completion",
            "budget",
            "wall s",
        ],
        [
            [
                r["seed"],
                f(r["steps_to_95"], ","),
                f(r["wall_s_to_95"], ".0f"),
                f"{r['selected_steps']:,}",
                f(r["selected_acceptable"], ".0%"),
                f"{r['selected_completion']:.0%}",
                f"{r['selected_seam_rms_mm']:.3f}",
                f"{r['selected_speed_rmse_mm_s']:.3f}",
                f"{r['final_completion']:.0%}",
                f"{r['budget_steps']:,}",
                f"{r['wall_s']:.0f}",
            ]
            for r in rows
        ],
    )
    ok = sum(1 for r in rows if r["selected_completion"] >= 0.95)
    lines += ["", f"{ok} of {len(rows)} seeds reach ≥ 95% validation completion. Curves: `{png.name}`.", ""]
    md = out / f"{agent}-{env_name(env_id)}-seeds.md"
    md.write_text("\n".join(lines))
    (out / f"{agent}-{env_name(env_id)}-seeds.json").write_text(json.dumps(rows, indent=1))
    print("\n".join(lines))
    return md


def curve_table(run: Path, every: int = 1) -> str:
    """One run's learning curve (its eval.csv: every ``every``-th validation, and the last) as
    a Markdown table (`run` as :func:`read_curve` takes it)."""
    rows = read_curve(run)
    rows = [r for i, r in enumerate(rows) if i % every == every - 1 or i == len(rows) - 1]
    lines = markdown.table(
        ["steps", "wall s", "acceptable", "completion", "return", "seam RMS (mm)", "speed RMSE (mm/s)"]
        + ["P0 drift max (mm)"],
        [
            [
                f"{int(r['timesteps']):,}",
                f"{r['wall_s']:.0f}",
                f"{r['acceptable_rate']:.0%}" if "acceptable_rate" in r else "—",
                f"{r['completion_rate']:.0%}",
                f"{r['episode_return']:.0f}",
                f"{r['seam_rms_mm']:.3f}",
                f"{r['speed_rmse_mm_s']:.3f}",
                f"{r['p0_drift_max_mm']:.1f}",
            ]
            for r in rows
        ],
    )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m agents.study",
        description=plain_doc(__doc__),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--agent", choices=sorted(AGENTS), required=True, help="agent to train")
    ap.add_argument("--env", default=None, help=f"env id (default: the agent's own, {DEFAULT_ENV} for most)")
    ap.add_argument(
        "--seeds",
        type=non_negative_int,
        nargs="+",
        default=[0, 1, 2, 3, 4],
        help="training seeds (default 0 1 2 3 4)",
    )
    ap.add_argument(
        "--parallel",
        type=positive_int,
        default=1,
        help="training runs at once (default 1; each uses one core)",
    )
    ap.add_argument(
        "--out", type=Path, default=Path("out/study"), help="output directory (default out/study)"
    )
    ap.add_argument("--report-only", action="store_true", help="only rebuild the report from existing runs")
    ap.add_argument(
        "--timesteps", type=positive_int, default=None, help="training steps per seed (default: the config's)"
    )
    ap.add_argument(
        "--config", type=Path, default=None, help="a config file other than agents/configs/<agent>.yml"
    )
    ap.add_argument(
        "--export-best",
        action="store_true",
        help="ship the seed whose selected checkpoint validated best (acceptable welds, completion, return)",
    )
    ap.add_argument(
        "--curve-table",
        type=existing_dir,
        metavar="RUN",
        help="only print the learning curve of one run directory as a Markdown table",
    )
    ap.add_argument("--every", type=positive_int, default=1, help="with --curve-table: every k-th validation")
    args = ap.parse_args(argv)
    env_id = args.env or agent_env(args.agent)
    if args.curve_table:
        print(curve_table(args.curve_table, args.every))
        return
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.report_only:
        train_seeds(args.agent, env_id, args.seeds, args.out, args.parallel, args.config, args.timesteps)
    report(args.agent, env_id, args.seeds, args.out, args.parallel)
    if args.export_best:
        from agents.train import export_run

        seed = best_seed(args.agent, env_id, args.seeds, args.out)
        print(f"the best seed is {seed}")
        export_run(run_dir(args.out, args.agent, env_id, seed), args.agent, env_id)


def best_seed(agent: str, env_id: str, seeds: list[int], out: Path) -> int:
    """The seed whose selected checkpoint has the best validation (agents.evaluate.selection_key)."""

    def key(s: int) -> tuple[float, ...]:
        v = json.loads((common.run_files(run_dir(out, agent, env_id, s))[1] / "meta.json").read_text())
        return selection_key(v["selected_validation"])

    return max(seeds, key=key)


if __name__ == "__main__":
    run_command(main, "python -m agents.study")
