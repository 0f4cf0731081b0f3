"""Soak test: N envs stepped for a given number of env-steps with random actions (NEXT_STEP
autoreset, so episodes keep ending and restarting), with per-episode options changed in the
mix (``set_options`` every 50 calls, ``reset(options=...)`` of a rotating quarter of the envs
every 200, and a single env reset with options as often), printing steps, episodes, wall time
and RSS at the start, at every tenth of the run and at the end. Not part of CI.

    .venv/bin/python benchmarks/soak.py [--envs 1024] [--steps 100000000] [--threads 2]
"""

from __future__ import annotations

import argparse
import time

import latticeweld  # noqa: F401  (registers the envs)
import numpy as np


def rss_mib() -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--envs", type=int, default=1024)
    ap.add_argument("--steps", type=float, default=1e8, help="total env-steps")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--task", default="LatticeWeld/CornerTurn-v2")
    args = ap.parse_args()
    import gymnasium as gym

    venv = gym.make_vec(
        args.task,
        num_envs=args.envs,
        vectorization_mode="vector_entry_point",
        num_threads=args.threads,
        noise=1.0,
        mismatch=0.2,
        init_spread=1.0,
    )
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(64, args.envs, 3)).astype(np.float32)
    venv.reset(seed=0)
    single = latticeweld.CornerTurnEnv(task="corner_turn_v3")
    single.reset(seed=0)
    calls = int(args.steps // args.envs)
    episodes, t0 = 0, time.perf_counter()
    print(f"start: RSS {rss_mib():.1f} MiB")
    for k in range(calls):
        obs, _, te, tr, _ = venv.step(actions[k % 64])
        episodes += int((te | tr).sum())
        if k % 50 == 0:
            venv.set_options(noise=float(rng.uniform(0, 2)), v_ref_range=(0.006, 0.009))
        if k % 200 == 0:
            mask = np.zeros(args.envs, bool)
            mask[(k // 200) % 4 :: 4] = True
            venv.reset(options={"reset_mask": mask, "mismatch": float(rng.uniform(0, 0.3))})
            single.reset(
                options={"noise": float(rng.uniform(0, 2)), "turn_offset": 0.2 + 0.05 * rng.random()}
            )
            if len(single._option_log) > 2:
                raise RuntimeError(f"the option log grows: {len(single._option_log)} entries")
        if not np.isfinite(obs).all():
            raise RuntimeError(f"non-finite observation at call {k}")
        if (k + 1) % max(1, calls // 10) == 0 or k + 1 == calls:
            print(
                f"{(k + 1) * args.envs:>13,} steps {episodes:>10,} episodes "
                f"{time.perf_counter() - t0:8.1f} s "
                f"RSS {rss_mib():.1f} MiB",
                flush=True,
            )
    venv.close()


if __name__ == "__main__":
    main()
