"""What the measured MPC would do on a learned corner's own path, where the corner fails: the
learner's and the expert's slider input over the last control steps of each failing episode.

    .venv/bin/python benchmarks/expert_on_learner_path.py [--policy dagger_mpc]
        [--scenario init_spread] [--episodes 20] [--steps 15] [--expert mpc:w_speed=20]

Runs the learned policy on the benchmark's seeded episodes of the scenario (CornerTurn-v3,
its own interface), with a measured MPC beside it on the same observations, told the
learner's applied actions (as `agents.imitate` labels a DAgger round): the learner's own
expert (its run's `expert`, the measured `mpc` if it names none) unless `--expert` names
another. The MPC never acts.
For each episode that ends outside the tolerance it prints, over the last `--steps` control
steps before the one that ended it, and that step, the weld speed after each step and both
actions (the two wheel accelerations, the slider input); then, over every failing episode's
last `--steps` steps before its end, the mean slider input of each and the share of steps
where they disagree in sign.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

import gymnasium as gym
import latticeweld as lw
import numpy as np

from agents.common import IMITATION_ENV as ENV_ID
from agents.evaluate import episode_limit
from agents.imitate import expert_of
from agents.policies import load_policy
from agents.scenarios import GENERALISATION, SCENARIOS, SEED_BASE

SLIDER = 2  # the action's slider input (computed-torque actions: two wheel accelerations, the slider)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", default="dagger_mpc", help="a learned policy: agent name or run directory")
    ap.add_argument("--scenario", default="init_spread", choices=sorted(SCENARIOS | GENERALISATION))
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--steps", type=int, default=15, help="control steps shown before each failure")
    ap.add_argument("--expert", default=None, help="the MPC beside it (default: the learner's own expert)")
    a = ap.parse_args()
    learner = load_policy(a.policy, ENV_ID)
    expert_name = a.expert or getattr(learner, "meta", {}).get("config", {}).get("expert", "mpc")
    oracle, settings = expert_of(expert_name)
    options = {**getattr(learner, "env_kwargs", {}), **(SCENARIOS | GENERALISATION)[a.scenario]}
    options.setdefault("max_episode_steps", episode_limit(ENV_ID, options))
    venv = gym.make_vec(ENV_ID, num_envs=a.episodes, vectorization_mode="vector_entry_point", **options)
    expert = lw.MpcPolicy(venv, oracle=oracle, settings=settings)
    obs, _ = venv.reset(seed=SEED_BASE)
    start = np.ones(a.episodes, bool)
    done = np.zeros(a.episodes, bool)
    trace: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # (learner, expert, weld speed after)
    welding: list[np.ndarray] = []  # the expert's actions at every step of every running episode
    ends: dict[int, tuple[int, str]] = {}
    for t in range(options["max_episode_steps"]):
        action, _ = learner.predict(obs, episode_start=start, deterministic=True)
        label, _ = expert.predict(obs, episode_start=start)
        expert.record_applied(np.asarray(action, np.float32))
        welding.append(label[~done])
        obs, _, terminated, truncated, info = venv.step(action)
        trace.append((np.array(action, np.float32), np.array(label, np.float32), info["weld_speed_mm_s"]))
        start = terminated | truncated
        for i in np.flatnonzero(start & ~done):
            ends[int(i)] = (t, str(info["termination_reason"][i]))
        done |= start
        if done.all():
            break
    venv.close()
    failing = {i: end for i, end in ends.items() if end[1] != "success"}
    print(f"{a.policy} on {a.scenario}, beside {expert_name}: {len(failing)} of {a.episodes} episodes fail")
    labels_all = np.concatenate(welding)
    print(
        "the expert's actions (wheels, wheels, slider) over every step: median |a| "
        + ", ".join(f"{v:.4f}" for v in np.median(np.abs(labels_all), axis=0))
        + "; std "
        + ", ".join(f"{v:.4f}" for v in labels_all.std(axis=0))
    )
    own, labels = [], []
    for i, (t_end, reason) in sorted(failing.items()):
        print(f"\nseed {SEED_BASE + i}: {reason} at step {t_end}")
        print("step | weld speed after it (mm/s) | learner's action (wheels, slider) | expert's action")
        for t in range(max(0, t_end - a.steps), t_end + 1):
            mine, theirs, speed = trace[t]
            shown = [" ".join(f"{v:+.4f}" for v in act[i]) for act in (mine, theirs)]
            ended = " (it ended here)" if t == t_end else ""
            print(f"{t} | {speed[i]:.3f} | {shown[0]} | {shown[1]}{ended}")
            if t < t_end:  # the statistics cover the steps before the one that ended it
                own.append(mine[i, SLIDER])
                labels.append(theirs[i, SLIDER])
    if own:
        mine_a, theirs_a = np.array(own), np.array(labels)
        print(
            f"\nover the failing episodes' last {a.steps} steps: mean slider input learner "
            f"{mine_a.mean():+.4f}, expert {theirs_a.mean():+.4f}; opposite signs in "
            f"{np.mean(np.sign(mine_a) != np.sign(theirs_a)):.0%} of the steps"
        )


if __name__ == "__main__":
    main()
