"""The paper reproduction command and its outputs."""

import csv
import subprocess
import sys

import latticeweld as lw
import numpy as np
from latticeweld.paper import CSV_COLUMNS


def test_paper_command_writes_csvs_plots_and_claims(tmp_path):
    out = tmp_path / "paper"
    subprocess.run([sys.executable, "-m", "latticeweld.cli", "paper", "--out", str(out)], check=True)
    for name in ["straight.csv", "turning.csv", "straight.png", "turning.png", "claims.md"]:
        assert (out / name).stat().st_size > 0, name
    with open(out / "straight.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0][: len(CSV_COLUMNS)] == CSV_COLUMNS
    assert len(rows) == 4002  # header + 0..40 s at 0.01 s
    assert (out / "straight.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "0.002 mm" in (out / "claims.md").read_text()


def test_straight_run_reaches_the_line_and_holds_the_speed():
    d = lw.paper_simulation("straight")
    t = d["t"]
    assert np.abs(d["x_c"][t >= 5.0] - 0.255).max() < 5e-4
    late = t >= 10.0
    assert np.abs(d["v_c"][late] - 0.0075).max() < 1e-5
    assert np.abs(d["v_weld"][late] - 0.0075).max() < 1e-4


def test_turning_run_tuned_tracks_reference_and_weld_speed():
    d = lw.paper_simulation("turning", "tuned")
    turning = (d["phase"] == 1) & (d["t"] >= 2.0)
    rel = np.abs(d["phi_dot"] - d["phi_dot_ref"])[turning] / np.abs(d["phi_dot_ref"][turning])
    assert rel.max() < 0.05
    corner = np.hypot(d["tip_x"], d["tip_y"] - 0.245) < 0.002
    v = d["v_weld"][turning & ~corner & (d["t"] >= 5.0)]
    assert np.abs(v - 0.0075).max() < 1.1e-3


def test_paper_simulation_rejects_bad_arguments():
    import pytest

    with pytest.raises(ValueError, match="scenario"):
        lw.paper_simulation("zigzag")
    with pytest.raises(ValueError, match="dt"):
        lw.paper_simulation("straight", dt=-1.0)
    with pytest.raises(ValueError, match="duration"):
        lw.paper_simulation("straight", duration=float("nan"))
