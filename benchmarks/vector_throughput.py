"""Batched throughput on this machine, all measured in one run:

(a) the pure-Rust batch loop (no Python inside; the upper limit of our code),
(b) our native VectorEnv called from Python,
(c) Gymnasium's SyncVectorEnv over our single env,
(d) EnvPool's Pendulum-v1 at the same N and threads (benchmark-only dependency),
(e) a JAX jit+vmap implementation of the same plant, physics only (benchmarks/jax_peer.py),
(f) the same physics-only loop in pure Rust: our own limit,
(g), (h) as (a) and (b) with the opt-in ``sampling="control_step"`` (metrics, reward sums and
episode-end checks once per control step instead of after every substep),

for random-action and paper-policy rollouts, N = 1..4096 and 1 or 2 threads.

    .venv/bin/pip install -r requirements-bench.txt
    .venv/bin/python benchmarks/vector_throughput.py [--quick] [--sizes 1024]

Prints a Markdown table of median env-steps/s, the target ratios at N = 1024, 2 threads,
the machine's own 2-thread ceiling on a pure arithmetic loop, and memory per env.
"""

from __future__ import annotations

import argparse
import gc
import resource
import statistics
import sys
import time
import warnings

import gymnasium as gym
import latticeweld as lw
import numpy as np
from latticeweld import _core

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))  # jax_peer
TASK = "corner_turn"
COARSE = {"sampling": "control_step"}


def budget_steps(n: int, per_call_us: float, seconds: float) -> int:
    return int(max(5, min(2000, seconds * 1e6 / (per_call_us * max(n, 1)))))


def rust_loop(n, threads, actions, seconds, task=TASK, **options):
    steps = budget_steps(n, 2.5, seconds)
    return n * steps / _core._bench_rust_rollout(task, n, threads, steps, actions, **options)


def v1_overhead(repeats: int, seconds: float) -> None:
    """CornerTurn-v1's odometry channels and turning-point check against v0, same run."""
    for threads in (1, 2):
        v0 = median_of(repeats, rust_loop, 1024, threads, "random", seconds, "corner_turn")
        v1 = median_of(repeats, rust_loop, 1024, threads, "random", seconds, "corner_turn_v1")
        print(
            f"- N = 1024, {threads} thread(s): v0 {v0:,.0f}, v1 {v1:,.0f} env-steps/s; "
            f"v1 step time {100 * (v0 / v1 - 1):+.1f}% (target <= 10%)"
        )


def vector_env(n, threads, actions, seconds, **options):
    venv = lw.CornerTurnVectorEnv(num_envs=n, num_threads=threads, task=TASK, **options)
    obs, _ = venv.reset(seed=0)
    steps = budget_steps(n, 3.0, seconds)
    rng = np.random.default_rng(0)
    acts = rng.uniform(-0.05, 0.05, size=(steps, n, 3)).astype(np.float32)
    policy = _core.BatchPolicy("paper", TASK, n, threads) if actions == "paper" else None
    start = None
    t0 = time.perf_counter()
    for k in range(steps):
        a = policy.predict(obs, start) if policy is not None else acts[k]
        obs, _, te, tr, _ = venv.step(a)
        start = (te | tr).tolist() if policy is not None else None
    return n * steps / (time.perf_counter() - t0)


def sync_vector_env(n, actions, seconds):
    venv = gym.vector.SyncVectorEnv([lambda: lw.CornerTurnEnv(task=TASK) for _ in range(n)])
    obs, _ = venv.reset(seed=0)
    steps = budget_steps(n, 8.0, seconds)
    rng = np.random.default_rng(0)
    acts = rng.uniform(-0.05, 0.05, size=(steps, n, 3)).astype(np.float32)
    policy = _core.BatchPolicy("paper", TASK, n, 1) if actions == "paper" else None
    t0 = time.perf_counter()
    for k in range(steps):
        a = policy.predict(obs) if policy is not None else acts[k]
        obs, *_ = venv.step(a)
    return n * steps / (time.perf_counter() - t0)


def rust_physics_only(n, threads, seconds):
    steps = budget_steps(n, 1.0, seconds)
    return n * steps / _core._bench_physics_only(TASK, n, threads, steps)


def jax_physics_only(n, seconds):
    from jax_peer import throughput

    return throughput(n, budget_steps(n, 1.0, seconds), lw.RobotParams())


def envpool_pendulum(n, threads, seconds):
    import envpool

    env = envpool.make_gymnasium("Pendulum-v1", num_envs=n, batch_size=n, num_threads=threads, seed=0)
    env.reset()
    steps = budget_steps(n, 0.5, seconds)
    rng = np.random.default_rng(0)
    acts = rng.uniform(-2, 2, size=(steps, n, 1)).astype(np.float32)
    t0 = time.perf_counter()
    for k in range(steps):
        env.step(acts[k])
    rate = n * steps / (time.perf_counter() - t0)
    env.close()
    return rate


def median_of(repeats, fn, *args, **kwargs):
    return statistics.median(fn(*args, **kwargs) for _ in range(repeats))


