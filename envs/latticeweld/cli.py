"""The latticeweld command line.

    latticeweld paper --out DIR          reproduce the paper's section 4 runs (CSV and plots)
    latticeweld envs                     list the registered envs and their options
    latticeweld benchmark|cell-benchmark|train|evaluate|study|zoo ...
                                         the agents' commands (from a clone of the repository,
                                         where agents/ sits beside the package)

``python -m latticeweld`` is the same command. ``latticeweld <command> --help`` shows each
command's arguments.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

#: Commands run by the agents package of a clone: name -> (module, help).
AGENT_COMMANDS = {
    "benchmark": ("agents.benchmark", "learned vs analytic policies on seeded scenarios (the main job)"),
    "cell-benchmark": (
        "agents.cell_benchmark",
        "the whole-cell benchmark on randomised LatticeCell-v0 cells",
    ),
    "train": ("agents.train", "train an agent (PPO, SAC, residual PPO) on the native batched env"),
    "evaluate": ("agents.evaluate", "evaluate one policy on seeded episodes of a scenario"),
    "study": ("agents.study", "train several seeds of an agent and report their learning curves"),
    "zoo": ("agents.zoo", "run an RL Zoo script (train, enjoy, record_video) with the envs registered"),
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


def _clone_root() -> Path | None:
    """The clone holding agents/: the package's own checkout (an editable install from
    scripts/setup.sh), else the working directory."""
    for root in (Path(__file__).resolve().parents[2], Path.cwd()):
        if (root / "agents" / "__init__.py").exists():
            return root
    return None


def _agent_command(name: str, argv: list[str]) -> int:
    module_name, _ = AGENT_COMMANDS[name]
    root = _clone_root()
    if root is not None and str(root) not in sys.path:
        sys.path.insert(0, str(root))
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        top = (exc.name or "").split(".")[0]
        if top in ("agents", module_name.split(".")[0]):
            print(
                f"latticeweld {name}: needs the agents/ directory of a clone of the repository "
                "(run it from the clone's root, after `bash scripts/setup.sh`)",
                file=sys.stderr,
            )
        else:
            # A dependency of the agents (yaml, stable_baselines3, torch, ...) is missing.
            print(
                f"latticeweld {name}: needs the agents extra (missing module {exc.name!r}): "
                "pip install 'latticeweld[agents]', or `bash scripts/setup.sh` in the clone",
                file=sys.stderr,
            )
        return 2
    sys.argv = [f"latticeweld {name}", *argv]
    module.main(argv)
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(
        prog="latticeweld",
        description="The lattice-welding robot simulator: the paper's runs, the envs, and (from a clone) "
        "the agents.",
        epilog="Run `latticeweld <command> --help` for a command's arguments.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="command")
    sub.add_parser(
        "paper", help="reproduce the paper's section 4 simulations (CSV and plots)", add_help=False
    )
    sub.add_parser("envs", help="list the registered envs and their options", add_help=False)
    for name, (_, help_text) in AGENT_COMMANDS.items():
        sub.add_parser(name, help=help_text + " [clone only]", add_help=False)
    if not argv or argv[0] in ("-h", "--help"):
        parser.parse_args(argv)
        return 0
    command, rest = argv[0], argv[1:]
    if command == "paper":
        return _paper(rest)
    if command == "envs":
        return _envs(rest)
    if command in AGENT_COMMANDS:
        return _agent_command(command, rest)
    parser.parse_args(argv)  # prints the error and the valid commands
    return 2


if __name__ == "__main__":
    sys.exit(main())
