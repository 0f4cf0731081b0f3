"""Shared pieces of the agents: configs, learned policies as predictors."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parent
CONFIGS = ROOT / "configs"
PRETRAINED = ROOT / "pretrained"
#: Agents: name -> SB3 algorithm. An agent's config is agents/configs/<agent>.yml.
AGENTS = {"ppo": "ppo", "ppo_dr": "ppo", "sac": "sac", "residual_ppo": "ppo"}
DEFAULT_ENV = "LatticeWeld/CornerTurn-v1"


def load_config(agent: str, env_id: str = DEFAULT_ENV, path: Path | None = None) -> dict[str, Any]:
    """The config of `agent` for `env_id` (agents/configs/<agent>.yml)."""
    if agent not in AGENTS:
        raise ValueError(f"invalid agent = {agent!r}: valid values are {sorted(AGENTS)}")
    path = path or CONFIGS / f"{agent}.yml"
    with open(path) as f:
        all_cfg = yaml.safe_load(f)
    if env_id not in all_cfg:
        raise ValueError(f"no config for {env_id!r} in {path}; available: {sorted(all_cfg)}")
    return all_cfg[env_id]


def algo_class(algo: str):
    from stable_baselines3 import PPO, SAC, TD3

    return {"ppo": PPO, "sac": SAC, "td3": TD3}[algo]


def short_env_name(env_id: str) -> str:
    return env_id.split("/")[-1]


class LearnedPolicy:
    """A trained SB3 model plus its VecNormalize statistics, with SB3's ``predict`` signature,
    acting on raw env observations (the statistics are applied here, frozen).

    ``env_kwargs`` are the env options the policy was trained with (action mode, residual):
    an evaluation builds its env with them, on top of the scenario's options.
    """

    def __init__(
        self,
        model_dir: Path | None = None,
        device: str = "cpu",
        *,
        model=None,
        obs_rms=None,
        clip_obs: float = 10.0,
        epsilon: float = 1e-8,
        env_kwargs: dict[str, Any] | None = None,
    ):
        self.obs_mean = self.obs_var = None
        self.clip, self.eps = clip_obs, epsilon
        if model is not None:
            self.model, self.env_kwargs, self.meta = model, dict(env_kwargs or {}), {}
            if obs_rms is not None:
                self.obs_mean, self.obs_var = np.asarray(obs_rms.mean), np.asarray(obs_rms.var)
            return
        model_dir = Path(model_dir)  # type: ignore[arg-type]
        meta = json.loads((model_dir / "meta.json").read_text())
        self.meta = meta
        self.env_kwargs = dict(meta.get("config", {}).get("env_kwargs", {}))
        algo = AGENTS.get(meta.get("agent", meta["algo"]), meta["algo"])
        self.model = algo_class(algo).load(model_dir / "model.zip", device=device)
        norm = model_dir / "vecnormalize.json"
        if norm.exists():
            stats = json.loads(norm.read_text())
            self.obs_mean = np.asarray(stats["mean"], np.float64)
            self.obs_var = np.asarray(stats["var"], np.float64)
            self.clip = float(stats["clip_obs"])
            self.eps = float(stats["epsilon"])

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_mean is None:
            return obs
        z = (obs - self.obs_mean) / np.sqrt(self.obs_var + self.eps)
        return np.clip(z, -self.clip, self.clip).astype(np.float32)

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        obs = np.asarray(observation, np.float32)
        action, state = self.model.predict(
            self.normalize(obs), state, episode_start, deterministic=deterministic
        )
        return np.clip(action, -1.0, 1.0).astype(np.float32), state

    def reset(self) -> None:
        pass


def save_vecnormalize_json(vec_normalize, path: Path) -> None:
    """Observation statistics in a small, portable JSON (the pickle is saved alongside)."""
    rms = vec_normalize.obs_rms
    path.write_text(
        json.dumps(
            {
                "mean": rms.mean.tolist(),
                "var": rms.var.tolist(),
                "count": float(rms.count),
                "clip_obs": float(vec_normalize.clip_obs),
                "epsilon": float(vec_normalize.epsilon),
            },
            indent=1,
        )
    )
