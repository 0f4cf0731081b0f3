"""The installed command line (`latticeweld`, `python -m latticeweld`: the package alone) and
the repository's commands (`python -m agents.<command>`)."""

import os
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


def agent(command: str, *args: str, cwd: Path = ROOT, env: dict | None = None) -> subprocess.CompletedProcess:
    """A repository command, run from the clone's root as documented (``cwd`` elsewhere finds
    the clone's agents/ through PYTHONPATH)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", f"agents.{command}", *args], cwd=cwd, capture_output=True, text=True, env=env
    )


def test_help_lists_every_command_without_rst_markup():
    out = run("--help")
    assert out.returncode == 0
    for command in ("paper", "envs", "zoo"):
        assert f"    {command}" in out.stdout
    assert "``" not in out.stdout
    assert "python -m agents.<command>" in out.stdout.replace("\n", " ").replace("-m  ", "-m ")


def test_the_installed_package_never_imports_the_repositorys_agents():
    import latticeweld.cli
    import latticeweld.zoo

    for module in (latticeweld.cli, latticeweld.zoo):
        assert "import agents" not in Path(module.__file__).read_text()
        assert "from agents" not in Path(module.__file__).read_text()
    out = run("benchmark", "--episodes", "3")
    assert out.returncode == 2
    assert "python -m agents.benchmark" in out.stderr and "Traceback" not in out.stderr


def test_the_console_script_is_the_same_command():
    exe = shutil.which("latticeweld", path=str(Path(sys.executable).parent))
    assert exe is not None
    out = subprocess.run([exe, "envs"], capture_output=True, text=True, cwd="/")
    assert out.returncode == 0 and "LatticeWeld/CornerTurn-v2" in out.stdout


@pytest.mark.parametrize("command", ["train", "evaluate", "benchmark", "study", "cell_benchmark"])
def test_repository_commands_show_their_arguments_with_help(command):
    out = agent(command, "--help")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith(f"usage: python -m agents.{command}") and "``" not in out.stdout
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
        (("cell_benchmark", "--episodes", "0"), "--episodes"),
        (("train", "--agent", "ppo", "--timesteps", "-1"), "--timesteps"),
        (("train", "--agent", "ppo", "--torch-threads", "0"), "--torch-threads"),
        (("train", "--agent", "ppo", "--seed", "-1"), "--seed"),
        (("study", "--agent", "ppo", "--every", "0", "--curve-table", "."), "--every"),
        (("study", "--agent", "ppo", "--curve-table", "/nonexistent"), "--curve-table"),
    ],
)
def test_bad_arguments_fail_at_parsing_and_write_nothing(args, flag, tmp_path):
    out = agent(*args, cwd=tmp_path)
    assert out.returncode == 2, (out.returncode, out.stderr)
    assert "usage:" in out.stderr and f"error: argument {flag}" in out.stderr, out.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_missing_agents_dependency_names_the_extra(tmp_path):
    # A clone without the agents extra: yaml cannot be imported.
    blocker = tmp_path / "sitecustomize.py"
    blocker.write_text("import sys\nsys.modules['yaml'] = None\n")
    out = agent("benchmark", "--help", env={"PYTHONPATH": f"{tmp_path}:{ROOT}"})
    assert out.returncode != 0
    assert "latticeweld[agents]" in out.stderr and "No module named 'yaml'" not in out.stderr.splitlines()[-1]


@pytest.mark.parametrize(
    ("args", "error", "message"),
    [
        (
            ("evaluate", "--policy", "mpc", "--env", "LatticeWeld/CornerTurn-v3", "--episodes", "2",
             "--options", '{"measurement_delay_range": [1, 1]}'),
            "ValueError", "invalid measurement_delay_range = (1, 1)",
        ),
        (("evaluate", "--policy", "tuned", "--episodes", "2", "--options", '{"noise": -1}'), "ValueError",
         "invalid noise"),
        # A path that cannot be read: a missing summary or run.
        (("benchmark", "--table", "nowhere.csv"), "FileNotFoundError",
         "[Errno 2] No such file or directory: 'nowhere.csv'"),
        (("evaluate", "--policy", "missing_run", "--episodes", "1"), "FileNotFoundError",
         "no trained model at missing_run"),
        (("imitate", "--report", "missing_run"), "FileNotFoundError", "[Errno 2] No such file or directory"),
    ],
)  # fmt: skip
def test_a_value_refused_after_parsing_ends_the_command_with_its_message(args, error, message, tmp_path):
    # An env option is checked where the env is built, past argparse, and a path is read there:
    # the same exit status 2 and one line naming the option and its valid range (or the path),
    # no traceback; and nothing written.
    out = agent(*args, cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.splitlines()
    assert any(line.startswith(f"python -m agents.{args[0]}: error: {message}") for line in lines), out.stderr
    assert "Traceback" not in out.stderr
    assert list(tmp_path.iterdir()) == []
    # With LATTICEWELD_TRACEBACK set, the error is raised as it is.
    out = agent(*args, cwd=tmp_path, env={"LATTICEWELD_TRACEBACK": "1"})
    assert out.returncode == 1 and "Traceback" in out.stderr and f"{error}: {message}" in out.stderr
