"""The info an episode's end adds, declared once. The single env's dict (built by the core's
binding), the vector env's masked arrays and SB3's per-env dicts carry these keys with the
same values; ``tests/test_episode_end.py`` checks the three against each other."""

from __future__ import annotations

from typing import Any

import numpy as np

from .spec import METRIC_NAMES, OUTCOME_NAMES

#: Keys an episode's end adds to the step's info (LatticeCell's single env also adds
#: ``section_metrics``; batches give them through ``section_metrics(i)``).
EPISODE_END_KEYS = ("episode_metrics", "termination_reason", "termination_code", "numerical_blowup")

_OUTCOME_NAME_ARRAY = np.array(OUTCOME_NAMES, dtype=object)


def row(raw: dict[str, Any], i: int) -> dict[str, Any]:
    """Env ``i``'s end info from a batch step's raw arrays: the single env's dict."""
    reason = OUTCOME_NAMES[int(raw["termination_code"][i])]
    return {
        "episode_metrics": {**{k: raw[k][i].item() for k in METRIC_NAMES}, "termination_reason": reason},
        "termination_reason": reason,
        "termination_code": int(raw["termination_code"][i]),
        "numerical_blowup": bool(raw["numerical_blowup"][i]),
    }


def columns(raw: dict[str, Any], mask: np.ndarray) -> dict[str, Any]:
    """The end info of the envs in ``mask`` as Gymnasium's masked arrays (``_<key>``)."""
    # One read-only copy of the mask serves every "_<key>" (it must not alias `raw`'s).
    mask = mask.copy()
    mask.flags.writeable = False
    metrics: dict[str, Any] = {}
    for k in METRIC_NAMES:
        metrics[k] = raw[k]
        metrics["_" + k] = mask
    reasons = _OUTCOME_NAME_ARRAY[raw["termination_code"]]  # one take, not N lookups
    reasons[~mask] = None
    metrics["termination_reason"] = reasons
    metrics["_termination_reason"] = mask
    values = {
        "episode_metrics": metrics,
        "termination_reason": reasons,
        "termination_code": raw["termination_code"],
        "numerical_blowup": raw["numerical_blowup"],
    }
    out: dict[str, Any] = {}
    for k in EPISODE_END_KEYS:
        out[k] = values[k]
        out["_" + k] = mask
    return out
