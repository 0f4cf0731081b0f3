"""The repository's agents: training, evaluation, the benchmarks (``python -m agents.<command>``
from a clone). They need the ``agents`` extra, checked here so that a missing dependency is
named with the command that installs it rather than as a bare import error."""

import importlib.util as _util

_MISSING = [m for m in ("yaml", "stable_baselines3", "torch") if _util.find_spec(m) is None]
if _MISSING:
    raise ImportError(
        f"agents/ needs the agents extra (missing {', '.join(_MISSING)}): pip install "
        "'latticeweld[agents]' (in the clone: pip install -e '.[agents]', or bash scripts/setup.sh)"
    )