def rss_kib() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def memory_per_env(n=100_000) -> tuple[float, int]:
    gc.collect()
    before = rss_kib()
    venv = lw.CornerTurnVectorEnv(num_envs=n, task=TASK)
    venv.reset(seed=0)
    venv.step(np.zeros((n, 3), np.float32))
    after = rss_kib()
    del venv
    return (after - before) * 1024 / n, _core._env_size_bytes(TASK)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer N values and shorter measurements")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sizes", type=int, nargs="+", help="only these N (default 1, 4, ..., 4096)")
    ap.add_argument("--v1-overhead", action="store_true", help="only CornerTurn-v1's step time against v0")
    args = ap.parse_args()
    if args.v1_overhead:
        v1_overhead(args.repeats, 1.0)
        return
    warnings.filterwarnings("ignore", message=".*precision lowered.*")  # EnvPool's Box dtypes
    sizes = args.sizes or ([1, 16, 256, 1024, 4096] if args.quick else [1, 4, 16, 64, 256, 1024, 4096])
    seconds = 0.15 if args.quick else 1.0
    try:
        import envpool  # noqa: F401

        have_envpool = True
    except ImportError:
        have_envpool = False
        print("EnvPool is not installed (pip install -r requirements-bench.txt): column (d) is skipped.\n")

    try:
        import jax  # noqa: F401

        have_jax = True
    except ImportError:
        have_jax = False
        print("JAX is not installed (pip install -r requirements-bench.txt): column (e) is skipped.\n")

    rows = []
    results = {}
    for n in sizes:
        for threads in (1, 2):
            # Every column of a row is measured once per round, rounds repeated: a noisy
            # spell of this shared machine then hits all columns alike, not one of them.
            columns: dict[str, tuple] = {}
            for actions in ("random", "paper"):
                columns[f"a_{actions}"] = (rust_loop, (n, threads, actions, seconds), {})
                columns[f"b_{actions}"] = (vector_env, (n, threads, actions, seconds), {})
                if threads == 1:
                    columns[f"c_{actions}"] = (sync_vector_env, (n, actions, seconds), {})
            if have_envpool:
                columns["d_random"] = (envpool_pendulum, (n, threads, seconds), {})
            columns["f_physics"] = (rust_physics_only, (n, threads, seconds), {})
            columns["g_random"] = (rust_loop, (n, threads, "random", seconds, TASK), COARSE)
            columns["h_random"] = (vector_env, (n, threads, "random", seconds), COARSE)
            if have_jax and threads == 2:
                # XLA's CPU backend uses every core by itself; measured once per N.
                columns["e_physics"] = (jax_physics_only, (n, seconds), {})
            samples: dict[str, list[float]] = {k: [] for k in columns}
            for _ in range(args.repeats):
                for key, (fn, fn_args, fn_kwargs) in columns.items():
                    samples[key].append(fn(*fn_args, **fn_kwargs))
            r = {k: statistics.median(v) for k, v in samples.items()}
            results[(n, threads)] = r
            rows.append((n, threads, r))
            print(f"measured N={n} threads={threads}", flush=True)

    def fmt(v):
        return "-" if v is None else f"{v:,.0f}"

    print("\nMedian env-steps/s (corner_turn, default config: control_dt 0.1 s = 10 RK4 substeps).")
    print("(c) is single-threaded Python, so only the 1-thread row has it; (d) is EnvPool Pendulum-v1.\n")
    print(
        "| N | threads | (a) Rust random | (a) Rust paper | (b) VectorEnv random | (b) VectorEnv paper "
        "| (c) SyncVectorEnv random | (c) SyncVectorEnv paper | (d) EnvPool Pendulum random "
        "| (e) JAX physics only | (f) Rust physics only "
        "| (g) Rust random, control_step | (h) VectorEnv random, control_step |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for n, threads, r in rows:
        print(
            f"| {n} | {threads} | {fmt(r['a_random'])} | {fmt(r['a_paper'])} | {fmt(r['b_random'])} "
            f"| {fmt(r['b_paper'])} | {fmt(r.get('c_random'))} | {fmt(r.get('c_paper'))} "
            f"| {fmt(r.get('d_random'))} | {fmt(r.get('e_physics'))} | {fmt(r['f_physics'])} "
            f"| {fmt(r['g_random'])} | {fmt(r['h_random'])} |"
        )
    if (1024, 2) in results:
        r2, r1 = results[(1024, 2)], results[(1024, 1)]
        print("\nTargets at N = 1024, 2 threads:")
        if "e_physics" in r2:
            print(
                "- (b)/(e), VectorEnv random / JAX physics only: "
                f"{r2['b_random'] / r2['e_physics']:.2f}x (target >= 2x)"
            )
            print(
                "- (h)/(e), the same with sampling='control_step': "
                f"{r2['h_random'] / r2['e_physics']:.2f}x (target >= 2x)"
            )
        print(
            "- (a)/(f), full env / physics only, random: "
            f"{r2['a_random'] / r2['f_physics']:.2f} (target >= 0.7)"
        )
        print(
            "- (g)/(f), the same with sampling='control_step': "
            f"{r2['g_random'] / r2['f_physics']:.2f} (target >= 0.7)"
        )
        if "d_random" in r2:
            print(f"- (b)/(d), random actions: {r2['b_random'] / r2['d_random']:.2f}x (target >= 5x)")
        for kind in ("random", "paper"):
            print(f"- (b)/(a), {kind}: {r2[f'b_{kind}'] / r2[f'a_{kind}']:.2f} (target >= 0.8)")
            print(
                f"- (b) 2 threads / 1 thread, {kind}: "
                f"{r2[f'b_{kind}'] / r1[f'b_{kind}']:.2f}x (target >= 1.8x)"
            )
            print(f"- (a) 2 threads / 1 thread, {kind}: {r2[f'a_{kind}'] / r1[f'a_{kind}']:.2f}x")
        ceilings = [_core._bench_parallel_reference(20_000_000, 2) for _ in range(args.repeats)]
        ceiling = statistics.median(s / p for s, p in ceilings)
        print(f"- this machine's own 2-thread ceiling (pure arithmetic loop, same run): {ceiling:.2f}x")
    per_env, struct = memory_per_env()
    print(f"\nMemory per env: {per_env:,.0f} bytes measured (RSS growth over 100,000 envs incl. buffers);")
    print(f"{struct:,} bytes of env struct and seam path (bead recording off).")


if __name__ == "__main__":
    main()
