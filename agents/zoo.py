"""RL Zoo's scripts with the latticeweld envs registered.

    .venv/bin/python -m agents.zoo record_video --algo ppo --env LatticeWeld/CornerTurn-v1 \\
        -f agents/pretrained --exp-id 1 -n 1300 -o out/videos

``rl_zoo3.train`` and ``rl_zoo3.enjoy`` take ``--gym-packages latticeweld`` and need no shim;
``rl_zoo3.record_video`` (and ``record_training``) has no such option, so this imports
latticeweld (registering the envs) and then runs the named RL Zoo script with the remaining
arguments, unchanged.
"""

from __future__ import annotations

import runpy
import sys

SCRIPTS = ("train", "enjoy", "record_video", "record_training")


def main(argv: list[str] | None = None) -> None:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] not in SCRIPTS:
        sys.exit(f"usage: python -m agents.zoo {{{','.join(SCRIPTS)}}} [RL Zoo arguments]\n{__doc__}")
    import latticeweld  # noqa: F401  (registers the envs)

    script, rest = args[0], args[1:]
    sys.argv = [f"rl_zoo3.{script}", *rest]
    runpy.run_module(f"rl_zoo3.{script}", run_name="__main__", alter_sys=True)


if __name__ == "__main__":
    main()
