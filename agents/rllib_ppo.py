"""PPO with RLlib (new API stack) on CornerTurn (agents.common.DEFAULT_ENV), each env runner
stepping the native batched env, and an SB3-style ``predict`` adapter so the RLlib policy goes
through the same evaluation and benchmark as the SB3 ones.

    .venv/bin/python -m agents.rllib_ppo [--timesteps 2000000] [--out runs/rllib_ppo] [--seed 0]

The hyperparameters follow agents/configs/ppo.yml where RLlib has them: 16 envs, 256-step
rollouts, batch 4096, minibatch 1024, 10 epochs, gamma 0.999, GAE lambda 0.98, lr 3e-4, clip
0.2, no entropy bonus, no KL penalty, value loss weight 0.5, gradient norm clip 0.5, [64, 64]
MLPs, a state-independent log std started at -2, and the config's training-only start-state
curriculum (``train_only_env_kwargs``) on every training env. Rewards
and observations normalised on the env side (Gymnasium's vector NormalizeReward and
NormalizeObservation, as SB3's VecNormalize does); the evaluation applies the training envs'
observation statistics, frozen. Every ``--eval-freq`` steps the policy runs the
100 seeded validation episodes of agents.train (seeds 20000+) and the best checkpoint is kept.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from agents.cli_args import non_negative_int, positive_int, run_command
from agents.common import DEFAULT_ENV, load_config, plain_doc
from agents.policies import RLLIB_ENV_OPTIONS as ENV_OPTIONS
from agents.policies import RLlibPolicy

if TYPE_CHECKING:
    from latticeweld.types import TaskName

ENV_ID = DEFAULT_ENV
ENV_NAME = ENV_ID.replace("/", "-").lower()


def task_name() -> TaskName:
    from latticeweld.spec import TASK_BY_ID

    return cast("TaskName", TASK_BY_ID[ENV_ID].name)


def make_env(ctx: dict[str, Any]):
    """RLlib's env creator: the native batched env when RLlib asks for ``num_envs``."""
    import gymnasium as gym
    import latticeweld as lw

    cfg = dict(ctx)
    n = cfg.pop("num_envs", None)
    gamma = cfg.pop("reward_gamma", None)
    if n is None:
        return lw.CornerTurnEnv(task=task_name(), **cfg)
    normalize_obs = cfg.pop("normalize_obs", False)
    venv: gym.vector.VectorEnv = lw.CornerTurnVectorEnv(num_envs=n, task=task_name(), num_threads=1, **cfg)
    if normalize_obs:
        venv = gym.wrappers.vector.NormalizeObservation(venv)
    if gamma is not None:
        venv = gym.wrappers.vector.NormalizeReward(venv, gamma=gamma)
    return venv


def training_only_options() -> dict[str, Any]:
    """The SB3 PPO config's training-only per-episode options (its start-state curriculum)."""
    return dict(load_config("ppo", ENV_ID).get("train_only_env_kwargs") or {})


def observation_stats(algo) -> tuple[np.ndarray, np.ndarray] | None:
    """The (mean, var) of the training envs' observation normaliser (env runner 1), or None."""
    import gymnasium as gym

    def stats(runner):
        w = getattr(runner, "env", None)
        while w is not None:
            if isinstance(w, gym.wrappers.vector.NormalizeObservation):
                return np.asarray(w.obs_rms.mean), np.asarray(w.obs_rms.var)
            w = getattr(w, "env", None)
        return None

    found = [
        s for s in algo.env_runner_group.foreach_env_runner(stats, local_env_runner=False) if s is not None
    ]
    return found[0] if found else None


