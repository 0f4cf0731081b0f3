"""Writes :mod:`latticeweld.types` from the core's tables: every closed set of names, the
options, the step info and the metrics are declared once in Rust, and their types follow.

    python -m latticeweld._typegen          # rewrite envs/latticeweld/types.py
    python -m latticeweld._typegen --check  # exit 1 if the file differs from the tables

``tests/test_spec.py`` runs the check, so a change to a core table that is not regenerated
fails the suite.
"""

from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path

from . import _core

TARGET = Path(__file__).with_name("types.py")
LINE = 110  # ruff's line length (pyproject.toml)

#: Render modes the package knows (``LatticeWeldEnv.metadata`` lists those available here).
RENDER_MODES = ("rgb_array", "human")
#: The options whose values are one of a set of names, and the Literal type that names it.
NAMED_OPTIONS = {"action_mode": "ActionMode", "residual": "Residual", "sampling": "Sampling"}

_HEADER = '''"""Types of the closed string sets, the step info and the episode metrics, for type checkers
(mypy, pyright) and for readers.

Generated from the core's tables by ``python -m latticeweld._typegen``: do not edit; change
the table in the core and regenerate (``tests/test_spec.py`` checks that this file is current).
Units and valid ranges: :data:`latticeweld.spec.OPTIONS`, ``METRICS``, ``STEP_INFO``.
"""

from __future__ import annotations

import sys
from typing import Literal, TypedDict

import numpy as np
import numpy.typing as npt

if sys.version_info >= (3, 11):
    from typing import Unpack
else:  # the package supports CPython 3.10 (abi3-py310)
    from typing_extensions import Unpack
'''


def _literal(name: str, values: list[str] | tuple[str, ...], doc: str | None = None) -> list[str]:
    """``name = Literal[...]`` on one line where it fits, else one value per line (the form
    ``ruff format`` keeps)."""
    out = [f"#: {doc}"] if doc else []
    one = f"{name} = Literal[{', '.join(repr_str(v) for v in values)}]"
    if len(one) <= LINE:
        return [*out, one]
    return [*out, f"{name} = Literal[", *(f"    {repr_str(v)}," for v in values), "]"]


def repr_str(value: str) -> str:
    return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _comment(text: str) -> list[str]:
    """``#: text`` wrapped inside a class body."""
    return textwrap.wrap(
        text, LINE - 4, initial_indent="    #: ", subsequent_indent="    #: ", break_on_hyphens=False
    )


def _with_unit(doc: str, unit: str) -> str:
    return doc if unit == "-" else f"{doc} ({unit})"


def _one_of(valid: str) -> list[str]:
    """The names of an option's "one of 'a', 'b'" range."""
    prefix = "one of "
    if not valid.startswith(prefix):
        raise ValueError(f"expected a range of names, got {valid!r}")
    return [v.strip().strip("'") for v in valid[len(prefix) :].split(",")]


def _option_type(name: str, valid: str) -> str:
    if name in NAMED_OPTIONS:
        return NAMED_OPTIONS[name]
    if name == "noise":  # a scale, or one std dev per channel
        return "float | dict[NoiseChannel, float]"
    return "int" if valid.startswith("whole numbers") else "float"


def _typed_dict(
    name: str, doc: str, fields: list[tuple[str, str, str]], base: str = "TypedDict", total: bool = True
) -> list[str]:
    """A TypedDict class: each field (name, type, comment) after its ``#:`` comment."""
    lines = ["", "", f"class {name}({base}{'' if total else ', total=False'}):"]
    lines += [f"    {line}" if line else "" for line in doc.splitlines()]
    lines.append("")
    for field, kind, comment in fields:
        if comment:
            lines += _comment(comment)
        lines.append(f"    {field}: {kind}")
    return lines


