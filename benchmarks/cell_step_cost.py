"""LatticeCell's step cost does not grow with the cell or with the bead laid: the median
time per batched step early and late in an episode, in a small and a large cell.

    .venv/bin/python benchmarks/cell_step_cost.py [--envs 256] [--repeats 5]

Prints the medians and their ratios (late/early, large/small), measured in this run. The
policy is the tuned supervisor, stepped in Rust with the envs (no Python per env).
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import latticeweld as lw
import numpy as np


def step_times(width: float, length: float, n: int, repeats: int) -> tuple[float, float]:
    """Median seconds per batched step over steps 100-600 (early) and 4000-4500 (late)."""
    early, late = [], []
    for _ in range(repeats):
        venv = gym.make_vec(
            "LatticeWeld/LatticeCell-v0",
            num_envs=n,
            vectorization_mode="vector_entry_point",
            cell_width=width,
            cell_length=length,
        )
        policy = lw.TunedPolicy(venv)
        obs, _ = venv.reset(seed=0)
        for k in range(4500):
            actions, _ = policy.predict(obs)
            t0 = time.perf_counter()
            obs, *_ = venv.step(actions)
            dt = time.perf_counter() - t0
            if 100 <= k < 600:
                early.append(dt)
            elif k >= 4000:
                late.append(dt)
        venv.close()
    return statistics.median(early), statistics.median(late)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--envs", type=int, default=256, help="envs per batch (default 256)")
    ap.add_argument("--repeats", type=int, default=3, help="episodes per cell size (default 3)")
    args = ap.parse_args()
    small = step_times(0.8, 1.0, args.envs, args.repeats)
    large = step_times(1.5, 1.5, args.envs, args.repeats)
    print(f"{args.envs} envs, median seconds per batched step (env only), {args.repeats} episodes each")
    for name, (early, late) in (("0.8 m x 1.0 m", small), ("1.5 m x 1.5 m", large)):
        print(
            f"  {name}: early {early * 1e3:.3f} ms, late {late * 1e3:.3f} ms, late/early {late / early:.3f}"
        )
    print(f"  large/small: early {large[0] / small[0]:.3f}, late {large[1] / small[1]:.3f}")
    print(f"  {args.envs / np.mean([small[0], small[1]]):,.0f} env steps/s (small cell)")


if __name__ == "__main__":
    main()
