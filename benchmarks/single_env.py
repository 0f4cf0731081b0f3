"""Single-env step throughput: ``env.unwrapped.step`` of our envs against Gymnasium's own
``Pendulum-v1`` unwrapped step, measured in the same run, plus rendering speed.

    .venv/bin/python benchmarks/single_env.py [--steps 20000] [--repeats 5]

Prints median steps/s over the repeats and the ratio to Pendulum-v1 (target: >= 3x).
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import latticeweld  # noqa: F401
import numpy as np


def steps_per_second(env, steps: int, seed: int = 0) -> float:
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    low, high = env.action_space.low, env.action_space.high
    actions = rng.uniform(low, high, size=(steps, *env.action_space.shape)).astype(env.action_space.dtype)
    actions *= 0.02 if env.action_space.shape == (3,) else 1.0
    step = env.step
    t0 = time.perf_counter()
    for a in actions:
        _, _, te, tr, _ = step(a)
        if te or tr:
            env.reset()
    return steps / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    cases = {
        "Pendulum-v1": lambda: gym.make("Pendulum-v1").unwrapped,
        "LatticeWeld/CornerTurn-v0 (control_dt 0.1 s, 10 RK4 substeps)": lambda: (
            gym.make("LatticeWeld/CornerTurn-v0").unwrapped
        ),
        "LatticeWeld/CornerTurn-v0 (control_dt 0.01 s, 1 substep)": lambda: (
            gym.make("LatticeWeld/CornerTurn-v0", control_dt=0.01).unwrapped
        ),
        "LatticeWeld/StraightSeam-v0 (control_dt 0.1 s)": lambda: (
            gym.make("LatticeWeld/StraightSeam-v0").unwrapped
        ),
    }
    results: dict[str, list[float]] = {k: [] for k in cases}
    envs = {k: make() for k, make in cases.items()}
    for r in range(args.repeats):  # interleaved, so machine noise hits every case alike
        for k, env in envs.items():
            results[k].append(steps_per_second(env, args.steps, seed=r))
    base = statistics.median(results["Pendulum-v1"])
    print("| env (unwrapped step) | median steps/s | ratio to Pendulum-v1 | simulated s per wall s |")
    print("|---|---|---|---|")
    for k, v in results.items():
        med = statistics.median(v)
        dt = 0.05 if k == "Pendulum-v1" else (0.01 if "0.01 s" in k else 0.1)
        print(f"| {k} | {med:,.0f} | {med / base:.2f}x | {med * dt:,.0f} |")

    env = gym.make("LatticeWeld/CornerTurn-v0", render_mode="rgb_array").unwrapped
    env.reset(seed=0)
    for _ in range(100):
        env.step(np.array([-0.002, 0.002, 0.0], np.float32))
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        for _ in range(50):
            env.render()
        times.append(50 / (time.perf_counter() - t0))
    print(f"\nrgb_array render (600x600): median {statistics.median(times):,.0f} frames/s")


if __name__ == "__main__":
    main()
