"""How close the MPC's weights bring its apex to the bound while the weld speed holds the
band: a grid of speed, seam-normal and smoothness weights (and, if given, effort and
turning-point weights; the other settings at their defaults, latticeweld.spec.MPC_DEFAULTS),
each on 100 seeded CornerTurn-v2 episodes of a scenario (default nominal), scored by the
acceptable weld and the vertex peak over the bound v²/(8 a_max) (docs/model.md §8.4), with
the actuator energy and the largest P0 drift beside them.

    .venv/bin/python benchmarks/mpc_weight_sweep.py [--policy mpc_oracle] [--episodes 100] [--jobs 2]
        [--seeds validation|benchmark] [--w-speed 2 3 ...] [--w-normal 1 1.5 ...] [--w-smoothness 0.001 0]
        [--w-effort 1 10 ...] [--w-turning-point 1 ...] [--scenario nominal] [--baseline tuned]

Prints a Markdown table, the frontier's settings in bold: those no other setting beats on
both the acceptable-weld rate and the mean vertex / bound. ``--baseline`` adds a row for an
analytic controller on the same episodes (the energy an expert for a residual on it must
not exceed). Choose settings on the validation seeds (agents.scenarios.VALIDATION_SEED_BASE,
the default) and report them on the benchmark's (``--seeds benchmark``), as a checkpoint is
chosen.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

from agents.cli_args import positive_int
from agents.evaluate import apply_tolerance, evaluate_pairs, summarize
from agents.scenarios import GENERALISATION, SCENARIOS, SEED_BASE, VALIDATION_SEED_BASE

ENV_ID = "LatticeWeld/CornerTurn-v2"
W_SPEED = (2.0, 2.5, 3.0, 3.5, 4.0, 6.0)
W_NORMAL = (1.0, 1.5, 2.0)
W_SMOOTHNESS = (0.001, 0.0)


def main() -> None:
    import latticeweld as lw

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", default="mpc_oracle", choices=("mpc", "mpc_oracle"))
    ap.add_argument("--episodes", type=positive_int, default=100)
    ap.add_argument("--jobs", type=positive_int, default=2, help="settings evaluated at once")
    ap.add_argument("--seeds", choices=("validation", "benchmark"), default="validation")
    ap.add_argument("--w-speed", type=float, nargs="+", default=list(W_SPEED))
    ap.add_argument("--w-normal", type=float, nargs="+", default=list(W_NORMAL))
    ap.add_argument("--w-smoothness", type=float, nargs="+", default=list(W_SMOOTHNESS))
    ap.add_argument("--w-effort", type=float, nargs="+", default=None, help="default: the MPC's")
    ap.add_argument("--w-turning-point", type=float, nargs="+", default=None, help="default: the MPC's")
    ap.add_argument("--scenario", choices=sorted(SCENARIOS | GENERALISATION), default="nominal")
    ap.add_argument("--baseline", choices=("paper", "tuned", "tuned_band"), default=None)
    args = ap.parse_args()
    tol = lw.spec.WELD_TOLERANCES
    seed_base = VALIDATION_SEED_BASE if args.seeds == "validation" else SEED_BASE
    axes = [
        ("w_speed", args.w_speed),
        ("w_normal", args.w_normal),
        ("w_smoothness", args.w_smoothness),
        ("w_effort", args.w_effort),
        ("w_turning_point", args.w_turning_point),
    ]
    axes = [(k, v) for k, v in axes if v is not None]
    grid = list(itertools.product(*(v for _, v in axes)))
    names = [
        f"{args.policy}:" + ",".join(f"{k}={x:g}" for (k, _), x in zip(axes, values, strict=True))
        for values in grid
    ]
    baseline = [] if args.baseline is None else [args.baseline]
    work = [(name, args.scenario) for name in baseline + names]
    rows = []
    for (name, _), (episodes, _) in zip(
        work, evaluate_pairs(work, args.episodes, ENV_ID, args.jobs, seed_base=seed_base), strict=True
    ):
        apply_tolerance(episodes, tol["seam_mm"], tol["speed_band"])
        s = summarize(episodes)
        rows.append(
            (
                name,
                s["acceptable_rate"],
                s["apex_over_bound"],
                s["speed_max_err_settled_mm_s"],
                s["energy_j"],
                s["p0_drift_max_mm"],
            )
        )
    print(f"Scenario `{args.scenario}`, {args.episodes} episodes from seed {seed_base}.\n")
    print(
        "| setting | acceptable weld | vertex / bound | speed max err after start-up (mm/s) "
        "| energy (J) | P0 drift max (mm) |"
    )
    print("|---|---|---|---|---|---|")
    swept = rows[len(baseline) :]
    for name, rate, ratio, speed, energy, drift in rows:
        dominated = name in baseline or any(
            r >= rate and q <= ratio and (r, q) != (rate, ratio) for _, r, q, *_ in swept
        )
        shown = name if dominated else f"**{name}**"
        print(f"| {shown} | {rate:.0%} | {ratio:.2f} | {speed:.3f} | {energy:.1f} | {drift:.2f} |")


if __name__ == "__main__":
    main()
