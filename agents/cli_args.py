"""Argument types of the agents' command lines: a bad value fails at parsing, with a usage
message and exit status 2, before anything is trained or written. :func:`run_command` ends a
command the same way when a value is refused later (an env option, a config key)."""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

#: Set (to anything but empty) for the traceback of a refused value instead of its message.
TRACEBACK_VARIABLE = "LATTICEWELD_TRACEBACK"


#: The errors of a path the user gave that cannot be read (a run, a summary, a config).
PATH_ERRORS = (FileNotFoundError, IsADirectoryError, NotADirectoryError, PermissionError)


def run_command(main: Callable[[], None], prog: str) -> None:
    """Runs a command's `main`. A ``ValueError`` (the project's error for a refused value: it
    names the parameter and its valid range, from the env, a config or a policy) or a path
    that cannot be read (:data:`PATH_ERRORS`: a missing run, summary or config) ends it with
    ``<prog>: error: <message>`` and exit status 2, as a bad argument does, not a traceback;
    with :data:`TRACEBACK_VARIABLE` set it is raised as it is."""
    try:
        main()
    except (ValueError, *PATH_ERRORS) as exc:
        if os.environ.get(TRACEBACK_VARIABLE):
            raise
        print(f"{prog}: error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None


def _whole(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None


def positive_int(text: str) -> int:
    """A whole number >= 1."""
    value = _whole(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} is out of range: valid values are whole numbers >= 1")
    return value


def non_negative_int(text: str) -> int:
    """A whole number >= 0 (seeds)."""
    value = _whole(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{value} is out of range: valid values are whole numbers >= 0")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0 (learning rates)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (0 < value < float("inf")):
        raise argparse.ArgumentTypeError(f"{value} is out of range: valid values are finite numbers > 0")
    return value


def unit_interval(text: str) -> float:
    """A number in (0, 1] (filter gains)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (0 < value <= 1):
        raise argparse.ArgumentTypeError(f"{value} is out of range: valid values are in (0, 1]")
    return value


def json_options(text: str) -> dict[str, Any]:
    """A JSON object of env options; its arrays become tuples (``"v_ref_range": [0.005, 0.01]``).
    The env validates the names and values when it is built."""
    try:
        value = json.loads(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(f"{text!r} is not JSON ({exc})") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(f"{text!r} is not a JSON object of options")
    return {k: tuple(v) if isinstance(v, list) else v for k, v in value.items()}


def existing_dir(text: str) -> Path:
    """A directory that exists."""
    path = Path(text)
    if not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is not an existing directory")
    return path


def add_jobs_argument(ap: argparse.ArgumentParser) -> None:
    """The benchmarks' `--jobs N`: (policy, scenario) pairs evaluated in N processes at once."""
    ap.add_argument(
        "--jobs",
        type=positive_int,
        default=1,
        help="evaluate this many (policy, scenario) pairs at once, each in its own process "
        "(default 1; the results do not depend on it)",
    )
