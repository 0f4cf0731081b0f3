"""How much exploration a CornerTurn-v3 policy's welds tolerate: the policy's deterministic
action plus Gaussian noise of a given standard deviation per action component (in the
action's own units: computed-torque actions are fractions of u_p_max), drawn from a seeded
generator each control step and clipped to the action space, on the benchmark's seeded
episodes. Per standard deviation: the acceptable-weld rate, the mean episode duration, and
the most common end. A PPO actor explores with exactly such noise (a Gaussian with a
state-independent log-std).

    .venv/bin/python benchmarks/exploration_noise.py --policy dagger_mpc
        [--std 0 0.002 0.005 0.018] [--episodes 20] [--scenario nominal]

``--policy`` is a learned policy agents.policies.load_policy takes (a shipped agent such as
``dagger_mpc`` or ``residual_mpc``, a run directory); on a residual agent the noise is in the
policy's action, which the env scales by ``residual_scale`` before adding it to its base.
(An analytic policy would act on, but its observer would not be told, the noise.) Prints a
Markdown table.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

import numpy as np

from agents.cli_args import positive_int
from agents.evaluate import evaluate, summarize
from agents.policies import load_policy
from agents.scenarios import GENERALISATION, SCENARIOS

ENV_ID = "LatticeWeld/CornerTurn-v3"


class NoisyActions:
    """`policy`'s deterministic action plus N(0, std²) per component, clipped to [-1, 1]. The
    noisy action is the one applied, so a policy with memory (an observation predictor) is
    told it: its ``push`` hook is fed the noisy action, not its own."""

    def __init__(self, policy: Any, std: float, seed: int = 0):
        self.policy, self.std = policy, float(std)
        self.rng = np.random.default_rng(seed)
        self.env_kwargs = getattr(policy, "env_kwargs", {})
        self.env_id = getattr(policy, "env_id", None)

    def bind(self, env: Any) -> NoisyActions:
        bind = getattr(self.policy, "bind", None)
        if bind is not None:
            self.policy = bind(env)
        return self

    def reset(self) -> None:
        reset = getattr(self.policy, "reset", None)
        if reset is not None:
            reset()

    def predict(self, obs: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        observer = getattr(self.policy, "observer", None)
        if observer is None:
            action, state = self.policy.predict(obs, state, episode_start, deterministic=True)
            return self._noisy(action), state
        # A learned policy with an observation predictor: the predictor is told the applied
        # (noisy) action, as a real robot's observer is told its commands.
        features = observer.features(np.asarray(obs, np.float32), episode_start)
        action = self._noisy(self.policy.deterministic_action(features))
        observer.push(action)
        return action, state

    def _noisy(self, action: np.ndarray) -> np.ndarray:
        if self.std == 0.0:
            return np.asarray(action, np.float32)
        noise = self.rng.normal(0.0, self.std, np.shape(action))
        return np.clip(action + noise, -1.0, 1.0).astype(np.float32)


def non_negative_float(text: str) -> float:
    value = float(text)
    if not (value >= 0.0 and np.isfinite(value)):
        raise argparse.ArgumentTypeError(f"invalid std = {text}: valid values are finite numbers >= 0")
    return value


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", required=True)
    ap.add_argument("--std", type=non_negative_float, nargs="+", default=[0.0, 0.002, 0.005, 0.018])
    ap.add_argument("--episodes", type=positive_int, default=20)
    ap.add_argument("--scenario", choices=sorted(SCENARIOS | GENERALISATION), default="nominal")
    args = ap.parse_args()
    print(f"{args.policy} on {ENV_ID}, scenario {args.scenario}, {args.episodes} seeded episodes\n")
    print("| action noise std | acceptable weld | mean duration (s) | most common end |")
    print("|---|---|---|---|")
    for std in args.std:
        policy = load_policy(args.policy, ENV_ID)
        rows = evaluate(NoisyActions(policy, std), args.scenario, args.episodes, ENV_ID)
        s = summarize(rows)
        end, count = Counter(r["termination_reason"] for r in rows).most_common(1)[0]
        duration = float(np.mean([r["duration_s"] for r in rows]))
        print(f"| {std:g} | {s['acceptable_rate']:.0%} | {duration:.1f} | {end} ({count}/{len(rows)}) |")


if __name__ == "__main__":
    main()
