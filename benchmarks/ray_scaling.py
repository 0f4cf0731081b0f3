"""The distributed evaluation's throughput with 1 and 2 Ray workers on this machine, the
overhead per Ray task, and the data each task returns (for docs/performance.md's projection).

    .venv/bin/python benchmarks/ray_scaling.py [--episodes 100] [--block 25]

Work: the paper and tuned controllers and the shipped PPO on CornerTurn-v2, nominal and
sensor-noise scenarios, `--episodes` seeded episodes each, split into blocks of `--block`
seeds (one Ray task each). Prints medians of 3 repeats, measured in this run.
"""

from __future__ import annotations

import argparse
import pickle
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

WORK = [(p, s) for p in ("paper", "tuned", "ppo") for s in ("nominal", "sensor_noise")]
ENV_ID = "LatticeWeld/CornerTurn-v2"


def _noop() -> None:
    return None


def timed(fn, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    import ray

    from agents import distributed
    from agents.evaluate import evaluate

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=100, help="episodes per (policy, scenario)")
    ap.add_argument("--block", type=int, default=25, help="seeds per Ray task")
    args = ap.parse_args()
    n_tasks = len(WORK) * -(-args.episodes // args.block)
    episodes = len(WORK) * args.episodes

    single = timed(lambda: [evaluate(p, s, args.episodes, ENV_ID, num_threads=1) for p, s in WORK])
    print(f"single process, 1 thread: {single:.2f} s, {episodes / single:.1f} episodes/s")
    results = {}
    for workers in (1, 2):
        distributed.init("local", num_cpus=workers)
        distributed.evaluate_many(WORK[:1], args.block, ENV_ID, args.block)  # warm the workers
        wall = timed(lambda: distributed.evaluate_many(WORK, args.episodes, ENV_ID, args.block))
        noop = ray.remote(num_cpus=1)(_noop)
        per_task = timed(lambda f=noop: ray.get([f.remote() for _ in range(200)])) / 200
        rows = distributed.evaluate_many(WORK[:1], args.block, ENV_ID, args.block)[0]
        results[workers] = wall
        size = len(pickle.dumps(rows)) / 1024
        print(
            f"Ray, {workers} worker(s): {wall:.2f} s, {episodes / wall:.1f} episodes/s, {n_tasks} tasks, "
            f"overhead {per_task * 1e3:.2f} ms per empty task, {size:.1f} KiB per task result"
        )
        ray.shutdown()
    scale, vs_single = results[1] / results[2], single / results[1]
    print(f"speedup 2 workers / 1 worker: {scale:.2f}; 1 worker / single process: {vs_single:.2f}")


if __name__ == "__main__":
    main()
