"""The latticeweld command line: what the installed package does by itself.

    latticeweld paper --out DIR          reproduce the paper's section 4 runs (CSV and plots)
    latticeweld envs                     list the registered envs and their options
    latticeweld zoo SCRIPT ...           an RL Zoo script with the envs registered
                                         (latticeweld.zoo; needs rl_zoo3)

``python -m latticeweld`` is the same command. ``latticeweld <command> --help`` shows each
command's arguments. Training, evaluation and the benchmarks are the repository's commands,
``python -m agents.<command>`` in a clone (``REPOSITORY_COMMANDS``): the package never
imports ``agents/``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

#: The repository's commands (agents/ of a clone), named here only to point at them.
REPOSITORY_COMMANDS = {
    "benchmark": "benchmark",
    "cell-benchmark": "cell_benchmark",
    "train": "train",
    "evaluate": "evaluate",
    "study": "study",
    "imitate": "imitate",
    "sweep": "sweep",
}


def _paper(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="latticeweld paper", description="Reproduce the paper's section 4 simulations (CSV and plots)."
    )
    parser.add_argument("--out", required=True, help="output directory (created if missing)")
    parser.add_argument(
        "--variant", choices=["paper", "tuned"], default="paper", help="controller (default: paper)"
    )
    args = parser.parse_args(argv)
    from .paper import reproduce

    if args.out.strip() == "":
        parser.error("invalid --out = '': give an output directory")
    try:
        written = reproduce(Path(args.out), args.variant)
    except OSError as exc:
        print(f"latticeweld paper: cannot write to --out {args.out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    for name, path in written.items():
        print(f"wrote {name}: {path}")
    return 0


def _envs(argv: list[str]) -> int:
    argparse.ArgumentParser(prog="latticeweld envs", description="List the registered envs.").parse_args(argv)
    from .spec import OPTIONS, TASKS

    for t in TASKS:
        print(f"{t.id:<30} max_episode_steps={t.max_episode_steps:<5} {t.summary}")
    print("\noptions (latticeweld.spec.OPTIONS):")
    for name, unit, valid, _doc, draw, fixed in OPTIONS:
        when = "construction" if fixed else "any reset"
        print(f"  {name + ('[_range]' if draw else ''):<28} {unit:<10} {valid:<34} set at {when}")
    return 0


def _zoo(argv: list[str]) -> int:
    from .zoo import SCRIPTS, run

    if not argv or argv[0] not in SCRIPTS:
        print(f"usage: latticeweld zoo {{{','.join(SCRIPTS)}}} [RL Zoo arguments]", file=sys.stderr)
        return 0 if argv[:1] in (["-h"], ["--help"]) else 2
    run(argv[0], argv[1:])
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(
        prog="latticeweld",
        description="The lattice-welding robot simulator: the paper's runs, the envs and RL Zoo's scripts.",
        epilog="Run `latticeweld <command> --help` for a command's arguments. Training, evaluation "
        "and the benchmarks are the repository's commands: `python -m agents.<command>` in a clone.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="command")
    sub.add_parser(
        "paper", help="reproduce the paper's section 4 simulations (CSV and plots)", add_help=False
    )
    sub.add_parser("envs", help="list the registered envs and their options", add_help=False)
    sub.add_parser(
        "zoo",
        help="run an RL Zoo script (train, enjoy, record_video) with the envs registered",
        add_help=False,
    )
    if not argv or argv[0] in ("-h", "--help"):
        parser.parse_args(argv)
        return 0
    command, rest = argv[0], argv[1:]
    if command == "paper":
        return _paper(rest)
    if command == "envs":
        return _envs(rest)
    if command == "zoo":
        return _zoo(rest)
    if command in REPOSITORY_COMMANDS:
        print(
            f"latticeweld: '{command}' is a repository command; in a clone of the repository "
            f"run `python -m agents.{REPOSITORY_COMMANDS[command]}` (after `bash scripts/setup.sh`)",
            file=sys.stderr,
        )
        return 2
    parser.parse_args(argv)  # prints the error and the valid commands
    return 2


if __name__ == "__main__":
    sys.exit(main())
