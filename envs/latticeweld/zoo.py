"""RL Zoo's scripts with the latticeweld envs registered, from the installed package alone.

    python -m latticeweld.zoo record_video --algo ppo --env LatticeWeld/CornerTurn-v2 \\
        -f agents/pretrained --exp-id 1 -n 1300 -o videos
    latticeweld zoo enjoy --algo ppo --env LatticeWeld/CornerTurn-v2 -f agents/pretrained --exp-id 1

``rl_zoo3.record_video``, ``enjoy`` and ``record_training`` have no ``--gym-packages``
option, so RL Zoo as installed cannot see the ids; this imports latticeweld (registering
them) and runs the named RL Zoo script with the remaining arguments. It needs rl_zoo3 (the
``agents`` extra) and nothing outside the package. ``python -m agents.zoo`` (in a clone)
adds the configs' training-only options to ``train``.
"""

from __future__ import annotations

import runpy
import sys

__all__ = ["SCRIPTS", "main", "run"]

#: The RL Zoo scripts this runs.
SCRIPTS = ("train", "enjoy", "record_video", "record_training")


def run(script: str, args: list[str]) -> None:
    """Runs ``rl_zoo3.<script>`` with ``args``, the envs registered."""
    if script not in SCRIPTS:
        raise ValueError(f"invalid RL Zoo script = {script!r}: valid values are {list(SCRIPTS)}")
    import importlib.util

    if importlib.util.find_spec("rl_zoo3") is None:
        sys.exit("latticeweld zoo: needs RL Zoo: pip install 'latticeweld[agents]'")
    import latticeweld  # noqa: F401  (registers the envs)

    sys.argv = [f"rl_zoo3.{script}", *args]
    runpy.run_module(f"rl_zoo3.{script}", run_name="__main__", alter_sys=True)


def main(argv: list[str] | None = None) -> None:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] not in SCRIPTS:
        sys.exit(f"usage: python -m latticeweld.zoo {{{','.join(SCRIPTS)}}} [RL Zoo arguments]\n{__doc__}")
    run(args[0], args[1:])


if __name__ == "__main__":
    main()
