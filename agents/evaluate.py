"""Evaluate a policy on seeded episodes of the batched env, with the env's own metrics.

    .venv/bin/python -m agents.evaluate --policy tuned [--episodes 100] [--scenario nominal]
    .venv/bin/python -m agents.evaluate --policy agents/pretrained/ppo/CornerTurn-v0

A policy is ``paper``, ``tuned``, an algo name (its pretrained model) or a model directory.
Every policy sees the same observations and is scored on the same seeds and metrics.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from agents.common import ALGOS, DEFAULT_ENV, PRETRAINED, LearnedPolicy, short_env_name

#: Benchmark scenarios: name -> env keyword arguments (on top of the env defaults).
SCENARIOS: dict[str, dict[str, Any]] = {
    "nominal": {},
    "sensor_noise": {"noise": 1.0},
    "param_mismatch": {"mismatch": 0.2, "wheel_friction": 0.001, "slider_friction": 2.0},
    "init_spread": {"init_spread": 1.0},
    "paper_period": {"control_dt": 0.01, "max_episode_steps": 12000},
}
METRICS = (
    "completed",
    "seam_rms_mm",
    "seam_max_mm",
    "speed_rmse_mm_s",
    "speed_max_err_mm_s",
    "episode_return",
    "energy_j",
    "constraint_violation_m_s",
    "duration_s",
)
#: Seeds of the evaluation episodes: the same for every policy (disjoint from training seeds).
SEED_BASE = 10_000


def load_policy(name: str, env_id: str = DEFAULT_ENV, venv=None):
    import latticeweld as lw

    if name in ("paper", "tuned"):
        return lw.AnalyticPolicy(name, venv if venv is not None else env_id)
    path = PRETRAINED / name / short_env_name(env_id) if name in ALGOS else Path(name)
    if not (path / "model.zip").exists():
        raise FileNotFoundError(
            f"no trained model at {path}: train one with `python -m agents.train --algo {name} --export`"
        )
    return LearnedPolicy(path)


def evaluate(
    policy_name: str,
    scenario: str = "nominal",
    episodes: int = 100,
    env_id: str = DEFAULT_ENV,
    num_threads: int | None = None,
) -> list[dict[str, Any]]:
    """Runs `episodes` seeded episodes in parallel; returns one metrics dict per episode."""
    import latticeweld as lw

    kwargs = dict(SCENARIOS[scenario])
    cls = lw.CornerTurnVectorEnv if "Corner" in env_id else lw.StraightSeamVectorEnv
    kwargs.setdefault("max_episode_steps", 1200 if "Corner" in env_id else 800)
    venv = cls(num_envs=episodes, num_threads=num_threads, **kwargs)
    policy = load_policy(policy_name, env_id, venv)
    if hasattr(policy, "reset"):
        policy.reset()
    obs, _ = venv.reset(seed=SEED_BASE)
    results: list[dict[str, Any] | None] = [None] * episodes
    start = np.ones(episodes, bool)
    while any(r is None for r in results):
        action, _ = policy.predict(obs, episode_start=start, deterministic=True)
        obs, _, te, tr, info = venv.step(action)
        start = te | tr
        if "episode_metrics" in info:
            m = info["episode_metrics"]
            for i in np.flatnonzero(info["_episode_metrics"]):
                if results[i] is None:
                    results[i] = {k: m[k][i].item() for k in METRICS}
                    results[i]["termination_reason"] = info["termination_reason"][i]
                    results[i]["seed"] = SEED_BASE + int(i)
    venv.close()
    return [r for r in results if r is not None]


def summarize(rows: list[dict[str, Any]]) -> dict[str, float]:
    """Completion rate, means, and CVaR 10% (mean of the worst 10% of episodes)."""

    def cvar(values):
        v = np.sort(np.asarray(values))[::-1]
        k = max(1, int(np.ceil(0.1 * len(v))))
        return float(v[:k].mean())

    col = {k: np.array([r[k] for r in rows], float) for k in METRICS}
    return {
        "episodes": len(rows),
        "completion_rate": float(col["completed"].mean()),
        "seam_rms_mm": float(col["seam_rms_mm"].mean()),
        "seam_max_mm": float(col["seam_max_mm"].mean()),
        "seam_rms_cvar10_mm": cvar(col["seam_rms_mm"]),
        "speed_rmse_mm_s": float(col["speed_rmse_mm_s"].mean()),
        "speed_max_err_mm_s": float(col["speed_max_err_mm_s"].mean()),
        "speed_rmse_cvar10_mm_s": cvar(col["speed_rmse_mm_s"]),
        "episode_return": float(col["episode_return"].mean()),
        "energy_j": float(col["energy_j"].mean()),
        "constraint_violation_max_m_s": float(col["constraint_violation_m_s"].max()),
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--policy", required=True)
    ap.add_argument("--scenario", choices=sorted(SCENARIOS), default="nominal")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--env", default=DEFAULT_ENV)
    args = ap.parse_args(argv)
    rows = evaluate(args.policy, args.scenario, args.episodes, args.env)
    print(json.dumps(summarize(rows), indent=1))


if __name__ == "__main__":
    main()
