"""Learned inference through the network's own torch operations
(agents.policies.deterministic_network) against SB3's ``predict``: the time of one
deterministic action for a 100-env batch (agents.policies.LearnedPolicy.deterministic_action,
as the benchmark's loop calls it, on one torch thread), medians of interleaved repeats, their
ratio, and whether the actions are the same bit for bit.

    .venv/bin/python benchmarks/inference_path.py [--repeats 9] [--calls 200]

Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

import numpy as np

from agents.cli_args import positive_int
from agents.policies import LearnedPolicy, load_policy, one_torch_thread

#: (shipped policy, the env it acts on): both PPO widths and SAC.
POLICIES = (
    ("ppo", "LatticeWeld/CornerTurn-v2"),
    ("sac", "LatticeWeld/CornerTurn-v2"),
    ("dagger_mpc", "LatticeWeld/CornerTurn-v3"),
    ("residual_mpc", "LatticeWeld/CornerTurn-v3"),
)


def through_predict(policy: LearnedPolicy) -> None:
    """Makes `policy` act through SB3's ``predict``, as it did before the network path."""
    model = policy.model
    policy._network_of = (model, lambda batch: model.predict(batch, deterministic=True)[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=positive_int, default=9, help="interleaved repeats per path")
    ap.add_argument("--calls", type=positive_int, default=200, help="actions per repeat")
    args = ap.parse_args()
    print("| policy | SB3 predict (µs/action) | network path (µs/action) | speed-up | same bits |")
    print("|---|---|---|---|---|")
    for name, env_id in POLICIES:
        fast, slow = load_policy(name, env_id), load_policy(name, env_id)
        through_predict(slow)
        width = fast.model.observation_space.shape[0]
        x = np.random.default_rng(0).normal(size=(100, width)).astype(np.float32)
        times: dict[str, list[float]] = {"predict": [], "network": []}
        with one_torch_thread():
            same = np.array_equal(fast.deterministic_action(x), slow.deterministic_action(x))
            for _ in range(args.repeats):
                for path, policy in (("predict", slow), ("network", fast)):
                    t0 = time.perf_counter()
                    for _ in range(args.calls):
                        policy.deterministic_action(x)
                    times[path].append((time.perf_counter() - t0) / args.calls * 1e6)
        p, n = (float(np.median(times[k])) for k in ("predict", "network"))
        print(f"| {name} | {p:.0f} | {n:.0f} | {p / n:.2f}× | {'yes' if same else 'no'} |")


if __name__ == "__main__":
    main()
