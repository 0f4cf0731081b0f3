"""How closely a refit of `agents.imitate` follows its expert, per hidden activation: the
held-out regression error on the states the shipped `dagger_mpc` visits, overall and at the
slider's reversal at the apex, where the shipped recipe's failures end.

    .venv/bin/python benchmarks/imitation_fit.py [--epochs 15] [--seed 0]

Rolls out the measured MPC (one DAgger round) and the shipped `dagger_mpc` (two rounds, its
states labelled by the MPC) on the shipped recipe's distribution (`as_built_disturbed`, the
observer's filtered wheel speeds and pose), fits a fresh 256x256 MLP per activation to the
first two rounds as `agents.imitate` refits, and scores it on the third. The error is the
refit's own loss: the squared action error over each action's variance in the data. The
slider rows show the expert's slider input and each fit's, averaged over the reversals
(the step the observed slider speed turns from out to back) at offsets -4 to +2 control steps.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # agents/, as in ray_scaling.py

import latticeweld as lw
import numpy as np
import torch

from agents import imitate
from agents.policies import History, ObservationPredictor, load_policy

SLIDER_SPEED = lw.spec.OBS_CHANNEL_INDEX["dx_ts"]
OFFSETS = range(-4, 3)


def rollouts(seed: int) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(inputs, expert actions, env index) of one expert round and two learner rounds."""
    venvs = imitate.rollout_envs("as_built_disturbed", 32)
    experts = [lw.MpcPolicy(v, oracle=False) for v in venvs]
    shipped = load_policy("dagger_mpc", imitate.ENV_ID)

    def learner(x: np.ndarray) -> np.ndarray:
        action, _ = shipped.model.predict(shipped.normalize(x), deterministic=True)
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    rng = np.random.default_rng(seed)
    out = {}
    for k, (name, policy, beta) in enumerate(
        (("expert", None, 1.0), ("learner", learner, 0.0), ("held_out", learner, 0.0))
    ):
        xs, ys, envs = [], [], []
        for j, (venv, expert) in enumerate(zip(venvs, experts, strict=True)):
            observer = ObservationPredictor(0.25, venv, estimated_pose=True)
            x, y = imitate._rollout(
                venv, expert, policy, History(0), observer, beta, 1500, rng, seed * 1000 + 100 * j + k
            )
            xs.append(x)
            ys.append(y)
            envs.append(np.tile(np.arange(venv.num_envs) + 100 * j, len(x) // venv.num_envs))
        out[name] = (np.concatenate(xs), np.concatenate(ys), np.concatenate(envs))
    for venv in venvs:
        venv.close()
    return out


def reversals(x: np.ndarray, env: np.ndarray) -> list[np.ndarray]:
    """Row indices of OFFSETS around each env's first slider reversal."""
    rows = []
    for e in np.unique(env):
        idx = np.flatnonzero(env == e)
        speed = x[idx, SLIDER_SPEED]
        turn = np.flatnonzero((speed[:-1] > 0.25) & (speed[1:] < 0.0)) + 1
        if len(turn) and turn[0] + OFFSETS[0] >= 0 and turn[0] + OFFSETS[-1] < len(idx):
            rows.append(idx[[turn[0] + o for o in OFFSETS]])
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--epochs", type=int, default=15, help="refit epochs (agents.imitate's: 15)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(args.seed)
    data = rollouts(args.seed)
    x_fit = np.concatenate([data["expert"][0], data["learner"][0]])
    y_fit = np.concatenate([data["expert"][1], data["learner"][1]])
    x_test, y_test, env_test = data["held_out"]
    stats = imitate._Obs(x_fit)
    weight = 1.0 / (y_fit.std(axis=0) + 1e-3) ** 2
    windows = np.stack(reversals(x_test, env_test))
    print(f"{len(x_fit)} fit samples, {len(x_test)} held out, {len(windows)} slider reversals held out")
    print(
        f"expert slider input at the reversal, offsets {list(OFFSETS)}: {y_test[windows, 2].mean(0).round(3)}"
    )
    for activation in imitate.ACTIVATIONS:
        model = imitate._model(
            args.seed, lw.CornerTurnEnv(task="corner_turn_v3").observation_space, 0, True, activation
        )
        imitate._fit(
            model.policy,
            imitate._normalize(x_fit, stats),
            y_fit,
            args.epochs,
            np.random.default_rng(args.seed),
        )
        with torch.no_grad():
            dist = model.policy.get_distribution(torch.as_tensor(imitate._normalize(x_test, stats)))
            pred = np.clip(dist.distribution.mean.numpy(), -1.0, 1.0)
        err = (pred - y_test) ** 2 * weight
        print(
            f"{activation}: held-out error {err.mean():.4f} (per action {err.mean(0).round(4)}), "
            f"at the reversals {err[windows.ravel()].mean():.4f}; "
            f"slider input at the reversal {pred[windows, 2].mean(0).round(3)}"
        )


if __name__ == "__main__":
    main()