def build(seed: int = 0, num_envs: int = 16, num_env_runners: int = 1, normalize_obs: bool = True):
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.tune.registry import register_env

    register_env(ENV_NAME, make_env)
    config = (
        PPOConfig()
        .environment(
            ENV_NAME,
            env_config={
                **ENV_OPTIONS,
                **training_only_options(),
                "reward_gamma": 0.999,
                "normalize_obs": normalize_obs,
            },
        )
        .env_runners(
            num_env_runners=num_env_runners,
            num_envs_per_env_runner=num_envs,
            gym_env_vectorize_mode="vector_entry_point",
            rollout_fragment_length=256,
            num_cpus_per_env_runner=1,
        )
        .learners(num_learners=0)
        .training(
            gamma=0.999,
            lambda_=0.98,
            lr=3e-4,
            train_batch_size_per_learner=256 * num_envs * num_env_runners,
            minibatch_size=1024,
            num_epochs=10,
            clip_param=0.2,
            entropy_coeff=0.0,
            vf_clip_param=1e6,
            # SB3's PPO: no KL penalty, value loss weighted 0.5, gradients clipped at norm 0.5.
            use_kl_loss=False,
            vf_loss_coeff=0.5,
            grad_clip=0.5,
            grad_clip_by="global_norm",
        )
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=[64, 64], free_log_std=True))
        .debugging(seed=seed)
    )
    algo = config.build_algo()
    set_log_std(algo, -2.0)
    return algo


def set_log_std(algo, value: float) -> None:
    """Starts the state-independent log std at `value` (SB3's log_std_init), then syncs."""
    import torch

    module = algo.get_module()
    with torch.no_grad():
        for name, p in module.named_parameters():
            if "log_std" in name:
                p.fill_(value)
    algo.env_runner_group.sync_weights(from_worker_or_learner_group=algo.learner_group)


def train(
    timesteps: int, out: Path, seed: int = 0, eval_freq: int = 200_000, episodes: int = 100
) -> dict[str, Any]:
    import ray

    from agents.evaluate import CURVE_STATS, evaluate, selection_key, summarize, write_curve
    from agents.scenarios import VALIDATION_SEED_BASE

    ray.init(ignore_reinit_error=True, include_dashboard=False, log_to_driver=False)
    out.mkdir(parents=True, exist_ok=True)
    algo = build(seed)
    t0 = time.perf_counter()
    rows, best, steps, next_eval = [], None, 0, eval_freq
    while steps < timesteps:
        result = algo.train()
        steps = int(result["num_env_steps_sampled_lifetime"])
        if steps >= next_eval or steps >= timesteps:
            next_eval += eval_freq
            policy = RLlibPolicy(algo.get_module(), observation_stats(algo))
            s = summarize(evaluate(policy, {}, episodes, ENV_ID, seed_base=VALIDATION_SEED_BASE))
            row = {
                "timesteps": steps,
                "wall_s": round(time.perf_counter() - t0, 1),
                **{k: s[k] for k in CURVE_STATS},
            }
            rows.append(row)
            print(
                f"  {steps:>9} steps {row['wall_s']:>6.0f} s: completion {s['completion_rate']:.0%}",
                flush=True,
            )
            key = selection_key(s)
            if best is None or key > best[0]:
                best = (key, steps)
                algo.save_to_path(str((out / "best").resolve()))
                if policy.obs_stats is not None:
                    np.savez(
                        out / "best" / "obs_stats.npz", mean=policy.obs_stats[0], var=policy.obs_stats[1]
                    )
    wall = time.perf_counter() - t0
    write_curve(out / "eval.csv", rows)
    first = next((r for r in rows if r["completion_rate"] >= 0.95), None)
    meta = {
        "algo": "rllib_ppo",
        "env_id": ENV_ID,
        "seed": seed,
        "timesteps": steps,
        "wall_time_s": round(wall, 1),
        "selected_timesteps": best[1] if best else None,
        "first_95pct": first,
        "ray": ray.__version__,
    }
    (out / "meta.json").write_text(json.dumps(meta, indent=1))
    algo.stop()
    return meta


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m agents.rllib_ppo",
        description=plain_doc(__doc__),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--timesteps", type=positive_int, default=2_000_000, help="training steps (default 2M)")
    ap.add_argument(
        "--eval-freq", type=positive_int, default=200_000, help="steps between validations (default 200k)"
    )
    ap.add_argument("--episodes", type=positive_int, default=100, help="validation episodes (default 100)")
    ap.add_argument("--seed", type=non_negative_int, default=0, help="training seed (default 0)")
    ap.add_argument("--out", type=Path, default=Path("runs/rllib_ppo"), help="output directory")
    args = ap.parse_args(argv)
    print(json.dumps(train(args.timesteps, args.out, args.seed, args.eval_freq, args.episodes), indent=1))


if __name__ == "__main__":
    run_command(main, "python -m agents.rllib_ppo")
