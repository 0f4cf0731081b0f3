"""A CornerTurn-v3 policy's weld speed at another control period than the 0.1 s it was
trained at: per seeded nominal episode, how it ended, and the tip's weld speed (step info
``weld_speed_mm_s``) sampled every 0.5 s, optionally with the policy queried only every
``--hold`` steps and its action held in between (a learned part run at its training period
beside a faster loop). The env gets the policy's own options.

    .venv/bin/python benchmarks/control_period_response.py --policy residual_mpc
        [--control-dt 0.01] [--hold 10] [--episodes 4]

``--policy`` is anything agents.policies.load_policy takes (a shipped agent, a run directory
of agents.train such as runs/residual_mpc/warm_seed2, an analytic policy). Prints a Markdown
table.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

import numpy as np

from agents.cli_args import positive_float, positive_int
from agents.evaluate import episode_limit
from agents.policies import load_policy, one_torch_thread
from agents.scenarios import SEED_BASE

ENV_ID = "LatticeWeld/CornerTurn-v3"


def main() -> None:
    import gymnasium as gym

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", required=True)
    ap.add_argument("--control-dt", type=positive_float, default=0.01, help="control period, s")
    ap.add_argument("--hold", type=positive_int, default=1, help="steps each action is held")
    ap.add_argument("--episodes", type=positive_int, default=4)
    args = ap.parse_args()
    policy = load_policy(args.policy, ENV_ID)
    options = {**getattr(policy, "env_kwargs", {}), "control_dt": args.control_dt}
    options["max_episode_steps"] = episode_limit(ENV_ID, options)
    n = args.episodes
    venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **options)
    step_dt = options.get("action_period") or args.control_dt  # the time one step covers
    bind = getattr(policy, "bind", None)
    if bind is not None:
        policy = bind(venv)
    obs, _ = venv.reset(seed=SEED_BASE)
    start, done = np.ones(n, bool), np.zeros(n, bool)
    speeds: list[list[float]] = [[] for _ in range(n)]
    ends: list[str] = [""] * n
    action = None
    with one_torch_thread():
        for step in range(options["max_episode_steps"]):
            if action is None or step % args.hold == 0:
                action, _ = policy.predict(obs, episode_start=start, deterministic=True)
            obs, _, terminated, truncated, info = venv.step(action)
            for i in np.flatnonzero(~done):
                speeds[i].append(float(info["weld_speed_mm_s"][i]))
                if terminated[i] or truncated[i]:
                    done[i], ends[i] = (
                        True,
                        f"{info['termination_reason'][i]} at {len(speeds[i]) * step_dt:.1f} s",
                    )
            start = terminated | truncated
            if done.all():
                break
    every = max(1, round(0.5 / step_dt))
    print(
        f"`{args.policy}` at control_dt = {args.control_dt:g} s, a step of {step_dt:g} s,"
        f" each action held {args.hold} step(s):"
    )
    print()
    print("| seed | end | weld speed every 0.5 s (mm/s) |")
    print("|---|---|---|")
    for row in range(n):
        shown = " ".join(f"{v:.2f}" for v in speeds[row][every - 1 :: every])
        print(f"| {SEED_BASE + row} | {ends[row] or 'running'} | {shown} |")


if __name__ == "__main__":
    main()
