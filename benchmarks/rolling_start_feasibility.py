"""Which disturbances a rolling start (a cell's handover, CornerTurn's ``start_speed``) can be
welded under: the measured MPC's acceptable-weld rate at ``start_speed`` 1 (the speed band
held from the first step) alone and with each of the training distributions' disturbances
at its widest, and how many of its failures end in the first 1.2 s.

    .venv/bin/python benchmarks/rolling_start_feasibility.py [--episodes 50]

The benchmark's seeded episodes (agents.evaluate), on CornerTurn-v3 with a 1500-step limit.
A disturbance under which the MPC fails at the first steps is one no controller on the
robot's measurements is likely to weld: correcting a start-pose error swings the torch along
the seam faster than the band allows. Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

from agents.cli_args import positive_int
from agents.evaluate import evaluate, summarize
from agents.scenarios import GENERALISATION, SCENARIOS

ENV_ID = "LatticeWeld/CornerTurn-v3"
ROLLING = {**GENERALISATION["rolling_start"], "max_episode_steps": 1500}
#: Each disturbance at the widest the training distributions draw it (the benchmark's
#: scenarios where they are the same).
CASES: dict[str, dict[str, Any]] = {
    "alone": {},
    "start spread 1.0": SCENARIOS["init_spread"],
    "start spread 0.5": {"init_spread": 0.5},
    "mismatch 0.2": SCENARIOS["model_mismatch"],
    "noise 1.0": SCENARIOS["sensor_noise"],
    "delay 1 period": {"measurement_delay": 1},
    "actuator lag 10 ms": {"actuator_lag": 0.01},
    "4 mm/s": {"v_ref": 0.004},
    "12 mm/s": {"v_ref": 0.012},
    "x0 = 165 mm": {"turn_offset": 0.165},
    "x0 = 265 mm": {"turn_offset": 0.265},
}
#: Failures within this many control steps count as failing at the start.
EARLY_STEPS = 12


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=positive_int, default=50, help="seeded episodes per case (default 50)")
    args = ap.parse_args(argv)
    print("| rolling start with | `mpc` acceptable | failures in the first 1.2 s |")
    print("|---|---|---|")
    for name, extra in CASES.items():
        rows = evaluate("mpc", {**ROLLING, **extra}, args.episodes, ENV_ID)
        early = sum(1 for r in rows if not r["acceptable_weld"] and r["steps"] <= EARLY_STEPS)
        failed = sum(1 for r in rows if not r["acceptable_weld"])
        print(f"| {name} | {summarize(rows)['acceptable_rate']:.0%} | {early} of {failed} |", flush=True)


if __name__ == "__main__":
    main()
