"""Compare a learned and the analytic policies on a custom scenario: same seeds, same
observations, the env's own metrics.

    .venv/bin/python examples/compare_policies.py --episodes 100
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

# The benchmark's agents live in the repository (agents/), not in the installed package:
# run from a clone, as the docstring shows, from any working directory.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.evaluate import evaluate, summarize  # noqa: E402

#: A custom scenario: typical sensor noise at half strength and a faster weld (8 mm/s).
SCENARIO = {"noise": 0.5, "v_ref": 0.008}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=100, help="seeded episodes per policy")
    ap.add_argument(
        "--policies", nargs="*", default=["paper", "tuned", "ppo", "residual_ppo"], help="policy names"
    )
    args = ap.parse_args(argv)
    print(f"scenario {SCENARIO}, {args.episodes} episodes per policy")
    print(f"{'policy':<14}{'completion':>11}{'seam RMS mm':>13}{'speed RMSE mm/s':>17}")
    for name in args.policies:
        s = summarize(evaluate(name, SCENARIO, args.episodes))
        print(
            f"{name:<14}{s['completion_rate']:>11.0%}{s['seam_rms_mm']:>13.3f}{s['speed_rmse_mm_s']:>17.3f}"
        )


if __name__ == "__main__":
    main()
