"""What ``sampling="control_step"`` changes: the benchmark's statistics of the same policies
on the same seeded episodes under both samplings, and the wall time of each evaluation.

    .venv/bin/python benchmarks/sampling_agreement.py [--episodes 100] [--policies paper tuned ppo]

Prints one Markdown table per scenario (rows: policy and sampling) and the median wall-time
ratio of the evaluations (substep / control_step, the same episodes, the same run).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

from agents.evaluate import SUMMARY, evaluate, summarize, summary_table  # noqa: E402
from agents.scenarios import SCENARIOS  # noqa: E402

SAMPLINGS = ("substep", "control_step")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--policies", nargs="+", default=["paper", "tuned", "ppo"])
    ap.add_argument("--scenarios", nargs="+", default=["nominal", "sensor_noise"], choices=sorted(SCENARIOS))
    args = ap.parse_args(argv)
    ratios = []
    for scenario in args.scenarios:
        rows = []
        for policy in args.policies:
            seconds = {}
            for sampling in SAMPLINGS:
                options = {**SCENARIOS[scenario], "sampling": sampling}
                t0 = time.perf_counter()
                episodes = evaluate(policy, options, episodes=args.episodes)
                seconds[sampling] = time.perf_counter() - t0
                rows.append({"policy": f"{policy}, {sampling}", **summarize(episodes)})
            ratios.append(seconds["substep"] / seconds["control_step"])
        print(f"\n{scenario}, {args.episodes} seeded episodes:\n")
        print("\n".join(summary_table(rows, list(SUMMARY))))
    print(
        f"\nWall time of an evaluation, substep / control_step: median {statistics.median(ratios):.2f}x "
        f"over {len(ratios)} (policy, scenario) pairs (includes the policies' own inference)."
    )


if __name__ == "__main__":
    main()
