"""The paper's §4 simulations: CSV files and Fig. 5/6-style plots."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from . import _core
from .types import PaperScenario, Variant

__all__ = ["run", "write_csv", "plot", "reproduce", "claims_markdown", "CSV_COLUMNS"]

#: The CSV columns, SI units, in this order: the state and inputs first, then the seam quantities.
CSV_COLUMNS = ["t", "x_c", "y_c", "phi", "phi_dot", "v_c", "v_weld", "x_s", "x_ts", "tau_r", "tau_l", "tau_s"]


def run(
    scenario: PaperScenario, variant: Variant = "paper", duration: float | None = None, dt: float = 0.01
) -> dict[str, np.ndarray]:
    """Runs ``"straight"`` (Fig. 5) or ``"turning"`` (Fig. 6); returns {column: array} (SI)."""
    return _core.paper_simulation(scenario, variant, duration, dt)


def write_csv(data: dict[str, np.ndarray], path: Path) -> None:
    columns = CSV_COLUMNS + [c for c in data if c not in CSV_COLUMNS]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for row in zip(*(data[c] for c in columns), strict=True):
            w.writerow([f"{v:.10g}" for v in row])


def plot(data: dict[str, np.ndarray], scenario: str, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = data["t"]
    fig, ax = plt.subplots(3, 2, figsize=(11, 10), constrained_layout=True)
    ax = ax.ravel()
    ax[0].plot(t, data["v_weld"] * 1e3)
    ax[0].axhline(7.5, color="k", ls=":", lw=1, label="reference 7.5 mm/s")
    ax[0].set(title="(a) welding speed v_weld", ylabel="mm/s")
    ax[0].legend()
    if scenario == "straight":
        ax[1].plot(t, data["x_c"] * 1e3, label="x_c")
        ax[1].axhline(255, color="k", ls=":", lw=1, label="line x = 255 mm")
        ax[1].set(title="(b) position x_c", ylabel="mm")
    else:
        ax[1].plot(t, data["phi_dot"], label="phi_dot")
        ax[1].plot(t, data["phi_dot_ref"], "k:", label="reference (eq 44)")
        ax[1].set(title="(b) angular velocity", ylabel="rad/s")
    ax[1].legend()
    ax[2].plot(t, data["u_p_r"], label="u_p right")
    ax[2].plot(t, data["u_p_l"], label="u_p left")
    ax[2].set(title="(c) control input for mobile robot u_p (wheel accelerations)", ylabel="rad/s²")
    ax[2].legend()
    ax[3].plot(t, data["x_s"] * 1e3)
    ax[3].axhline(80, color="k", ls=":", lw=1, label="x_s^d = 80 mm")
    ax[3].set(title="(d) distance of the seam tracking sensor x_s", ylabel="mm")
    ax[3].legend()
    ax[4].plot(t, data["x_ts"] * 1e3)
    ax[4].set(title="(e) distance of the torch slider x_ts", ylabel="mm")
    ax[5].plot(t, data["tau_s"])
    ax[5].set(title="(f) control input for torch slider u_s = tau_s", ylabel="N m (paper units)")
    for a in ax:
        a.set_xlabel("t (s)")
        a.grid(alpha=0.3)
    fig.suptitle(title)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def claims_markdown() -> str:
    """The §4 claims measured on our model, as a Markdown table."""
    lines = [
        "| claim | paper | ours, paper controller | ours, tuned controller | unit |",
        "|---|---|---|---|---|",
    ]
    for _key, claim, paper_value, unit, ours_paper, ours_tuned in _core.paper_claims():
        tuned = "n/a" if np.isnan(ours_tuned) else f"{ours_tuned:.4g}"
        lines.append(f"| {claim} | {paper_value} | {ours_paper:.4g} | {tuned} | {unit} |")
    return "\n".join(lines) + "\n"


def reproduce(out: Path, variant: Variant = "paper") -> dict[str, Path]:
    """Writes straight.csv, turning.csv, straight.png (Fig. 5), turning.png (Fig. 6) and
    claims.md (the §4 claims measured on our model) to ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = {}
    scenarios: tuple[tuple[PaperScenario, str], ...] = (("straight", "Fig. 5"), ("turning", "Fig. 6"))
    for scenario, fig in scenarios:
        data = run(scenario, variant)
        csv_path = out / f"{scenario}.csv"
        png_path = out / f"{scenario}.png"
        write_csv(data, csv_path)
        plot(
            data, scenario, png_path, f"{fig}-style {scenario} locomotion, {variant} controller (latticeweld)"
        )
        written[f"{scenario}.csv"] = csv_path
        written[f"{scenario}.png"] = png_path
    claims_path = out / "claims.md"
    claims_path.write_text(claims_markdown())
    written["claims.md"] = claims_path
    return written
