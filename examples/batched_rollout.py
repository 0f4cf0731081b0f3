"""A 4096-env batched rollout with the analytic policy: env and controller both in Rust,
across threads; prints completion and throughput.

    .venv/bin/python examples/batched_rollout.py --num-envs 4096
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import latticeweld as lw
import numpy as np
from gymnasium.vector import AutoresetMode


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--num-envs", type=int, default=4096, help="envs stepped together")
    ap.add_argument("--steps", type=int, default=1200, help="control steps (1200: one whole corner)")
    args = ap.parse_args(argv)
    # SAME_STEP: an ended env is reset within the step, so the next observation starts its new
    # episode and episode_start tells the controller to reset. autoreset_mode is a keyword of
    # make_vec (passed to the vector env), not part of vector_kwargs.
    venv = gym.make_vec(
        "LatticeWeld/CornerTurn-v2",
        num_envs=args.num_envs,
        vectorization_mode="vector_entry_point",
        autoreset_mode=AutoresetMode.SAME_STEP,
    )
    policy = lw.TunedPolicy(venv)
    obs, _ = venv.reset(seed=0)
    episode_start = np.ones(args.num_envs, dtype=bool)
    outcomes: list[str] = []
    t0 = time.perf_counter()
    for _ in range(args.steps):
        actions, _ = policy.predict(obs, episode_start=episode_start)
        obs, _, terminated, truncated, info = venv.step(actions)
        episode_start = terminated | truncated
        if "final_info" in info:
            end = info["final_info"]
            outcomes += list(end["termination_reason"][end["_termination_reason"]])
    wall = time.perf_counter() - t0
    venv.close()
    done = len(outcomes)
    success = sum(r == "success" for r in outcomes)
    rate = args.num_envs * args.steps / wall
    print(f"{args.num_envs} envs x {args.steps} steps in {wall:.2f} s: {rate:,.0f} steps/s")
    print(f"{done} episodes ended, {success} completed the corner")


if __name__ == "__main__":
    main()
