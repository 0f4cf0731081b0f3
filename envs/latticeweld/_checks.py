"""Argument rules shared by the single env, the vector env and the SB3 VecEnv: one rule for
seeds, and the per-episode option log kept as the latest value per option."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

SEED_MAX = 2**64 - 1


def check_seed(seed: Any, name: str = "seed") -> int:
    """A seed as an int, or ValueError/TypeError naming ``name``: whole numbers in
    [0, 2**64 - 1] only (no bool, float, string or negative value)."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(
            f"invalid {name} = {seed!r} ({type(seed).__name__}): expected an int in [0, 2**64 - 1]"
        )
    if not 0 <= int(seed) <= SEED_MAX:
        raise ValueError(f"invalid {name} = {seed!r}: valid range is [0, 2**64 - 1]")
    return int(seed)


def seeds_for(seed: Any, num_envs: int) -> list[int] | None:
    """Gymnasium's convention: an int seed means seed + i (mod 2**64), a list gives one seed
    per env; every seed follows :func:`check_seed`."""
    if seed is None:
        return None
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)):
        return [(check_seed(seed) + i) % 2**64 for i in range(num_envs)]
    if isinstance(seed, (str, bytes)) or not hasattr(seed, "__iter__"):
        check_seed(seed)  # raises with the rule
    seeds = list(seed)
    if len(seeds) != num_envs:
        raise ValueError(f"invalid seed: expected {num_envs} seeds, got {len(seeds)}")
    return [check_seed(s, f"seed[{i}]") for i, s in enumerate(seeds)]


def merge_options(log: dict[str, Any], options: Mapping[str, Any]) -> None:
    """Records ``options`` (already accepted by the core) in ``log``, keeping only what still
    matters, in order: a name replaces its earlier value; a fixed ``x`` also ends an earlier
    ``x_range`` draw (and ``noise`` every ``noise.<channel>``). Replaying the log one entry
    per ``set_options`` call gives the same config however many calls built it, and the log
    holds at most one entry per name."""
    for name, value in options.items():
        superseded = {name}
        if not name.endswith("_range") and "." not in name:
            superseded.add(name + "_range")
            superseded.update(k for k in log if k.startswith(name + "."))
        for old in superseded & log.keys():
            del log[old]
        log[name] = value


def replay_options(log: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The ``set_options`` calls that rebuild a logged config, one option each, in order."""
    return [{name: value} for name, value in log.items()]
