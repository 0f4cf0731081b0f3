"""Where the main job's time goes: the control steps of every episode the corner and cell
benchmarks of ``scripts/main.sh`` scored, per scenario, from their episodes.csv (an
episode's duration over its scenario's control period; the steps of envs that finished
first and kept stepping until the batch was done are not counted).

    .venv/bin/python benchmarks/main_job_steps.py [--corner out/benchmark] [--cell out/cell_benchmark]

Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

from agents.scenarios import GENERALISATION, SCENARIOS

#: The control period a scenario runs at, s: its own ``control_dt``, else the tasks' 0.1 s.
DEFAULT_CONTROL_DT = 0.1


def steps_per_scenario(run: Path) -> dict[str, float]:
    named = SCENARIOS | GENERALISATION
    steps: dict[str, float] = defaultdict(float)
    with open(run / "episodes.csv") as f:
        for row in csv.DictReader(f):
            dt = named[row["scenario"]].get("control_dt", DEFAULT_CONTROL_DT)
            steps[row["scenario"]] += float(row["duration_s"]) / dt
    return steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--corner", type=Path, default=Path("out/benchmark"), help="the corner benchmark's run")
    ap.add_argument("--cell", type=Path, default=Path("out/cell_benchmark"), help="the cell benchmark's run")
    args = ap.parse_args()
    print("| benchmark | scenario | control steps (millions) | share of the benchmark |")
    print("|---|---|---|---|")
    for name, run in (("corner", args.corner), ("cell", args.cell)):
        steps = steps_per_scenario(run)
        total = sum(steps.values())
        for scenario, n in sorted(steps.items(), key=lambda kv: -kv[1]):
            print(f"| {name} | {scenario} | {n / 1e6:.2f} | {n / total:.0%} |")
        print(f"| {name} | all | {total / 1e6:.2f} | 100% |")


if __name__ == "__main__":
    main()
