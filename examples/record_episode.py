"""Record a video of one corner with the tuned controller (Gymnasium's RecordVideo; needs
``pip install latticeweld[render]`` for pygame and moviepy).

    .venv/bin/python examples/record_episode.py --out out/videos
"""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym
import latticeweld as lw
from gymnasium.wrappers import RecordVideo


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("out/videos"), help="video directory")
    ap.add_argument("--max-steps", type=int, default=None, help="stop early (default: the whole episode)")
    args = ap.parse_args(argv)
    env = RecordVideo(
        gym.make("LatticeWeld/CornerTurn-v2", render_mode="rgb_array"),
        str(args.out),
        name_prefix="tuned-corner",
        episode_trigger=lambda _: True,
    )
    policy = lw.TunedPolicy(env)
    obs, _ = env.reset(seed=0)
    steps, done = 0, False
    while not done and (args.max_steps is None or steps < args.max_steps):
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        steps, done = steps + 1, terminated or truncated
    env.close()
    print(f"{steps} steps, {info.get('termination_reason', 'stopped')}; video in {args.out}")


if __name__ == "__main__":
    main()
