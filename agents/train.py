"""Train a corner-turning agent with stable-baselines3 on the native batched env.

    .venv/bin/python -m agents.train --agent ppo [--env LatticeWeld/CornerTurn-v1] [--seed 0]
        [--timesteps N] [--out runs/ppo-CornerTurn-v1-s0] [--export]

Agents: ppo, ppo_dr (PPO with per-episode weld-speed and turning-offset draws), sac,
residual_ppo (PPO on the env's ``residual="paper"`` option).
Hyperparameters come from agents/configs/<agent>.yml. Every ``eval_freq`` steps the current
policy runs 100 seeded nominal validation episodes (seeds disjoint from the benchmark's) on
the native batched env with the training VecNormalize statistics; the checkpoint with the
best (completion, return) is kept in best/ and is what ``--export`` ships. The run directory
gets eval.csv (the learning curve), TensorBoard logs, the final and best models with their
VecNormalize statistics, and meta.json (budget, wall time, selected checkpoint).
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import time
from pathlib import Path

import numpy as np

from agents.common import (
    AGENTS,
    DEFAULT_ENV,
    PRETRAINED,
    algo_class,
    load_config,
    save_vecnormalize_json,
    short_env_name,
)


def make_timed_venv_class():
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class TimedVecEnv(VecEnvWrapper):
        """Accumulates the wall time spent inside the env (reset and step)."""

        def __init__(self, venv):
            super().__init__(venv)
            self.env_seconds = 0.0
            self._t0 = 0.0

        def reset(self):
            t0 = time.perf_counter()
            obs = self.venv.reset()
            self.env_seconds += time.perf_counter() - t0
            return obs

        def step_async(self, actions):
            self._t0 = time.perf_counter()
            self.venv.step_async(actions)

        def step_wait(self):
            out = self.venv.step_wait()
            self.env_seconds += time.perf_counter() - self._t0
            return out

    return TimedVecEnv


def make_selection_callback(
    venv_norm, env_kwargs, out: Path, eval_freq: int, episodes: int, env_id: str, scenario: dict
):
    """Evaluates the policy every `eval_freq` steps on seeded validation episodes of the
    training distribution (`scenario`) and saves the best checkpoint; the VecNormalize
    statistics are read from the training env at each evaluation (kept in sync)."""
    from stable_baselines3.common.callbacks import BaseCallback

    from agents.common import LearnedPolicy
    from agents.evaluate import VALIDATION_SEED_BASE, evaluate, summarize

    class SelectByEvaluation(BaseCallback):
        def __init__(self):
            super().__init__()
            self.rows: list[dict] = []
            self.best: tuple[float, float] | None = None
            self.best_step = 0
            self._next = eval_freq

        def _on_step(self) -> bool:
            if self.num_timesteps >= self._next:
                self._next += eval_freq
                self.evaluate_now()
            return True

        def evaluate_now(self) -> None:
            t0 = time.perf_counter()
            policy = LearnedPolicy(
                model=self.model,
                obs_rms=venv_norm.obs_rms,
                clip_obs=venv_norm.clip_obs,
                epsilon=venv_norm.epsilon,
                env_kwargs=env_kwargs,
            )
            s = summarize(evaluate(policy, scenario, episodes, env_id, seed_base=VALIDATION_SEED_BASE))
            row = {
                "timesteps": int(self.num_timesteps),
                "wall_s": round(time.perf_counter() - train_t0, 1),
                "eval_s": round(time.perf_counter() - t0, 2),
                **{
                    k: s[k]
                    for k in (
                        "completion_rate",
                        "episode_return",
                        "seam_rms_mm",
                        "speed_rmse_mm_s",
                        "p0_drift_max_mm",
                    )
                },
            }
            self.rows.append(row)
            key = (s["completion_rate"], s["episode_return"])
            if self.best is None or key > self.best:
                self.best, self.best_step = key, int(self.num_timesteps)
                best = out / "best"
                best.mkdir(parents=True, exist_ok=True)
                self.model.save(best / "model.zip")
                venv_norm.save(str(best / "vecnormalize.pkl"))
                save_vecnormalize_json(venv_norm, best / "vecnormalize.json")
            with open(out / "eval.csv", "w") as f:
                f.write(",".join(self.rows[0]) + "\n")
                for r in self.rows:
                    f.write(",".join(str(v) for v in r.values()) + "\n")
            self.logger.record("eval/completion_rate", s["completion_rate"])
            self.logger.record("eval/episode_return", s["episode_return"])
            print(
                f"  {row['timesteps']:>9} steps {row['wall_s']:>6.0f} s: "
                f"completion {s['completion_rate']:.0%}, "
                f"return {s['episode_return']:.0f}, seam {s['seam_rms_mm']:.3f} mm",
                flush=True,
            )

    train_t0 = time.perf_counter()
    return SelectByEvaluation()


def train(
    agent: str,
    env_id: str = DEFAULT_ENV,
    seed: int = 0,
    timesteps: int | None = None,
    out: Path | None = None,
    export: bool = False,
    torch_threads: int = 1,
    progress_bar: bool = True,
    config: Path | None = None,
) -> Path:
    import latticeweld
    import torch
    from latticeweld.sb3 import LatticeWeldVecEnv
    from stable_baselines3.common.noise import NormalActionNoise
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    cfg = load_config(agent, env_id, config)
    algo = AGENTS[agent]
    timesteps = int(timesteps or cfg["n_timesteps"])
    out = Path(out or f"runs/{agent}-{short_env_name(env_id)}-s{seed}")
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(torch_threads)
    # env_kwargs: the agent's interface (action mode, residual), also used when it is evaluated;
    # train_env_kwargs: the training distribution (disturbances, draws), training only.
    env_kwargs = dict(cfg.get("env_kwargs", {}))
    train_env_kwargs = dict(cfg.get("train_env_kwargs", {}))

    raw = LatticeWeldVecEnv(env_id, num_envs=int(cfg["n_envs"]), **env_kwargs, **train_env_kwargs)
    raw.seed(seed)
    timed = make_timed_venv_class()(raw)
    venv = VecNormalize(VecMonitor(timed), **cfg.get("normalize", {}))
    kwargs = dict(cfg.get("hyperparams", {}))
    if "action_noise" in cfg:
        sigma = float(cfg["action_noise"]["sigma"])
        kwargs["action_noise"] = NormalActionNoise(np.zeros(3), sigma * np.ones(3))
    model = algo_class(algo)(
        cfg.get("policy", "MlpPolicy"),
        venv,
        seed=seed,
        device="cpu",
        tensorboard_log=str(out / "tb"),
        verbose=0,
        **kwargs,
    )
    if cfg.get("zero_init_actor"):
        # A residual agent starts as its analytic base: the policy's mean action is 0.
        with torch.no_grad():
            model.policy.action_net.weight.zero_()
            model.policy.action_net.bias.zero_()
    selection = make_selection_callback(
        venv,
        env_kwargs,
        out,
        int(cfg.get("eval_freq", 100_000)),
        int(cfg.get("eval_episodes", 100)),
        env_id,
        train_env_kwargs,
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps, callback=selection, progress_bar=progress_bar)
    wall = time.perf_counter() - t0
    if not selection.rows or selection.rows[-1]["timesteps"] != model.num_timesteps:
        selection.num_timesteps = model.num_timesteps
        selection.evaluate_now()
    model.save(out / "model.zip")
    venv.save(str(out / "vecnormalize.pkl"))
    save_vecnormalize_json(venv, out / "vecnormalize.json")
    first_95 = next((r for r in selection.rows if r["completion_rate"] >= 0.95), None)
    meta = {
        "agent": agent,
        "algo": algo,
        "env_id": env_id,
        "seed": seed,
        "timesteps": int(model.num_timesteps),
        "wall_time_s": round(wall, 1),
        "env_time_s": round(timed.env_seconds, 2),
        "env_share_of_wall_time": round(timed.env_seconds / wall, 4),
        "selected_timesteps": selection.best_step,
        "selected_validation": {"completion_rate": selection.best[0], "episode_return": selection.best[1]}
        if selection.best
        else None,
        "first_95pct": first_95,
        "n_envs": int(cfg["n_envs"]),
        "torch_threads": torch_threads,
        "config": cfg,
        "versions": {
            "latticeweld": latticeweld.__version__,
            "stable_baselines3": __import__("stable_baselines3").__version__,
            "torch": torch.__version__,
            "python": platform.python_version(),
        },
        "machine": f"{platform.machine()}, {__import__('os').cpu_count()} cores",
    }
    (out / "meta.json").write_text(json.dumps(meta, indent=1))
    shutil.copy(out / "meta.json", out / "best" / "meta.json")
    shutil.copy(out / "eval.csv", out / "best" / "eval.csv")
    print(
        f"{agent} on {env_id}: {meta['timesteps']} steps in {wall:.0f} s; selected the checkpoint at "
        f"{selection.best_step} steps (validation {selection.best}); saved to {out}"
    )
    if export:
        dest = PRETRAINED / agent / short_env_name(env_id)
        dest.mkdir(parents=True, exist_ok=True)
        for name in ("model.zip", "vecnormalize.pkl", "vecnormalize.json", "meta.json", "eval.csv"):
            shutil.copy(out / "best" / name, dest / name)
        print(f"exported the selected checkpoint to {dest}")
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--agent", choices=sorted(AGENTS), required=True)
    ap.add_argument("--env", default=DEFAULT_ENV)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timesteps", type=int, default=None, help="override the config's n_timesteps")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--export", action="store_true", help="copy the result to agents/pretrained/")
    ap.add_argument("--torch-threads", type=int, default=1)
    ap.add_argument("--no-progress-bar", action="store_true")
    ap.add_argument(
        "--config", type=Path, default=None, help="a config file other than agents/configs/<agent>.yml"
    )
    args = ap.parse_args(argv)
    train(
        args.agent,
        args.env,
        args.seed,
        args.timesteps,
        args.out,
        args.export,
        args.torch_threads,
        not args.no_progress_bar,
        args.config,
    )


if __name__ == "__main__":
    main()
