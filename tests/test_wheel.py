"""The Linux wheel, built by the command the wheel workflow (.github/workflows/wheels.yml) runs,
installs into a clean virtualenv with no Rust toolchain and no repository on the path, and
its envs pass Gymnasium's checker there (rendering included)."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHECK = """
import gymnasium as gym
import latticeweld
from gymnasium.utils.env_checker import check_env

ids = sorted(k for k in gym.registry if k.startswith("LatticeWeld/"))
for env_id in ids:
    check_env(gym.make(env_id, render_mode="rgb_array").unwrapped)
assert latticeweld.__file__.startswith(sys.prefix), latticeweld.__file__
print(len(ids))
"""


def test_the_abi3_wheel_installs_and_checks_in_a_clean_venv(tmp_path):
    workflow = (ROOT / ".github/workflows/wheels.yml").read_text()
    assert "args: --release --out dist" in workflow  # the command built here
    maturin = Path(sys.executable).with_name("maturin")
    subprocess.run(
        [str(maturin), "build", "--release", "--out", str(tmp_path / "dist"), "--quiet"],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    (wheel,) = (tmp_path / "dist").glob("latticeweld-*.whl")
    assert "-cp310-abi3-" in wheel.name and "linux" in wheel.name  # one wheel for CPython >= 3.10
    names = zipfile.ZipFile(wheel).namelist()
    assert {"latticeweld/py.typed", "latticeweld/_core.pyi"} <= set(names)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", str(wheel)], check=True)
    out = subprocess.run(
        [str(python), "-c", "import sys\n" + CHECK],
        cwd=tmp_path,  # not the repository: the installed wheel alone
        check=True,
        capture_output=True,
        text=True,
    )
    assert int(out.stdout.split()[-1]) >= 6
