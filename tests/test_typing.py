"""The package's types under ``mypy --strict``, as a user's script sees them: real return
types, and options, tasks and modes checked by name (a misspelling is a type error)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from latticeweld import _core, spec, types

TYPING = Path(__file__).parent / "typing"


def _mypy_errors(script: Path) -> dict[int, list[str]]:
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--no-error-summary", str(script)],
        capture_output=True,
        text=True,
        check=False,
    )
    errors: dict[int, list[str]] = {}
    for line in proc.stdout.splitlines():
        m = re.match(rf"(?:.*/)?{re.escape(script.name)}:(\d+): error: (.*)", line)
        if m:
            errors.setdefault(int(m.group(1)), []).append(m.group(2))
    assert proc.returncode in (0, 1), proc.stdout + proc.stderr
    return errors


def test_a_correct_script_passes_strict_mypy_with_real_return_types():
    assert _mypy_errors(TYPING / "strict_user_script.py") == {}


def test_each_misspelling_is_rejected_and_nothing_else():
    script = TYPING / "misspelled_options.py"
    marked = {i for i, line in enumerate(script.read_text().splitlines(), 1) if line.endswith("# rejected")}
    assert len(marked) >= 9
    assert set(_mypy_errors(script)) == marked


def test_the_option_typed_dicts_list_every_option_by_name():
    names = {o[0] for o in spec.OPTIONS}
    drawn = {f"{o[0]}_range" for o in spec.OPTIONS if o[4]}
    episode = {o[0] for o in spec.OPTIONS if not o[5]}
    assert set(types.EnvOptions.__annotations__) == names | drawn | {"params"}
    assert set(types.EpisodeOptions.__annotations__) == episode | drawn
    assert set(types.VectorResetOptions.__annotations__) == episode | drawn | {"reset_mask"}
    assert types.NoiseChannel.__args__ == tuple(_core.NOISE_CHANNELS)
