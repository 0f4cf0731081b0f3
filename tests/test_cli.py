"""The one command line: `latticeweld` and `python -m latticeweld`, with subcommands."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "latticeweld", *args], cwd=cwd, capture_output=True, text=True
    )


def test_help_lists_every_command_without_rst_markup():
    out = run("--help")
    assert out.returncode == 0
    for command in ("paper", "envs", "benchmark", "train", "evaluate", "study", "zoo"):
        assert f"    {command}" in out.stdout
    assert "``" not in out.stdout


def test_the_console_script_is_the_same_command():
    exe = shutil.which("latticeweld", path=str(Path(sys.executable).parent))
    assert exe is not None
    out = subprocess.run([exe, "envs"], capture_output=True, text=True, cwd="/")
    assert out.returncode == 0 and "LatticeWeld/CornerTurn-v2" in out.stdout


@pytest.mark.parametrize("command", ["train", "evaluate", "benchmark", "study"])
def test_agent_commands_show_their_arguments_with_help_from_anywhere(command, tmp_path):
    out = run(command, "--help", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith(f"usage: latticeweld {command}") and "``" not in out.stdout
    # Every argument has a help text: on its line, or on the next (argparse wraps long names).
    lines = out.stdout.split("options:")[1].splitlines()
    for i, line in enumerate(lines):
        if line.startswith("  --"):
            own = line.strip().split("  ", 1)
            assert len(own) == 2 or lines[i + 1].startswith(" " * 10), line


def test_an_unknown_command_is_a_clear_error():
    out = run("bogus")
    assert out.returncode == 2 and "invalid choice: 'bogus'" in out.stderr


@pytest.mark.parametrize(
    ("args", "flag"),
    [
        (("evaluate", "--policy", "paper", "--episodes", "0"), "--episodes"),
        (("benchmark", "--episodes", "-1"), "--episodes"),
        (("cell-benchmark", "--episodes", "0"), "--episodes"),
        (("train", "--agent", "ppo", "--timesteps", "-1"), "--timesteps"),
        (("train", "--agent", "ppo", "--torch-threads", "0"), "--torch-threads"),
        (("train", "--agent", "ppo", "--seed", "-1"), "--seed"),
        (("study", "--agent", "ppo", "--every", "0", "--curve-table", "."), "--every"),
        (("study", "--agent", "ppo", "--curve-table", "/nonexistent"), "--curve-table"),
    ],
)
def test_bad_arguments_fail_at_parsing_and_write_nothing(args, flag, tmp_path):
    out = run(*args, cwd=tmp_path)
    assert out.returncode == 2, (out.returncode, out.stderr)
    assert "usage:" in out.stderr and f"error: argument {flag}" in out.stderr, out.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_missing_agents_dependency_names_the_extra(tmp_path):
    # A clone without the agents extra: yaml cannot be imported.
    blocker = tmp_path / "sitecustomize.py"
    blocker.write_text("import sys\nsys.modules['yaml'] = None\n")
    env = {**__import__("os").environ, "PYTHONPATH": str(tmp_path)}
    out = subprocess.run(
        [sys.executable, "-m", "latticeweld", "benchmark", "--help"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=env,
    )
    assert out.returncode == 2 and "latticeweld[agents]" in out.stderr and "Traceback" not in out.stderr
