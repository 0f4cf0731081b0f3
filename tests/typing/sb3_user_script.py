"""A small user script that mypy checks in CI (scripts/lint.sh): the analytic and learned
policies satisfy SB3's PolicyPredictor protocol, so evaluate_policy accepts them."""

from __future__ import annotations

import latticeweld as lw
from latticeweld.sb3 import LatticeWeldVecEnv
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.type_aliases import PolicyPredictor
from stable_baselines3.common.vec_env import VecMonitor

from agents.common import pretrained_dir
from agents.policies import LearnedPolicy


def main() -> None:
    venv = VecMonitor(LatticeWeldVecEnv("LatticeWeld/CornerTurn-v2", num_envs=4))
    paper: PolicyPredictor = lw.PaperPolicy(venv)
    tuned: PolicyPredictor = lw.TunedPolicy(venv)
    learned: PolicyPredictor = LearnedPolicy(pretrained_dir("ppo"))
    for policy in (paper, tuned, learned):
        mean, std = evaluate_policy(policy, venv, n_eval_episodes=4)
        print(f"{mean:.1f} +/- {std:.1f}")


if __name__ == "__main__":
    main()
