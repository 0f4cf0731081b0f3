"""The evaluation as Ray tasks: each (policy, scenario, block of seeds) is one task, run on a
local Ray instance or on a cluster (``ray start --head`` on one machine, ``ray start
--address=<head>:6379`` on the others, every node with this clone and its .venv). Episodes
depend only on their seed, and a learned policy's inference does not depend on the batch
(agents.policies.INFERENCE_CHUNK), so the results equal the single-process run's exactly.

    .venv/bin/python -m agents.benchmark --ray [ADDRESS] [--ray-block 25]
    .venv/bin/python -m agents.evaluate --policy tuned --ray [ADDRESS]
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from agents.cli_args import positive_int

ROOT = Path(__file__).resolve().parents[1]


def add_arguments(ap) -> None:
    """The `--ray [ADDRESS]` and `--ray-block` options of the evaluation commands."""
    ap.add_argument(
        "--ray",
        nargs="?",
        const="local",
        default=None,
        metavar="ADDRESS",
        help="run blocks of seeds as Ray tasks: on a local Ray instance, or on the cluster at ADDRESS",
    )
    ap.add_argument("--ray-block", type=positive_int, default=25, help="seeds per Ray task (default 25)")


def init(address: str | None = None, num_cpus: int | None = None) -> None:
    """Connects to `address` (a cluster), or starts a local Ray instance when it is None or
    "local". Workers get this clone on their path."""
    import ray

    if ray.is_initialized():
        return
    runtime_env = {"env_vars": {"PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}}
    if address in (None, "", "local"):
        ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False, runtime_env=runtime_env)
    else:
        ray.init(address=address, log_to_driver=False, runtime_env=runtime_env)


def _evaluate_block(
    evaluate: Callable[..., list[dict[str, Any]]],
    policy: str,
    scenario: Any,
    episodes: int,
    env_id: str,
    seed_base: int,
    sections: bool,
):
    return evaluate(policy, scenario, episodes, env_id, num_threads=1, seed_base=seed_base, sections=sections)


def evaluate_many(
    work: list[tuple[str, Any]],
    episodes: int,
    env_id: str,
    block: int = 25,
    seed_base: int | None = None,
    sections: bool = False,
    *,
    evaluate: Callable[..., list[dict[str, Any]]],
) -> list[list[dict[str, Any]]]:
    """Rows of every (policy, scenario) in `work`, in seed order, from Ray tasks of `block`
    seeds each (call :func:`init` first). ``evaluate`` is ``agents.evaluate.evaluate`` (given
    by the caller, which sits above this module)."""
    import ray

    from agents.scenarios import SEED_BASE

    base = SEED_BASE if seed_base is None else seed_base
    remote = ray.remote(num_cpus=1)(_evaluate_block)
    refs = []
    for policy, scenario in work:
        blocks = [(start, min(block, episodes - start)) for start in range(0, episodes, block)]
        refs.append(
            [
                remote.remote(evaluate, policy, scenario, n, env_id, base + start, sections)
                for start, n in blocks
            ]
        )
    out = []
    for per_work in refs:
        rows: list[dict[str, Any]] = []
        for part in ray.get(per_work):
            rows.extend(part)
        out.append(rows)
    return out
