"""Train PPO on the native batched VecEnv with VecNormalize and an EvalCallback.

    .venv/bin/python examples/train_ppo_native.py --timesteps 2000000 --out runs/example

SB3's EvalCallback copies the training VecNormalize statistics into the evaluation env
(``sync_envs_normalization``) only if the evaluation env is wrapped the same way: wrap it in
VecNormalize too, with ``training=False`` (frozen statistics) and ``norm_reward=False`` (so
the reported returns are the env's). Without that wrapper the callback evaluates the policy
on unnormalised observations, and the scores are meaningless.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import latticeweld  # noqa: F401  (registers the envs)
from latticeweld.sb3 import LatticeWeldVecEnv
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

ENV_ID = "LatticeWeld/CornerTurn-v2"
OPTIONS: dict[str, Any] = {"action_mode": "computed_torque"}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--timesteps", type=int, default=2_000_000, help="training steps (default 2M, ~2 min)")
    ap.add_argument("--eval-freq", type=int, default=100_000, help="steps between evaluations")
    ap.add_argument("--eval-episodes", type=int, default=20, help="episodes per evaluation")
    ap.add_argument("--seed", type=int, default=0, help="training seed")
    ap.add_argument("--out", type=Path, default=Path("runs/example"), help="output directory")
    args = ap.parse_args(argv)

    train_env = LatticeWeldVecEnv(ENV_ID, num_envs=16, **OPTIONS)
    train_env.seed(args.seed)
    venv = VecNormalize(VecMonitor(train_env), gamma=0.999)
    eval_env = VecNormalize(
        VecMonitor(LatticeWeldVecEnv(ENV_ID, num_envs=4, **OPTIONS)), training=False, norm_reward=False
    )
    eval_env.seed(10_000)
    callback = EvalCallback(
        eval_env,
        n_eval_episodes=args.eval_episodes,
        eval_freq=max(1, args.eval_freq // venv.num_envs),  # counted in vector steps
        best_model_save_path=str(args.out),
        deterministic=True,
        verbose=1,
    )
    model = PPO(
        "MlpPolicy",
        venv,
        n_steps=256,
        batch_size=1024,
        gamma=0.999,
        gae_lambda=0.98,
        policy_kwargs={"log_std_init": -2.0, "net_arch": [64, 64]},
        seed=args.seed,
        device="cpu",
    )
    model.learn(total_timesteps=args.timesteps, callback=callback)
    args.out.mkdir(parents=True, exist_ok=True)
    model.save(args.out / "last_model.zip")
    venv.save(str(args.out / "vecnormalize.pkl"))
    print(f"best evaluation return {callback.best_mean_reward:.1f}; saved to {args.out}")


if __name__ == "__main__":
    main()
