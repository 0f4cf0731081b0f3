"""examples/: each script runs as a user runs it, with tiny budgets."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")

ROOT = Path(__file__).resolve().parents[1]


def run(script: str, *args: str, pythonpath: bool = False) -> str:
    """Runs an example exactly as its docstring says (no PYTHONPATH), from the clone; a test
    script (``pythonpath``) with the clone on the path."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if pythonpath:
        env["PYTHONPATH"] = str(ROOT)
    proc = subprocess.run(
        [sys.executable, script, *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    return proc.stdout


def test_train_ppo_native_with_eval_callback(tmp_path):
    out = run("examples/train_ppo_native.py", "--timesteps", "8192", "--eval-freq", "4096",
              "--eval-episodes", "2", "--out", str(tmp_path))  # fmt: skip
    assert "best evaluation return" in out
    assert (tmp_path / "best_model.zip").exists() and (tmp_path / "vecnormalize.pkl").exists()


def test_compare_policies_prints_one_row_per_policy():
    out = run("examples/compare_policies.py", "--episodes", "2", "--policies", "paper", "ppo")
    assert out.count("%") == 2 and "\npaper " in out and "\nppo " in out


def test_record_episode_writes_a_video(tmp_path):
    run("examples/record_episode.py", "--out", str(tmp_path), "--max-steps", "5")
    assert list(tmp_path.glob("*.mp4"))


def test_batched_rollout_completes_every_corner():
    out = run("examples/batched_rollout.py", "--num-envs", "64")
    assert "64 episodes ended, 64 completed the corner" in out


def test_the_typed_user_script_runs():
    out = run("tests/typing/sb3_user_script.py", pythonpath=True)
    assert out.count("+/-") == 3


@pytest.mark.parametrize(
    "script", sorted(p.name for p in (ROOT / "benchmarks").glob("*.py") if p.name != "jax_peer.py")
)
def test_every_benchmark_script_starts_as_its_docstring_runs_it(script):
    # `.venv/bin/python benchmarks/<script> --help` from the clone, no PYTHONPATH: the script
    # finds agents/ and every import it needs (jax_peer.py is a module the throughput script
    # imports, not a command).
    assert "usage:" in run(f"benchmarks/{script}", "--help")
