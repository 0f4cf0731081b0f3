"""Train a corner-turning agent with stable-baselines3 on the native batched env.

    .venv/bin/python -m agents.train --algo ppo [--env LatticeWeld/CornerTurn-v0] [--seed 0]
        [--timesteps N] [--out runs/ppo-CornerTurn-v0-s0] [--export]

Hyperparameters come from agents/configs/<algo>.yml (RL Zoo style). The run directory gets
checkpoints (with VecNormalize statistics), TensorBoard logs (runs/.../tb), the final
model.zip, vecnormalize.pkl/.json and meta.json (budget, wall time, the env's share of wall
time). ``--export`` copies the final policy to agents/pretrained/<algo>/<env>/.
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
    ALGOS,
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


def train(
    algo: str,
    env_id: str = DEFAULT_ENV,
    seed: int = 0,
    timesteps: int | None = None,
    out: Path | None = None,
    export: bool = False,
    torch_threads: int = 1,
    progress_bar: bool = True,
) -> Path:
    import latticeweld
    import torch
    from latticeweld.sb3 import LatticeWeldVecEnv
    from stable_baselines3.common.callbacks import CheckpointCallback
    from stable_baselines3.common.noise import NormalActionNoise
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    cfg = load_config(algo, env_id)
    timesteps = int(timesteps or cfg["n_timesteps"])
    out = Path(out or f"runs/{algo}-{short_env_name(env_id)}-s{seed}")
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(torch_threads)

    raw = LatticeWeldVecEnv(env_id, num_envs=int(cfg["n_envs"]), **cfg.get("env_kwargs", {}))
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
    checkpoint = CheckpointCallback(
        save_freq=max(timesteps // 10 // int(cfg["n_envs"]), 1),
        save_path=str(out / "checkpoints"),
        name_prefix=algo,
        save_vecnormalize=True,
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps, callback=checkpoint, progress_bar=progress_bar)
    wall = time.perf_counter() - t0
    model.save(out / "model.zip")
    venv.save(str(out / "vecnormalize.pkl"))
    save_vecnormalize_json(venv, out / "vecnormalize.json")
    meta = {
        "algo": algo,
        "env_id": env_id,
        "seed": seed,
        "timesteps": int(model.num_timesteps),
        "wall_time_s": round(wall, 1),
        "env_time_s": round(timed.env_seconds, 2),
        "env_share_of_wall_time": round(timed.env_seconds / wall, 4),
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
    print(
        f"{algo} on {env_id}: {meta['timesteps']} steps in {wall:.0f} s; "
        f"env share of wall time {100 * meta['env_share_of_wall_time']:.1f}%; saved to {out}"
    )
    if export:
        dest = PRETRAINED / algo / short_env_name(env_id)
        dest.mkdir(parents=True, exist_ok=True)
        for name in ("model.zip", "vecnormalize.pkl", "vecnormalize.json", "meta.json"):
            shutil.copy(out / name, dest / name)
        print(f"exported to {dest}")
    return out


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--algo", choices=ALGOS, required=True)
    ap.add_argument("--env", default=DEFAULT_ENV)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timesteps", type=int, default=None, help="override the config's n_timesteps")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--export", action="store_true", help="copy the result to agents/pretrained/")
    ap.add_argument("--torch-threads", type=int, default=1)
    ap.add_argument("--no-progress-bar", action="store_true")
    args = ap.parse_args(argv)
    train(
        args.algo,
        args.env,
        args.seed,
        args.timesteps,
        args.out,
        args.export,
        args.torch_threads,
        not args.no_progress_bar,
    )


if __name__ == "__main__":
    main()