def render() -> str:
    """The text of ``types.py`` for the core's tables."""
    options = list(_core.OPTIONS)
    named = {name: _one_of(valid) for name, _, valid, *_ in options if name in NAMED_OPTIONS}
    literals: list[tuple[str, list[str] | tuple[str, ...], str]] = [
        ("TaskName", [t["name"] for t in _core.TASKS], "Core task names (``CoreEnv(task, ...)``)."),
        ("Variant", _core.VARIANTS, "Analytic controllers (``AnalyticPolicy(variant, ...)``)."),
        ("RenderMode", RENDER_MODES, "Render modes."),
        ("AutoresetModeName", _core.AUTORESET_MODES, "Vector envs' autoreset modes, by name."),
        ("PaperScenario", _core.PAPER_SCENARIOS, "The paper's simulations (``paper_simulation``)."),
        ("TurnDerivative", _core.TURN_DERIVATIVES, "How the turning law's derivative is realised."),
        ("BenchActions", _core.BENCH_ACTIONS, "Actions of the benchmark rollouts."),
        *(
            (NAMED_OPTIONS[name], values, f"Values of the ``{name}`` option.")
            for name, values in named.items()
        ),
        (
            "TerminationReason",
            [o[0] for o in _core.OUTCOMES],
            "Episode outcomes, in the order of their codes.",
        ),
    ]
    names = [name for name, *_ in literals]
    lines = [_HEADER.rstrip("\n"), "", "__all__ = ["]
    all_names = [
        "Unpack",
        *names,
        "NoiseChannel",
        "Range",
        "EpisodeOptions",
        "EnvOptions",
        "VectorResetOptions",
        "StepInfo",
        "SectionMetrics",
        "EpisodeMetrics",
    ]
    lines += [f"    {repr_str(n)}," for n in all_names]
    lines += ["]", ""]
    for name, values, doc in literals:
        lines += _literal(name, values, doc)
    lines += _literal("NoiseChannel", _core.NOISE_CHANNELS, "Sensor channels of ``noise={channel: std}``.")
    lines += ["#: A ``<name>_range`` option: (low, high), drawn per episode.", "Range = tuple[float, float]"]

    episode: list[tuple[str, str, str]] = []
    construction: list[tuple[str, str, str]] = []
    for name, unit, valid, doc, drawable, fixed in options:
        comment = f"{doc}; {unit}, valid {valid}" if unit != "-" else f"{doc}; valid {valid}"
        fields = [(name, _option_type(name, valid), comment)]
        if drawable:
            fields.append((f"{name}_range", "Range", f"{name} drawn uniformly per episode in [low, high]"))
        (construction if fixed else episode).extend(fields)
    construction.append(("params", "dict[str, float]", "nominal parameter overrides (RobotParams fields)"))
    lines += _typed_dict(
        "EpisodeOptions",
        '"""Options that may change between episodes (``reset(options=...)``, ``set_options``):\n'
        "each option not fixed at construction, its ``<name>_range`` draw where it has one, and\n"
        '``noise`` per channel."""',
        episode,
        total=False,
    )
    lines += _typed_dict(
        "EnvOptions",
        '"""Every option an env takes at construction: the episode options, those fixed at\n'
        'construction, and nominal parameter overrides (``params={"m_c": 18.0}``)."""',
        construction,
        base="EpisodeOptions",
        total=False,
    )
    lines += _typed_dict(
        "VectorResetOptions",
        '"""``reset(options=...)`` of a vector env: the episode options and which envs to reset."""',
        [("reset_mask", "npt.NDArray[np.bool_] | list[bool]", "the envs to reset (all when absent)")],
        base="EpisodeOptions",
        total=False,
    )
    lines += _typed_dict(
        "StepInfo",
        '"""Per-step info of a single env (true quantities, not observed)."""',
        [(name, kind, _with_unit(doc, unit)) for name, unit, doc, kind in _core.STEP_INFO],
    )
    lines += _typed_dict(
        "SectionMetrics",
        '"""One entry of ``section_metrics()``: a straight run or a corner of the seam."""',
        [
            ("section", "str", "the section's name"),
            *((n, "float", _with_unit(d, u)) for n, u, d in _core.SECTION_METRICS),
        ],
    )
    lines += _typed_dict(
        "EpisodeMetrics",
        '"""``info["episode_metrics"]`` of a single env."""',
        [
            *((n, kind, _with_unit(d, u)) for n, u, kind, d in _core.METRICS),
            ("termination_reason", "TerminationReason", "the outcome's name"),
        ],
    )
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m latticeweld._typegen", description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="only check that types.py is current")
    args = ap.parse_args(argv)
    text = render()
    if args.check:
        if TARGET.read_text() != text:
            print(f"{TARGET} is out of date: run python -m latticeweld._typegen", file=sys.stderr)
            return 1
        return 0
    TARGET.write_text(text)
    print(f"wrote {TARGET}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
