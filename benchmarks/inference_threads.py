"""Learned inference on one torch thread against torch's default: the time of one
deterministic action for a 100-env batch (agents.policies.LearnedPolicy.deterministic_action,
as the benchmark's loop calls it), medians of interleaved repeats, and whether the actions
are the same bit for bit. agents.evaluate runs inference on one thread
(agents.policies.one_torch_thread) because the env's pool steps on the cores.

    .venv/bin/python benchmarks/inference_threads.py [--policy dagger_mpc] [--repeats 9]

Prints a Markdown table. Run it on idle cores and beside other work: torch's threads cost
most where the cores are busy.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

import numpy as np
import torch

from agents.cli_args import positive_int
from agents.policies import load_policy

ENV_ID = "LatticeWeld/CornerTurn-v3"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", default="dagger_mpc", help="a learned policy (agents.policies.load_policy)")
    ap.add_argument("--repeats", type=positive_int, default=9, help="interleaved repeats per thread count")
    ap.add_argument("--calls", type=positive_int, default=200, help="actions per repeat")
    args = ap.parse_args()
    policy = load_policy(args.policy, ENV_ID)
    width = policy.model.observation_space.shape[0]
    x = np.random.default_rng(0).normal(size=(100, width)).astype(np.float32)
    default = torch.get_num_threads()
    counts = sorted({1, default})
    times: dict[int, list[float]] = {n: [] for n in counts}
    actions: dict[int, np.ndarray] = {}
    for _ in range(args.repeats):
        for n in counts:
            torch.set_num_threads(n)
            actions[n] = policy.deterministic_action(x)
            t = time.perf_counter()
            for _ in range(args.calls):
                policy.deterministic_action(x)
            times[n].append((time.perf_counter() - t) / args.calls)
    torch.set_num_threads(default)
    one = float(np.median(times[1]))
    print(f"| torch threads | {args.policy}, 100 envs: ms per action | ratio to 1 thread |")
    print("|---|---|---|")
    for n in counts:
        med = float(np.median(times[n]))
        print(f"| {n} | {med * 1e3:.3f} | {med / one:.2f} |")
    same = all(np.array_equal(actions[counts[0]], a) for a in actions.values())
    print(f"\nActions bit-identical across thread counts: {same}")


if __name__ == "__main__":
    main()
