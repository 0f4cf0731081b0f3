"""What an agents.train run's training rollouts looked like, from its TensorBoard log (SB3's
``rollout/ep_len_mean``, ``rollout/ep_rew_mean`` and ``train/std``): the mean length of the
training episodes that ended, their mean return and the actor's exploration standard
deviation, at about every ``--every`` steps. Validation (eval.csv) runs the deterministic
policy; this is what PPO itself learned from, its exploration included.

    .venv/bin/python benchmarks/training_rollouts.py runs/residual_mpc/warm_seed1 [--every 100000]

Prints a Markdown table per run.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

from agents.cli_args import positive_int

TAGS = ("rollout/ep_len_mean", "rollout/ep_rew_mean", "train/std")


def series(run: Path) -> dict[str, list[tuple[int, float]]]:
    """(step, value) per tag of TAGS from the run's last TensorBoard event file."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    files = sorted((run / "tb").glob("*/events.out.tfevents.*"), key=lambda p: p.stat().st_mtime)
    if not files:
        raise SystemExit(f"invalid run {run}: no TensorBoard log under {run / 'tb'}")
    log = EventAccumulator(str(files[-1]))
    log.Reload()
    have = set(log.Tags()["scalars"])
    return {t: [(e.step, e.value) for e in log.Scalars(t)] if t in have else [] for t in TAGS}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--every", type=positive_int, default=100_000, help="steps between rows")
    args = ap.parse_args()
    for run in args.runs:
        data = series(run)
        print(f"\n{run}\n")
        print("| steps | training episode length (steps) | training return | exploration std |")
        print("|---|---|---|---|")
        next_row = 0
        for k, (step, length) in enumerate(data[TAGS[0]]):
            if step < next_row and k != len(data[TAGS[0]]) - 1:
                continue
            next_row = step + args.every
            ret = data[TAGS[1]][k][1] if k < len(data[TAGS[1]]) else float("nan")
            std = min(data[TAGS[2]], key=lambda e: abs(e[0] - step))[1] if data[TAGS[2]] else float("nan")
            print(f"| {step} | {length:.0f} | {ret:.0f} | {std:.4f} |")


if __name__ == "__main__":
    main()
