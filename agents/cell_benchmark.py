"""The whole-cell benchmark: the analytic supervisors and the hybrids (analytic straights,
learned CornerTurn corner skill) on seeded randomised LatticeCell-v0 cells.

    .venv/bin/python -m agents.cell_benchmark [--episodes 100] [--out out/cell_benchmark]

Every policy welds the same seeded cells (widths 0.8-1.2 m, lengths 1.0-1.2 m drawn per
episode) in the corner benchmark's scenarios, except ``magnet`` (the magnet model holds P0
all episode, which a cell cannot use), and at its two other weld speeds, 5 and 10 mm/s (the
time limit stretched for the slower cell). Writes summary.csv and episodes.csv as each policy and
scenario ends (a run that stops keeps what it measured), then summary.md (every scenario),
sections.md (the nominal mean per straight run and corner), topview.png (one nominal cell per
policy, the bead coloured by its seam error) and cell.gif (one full cell).
``--policies`` also takes ``hybrid:<skill>``: the hybrid with any CornerTurn policy as its
corner skill (an agent, an MPC, or a run directory such as one of ``agents.imitate``).
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from latticeweld import markdown

from agents.cli_args import add_jobs_argument, positive_int, run_command
from agents.common import plain_doc, progress
from agents.evaluate import SUMMARY, evaluate_pairs, summarize, summary_table
from agents.policies import load_policy
from agents.scenarios import GENERALISATION, SCENARIOS, SEED_BASE

if TYPE_CHECKING:
    from latticeweld.envs import LatticeWeldEnv

ENV_ID = "LatticeWeld/LatticeCell-v0"
POLICIES = (
    "paper",
    "tuned",
    "hybrid_mpc",
    "hybrid_dagger",
    "hybrid_dagger_rolling",
    "hybrid_ppo",
    "hybrid_ppo_dr",
)
#: The randomised cells: sizes drawn per episode, from the env's seeded RNG.
CELLS = {"cell_width_range": (0.8, 1.2), "cell_length_range": (1.0, 1.2)}


def weld_speed_scenario(v_ref: float) -> dict[str, Any]:
    """A cell at weld speed `v_ref` (m/s), with the cell's time limit (900 s, set for its default
    7.5 mm/s) stretched as the weld is slower: a 5 mm/s cell takes 770-900 s."""
    import latticeweld as lw

    spec = lw.CoreEnv(cast(Any, lw.spec.TASK_BY_ID[ENV_ID].name)).env_spec
    stretch = max(1.0, spec.options()["v_ref"] / v_ref)
    return {"v_ref": v_ref, "max_episode_steps": int(np.ceil(spec.max_episode_steps * stretch))}


#: The corner benchmark's scenarios a cell can take (not the magnet: see the docstring), and
#: its weld speeds outside the default (the corner benchmark's generalisation speeds).
CELL_SCENARIOS = {k: v for k, v in SCENARIOS.items() if "magnet_hold" not in v} | {
    name: weld_speed_scenario(options["v_ref"])
    for name, options in GENERALISATION.items()
    if "v_ref" in options
}
COLUMNS = [st for st in SUMMARY if st.name != "duration_s"]


def run(episodes: int, out: Path, policies=POLICIES, scenarios=tuple(CELL_SCENARIOS), jobs: int = 1) -> Path:
    """Runs the benchmark, each (policy, scenario) pair in one of `jobs` processes."""
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    summary_rows, episode_rows = [], []
    nominal_sections: dict[str, list[list[dict[str, Any]]]] = {}
    bar = progress(total=len(scenarios) * len(policies), desc="cell benchmark", unit="pair")
    names = [(scenario, policy) for scenario in scenarios for policy in policies]
    work = [(policy, {**CELL_SCENARIOS[scenario], **CELLS}) for scenario, policy in names]
    pairs = evaluate_pairs(work, episodes, ENV_ID, jobs, sections=True)
    for (scenario, policy), (rows, _) in zip(names, pairs, strict=True):
        s = summarize(rows)
        summary_rows.append({"scenario": scenario, "policy": policy, **s})
        for r in rows:
            episode_rows.append(
                {
                    "scenario": scenario,
                    "policy": policy,
                    **{k: v for k, v in r.items() if k != "sections"},
                }
            )
        if scenario == "nominal":
            nominal_sections[policy] = [r["sections"] for r in rows]
        # Written as each pair ends, so a long run that stops keeps what it measured.
        write_csv(out / "summary.csv", summary_rows)
        write_csv(out / "episodes.csv", episode_rows)
        bar.update()
        bar.write(f"{scenario:>15} {policy:>14}: completion {s['completion_rate']:.0%}")
    bar.close()
    wall = time.perf_counter() - t0
    write_summary(out / "summary.md", summary_rows, episodes, wall)
    write_sections(out / "sections.md", nominal_sections)
    beads = {p: one_cell(p, SEED_BASE) for p in policies}
    plot_topview(beads, out / "topview.png")
    write_gif(out / "cell.gif", "hybrid_ppo" if "hybrid_ppo" in policies else policies[0], SEED_BASE)
    print(f"wrote {out} in {time.perf_counter() - t0:.0f} s (benchmark {wall:.0f} s)")
    return out


def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def write_summary(path: Path, rows: list[dict[str, Any]], episodes: int, wall: float) -> None:
    lines = [
        "# Whole-cell benchmark (LatticeCell-v0)",
        "",
        f"{episodes} seeded cells per policy and scenario (seeds {SEED_BASE}+; widths and lengths drawn "
        f"in {CELLS['cell_width_range']} x {CELLS['cell_length_range']} m), deterministic actions; "
        f"`python -m agents.cell_benchmark --episodes {episodes}`, {wall:.0f} s on this machine. "
        "Metrics are means over episodes (P0 drift and constraint violation: the largest), "
        "failed episodes included.",
    ]
    for scenario in dict.fromkeys(r["scenario"] for r in rows):
        lines += ["", f"## {scenario}", ""]
        lines += summary_table([r for r in rows if r["scenario"] == scenario], COLUMNS)
    path.write_text("\n".join(lines) + "\n")


def write_sections(path: Path, sections: dict[str, list[list[dict[str, Any]]]]) -> None:
    """Mean of each section's metrics over the nominal cells that reached it."""
    names = ("seam_rms_mm", "seam_max_mm", "speed_rmse_mm_s", "time_s", "p0_drift_max_mm")
    lines = [
        "# Nominal cells, section by section",
        "",
        "Means over the episodes whose tip welded the section.",
    ]
    for policy, episodes in sections.items():
        rows = []
        for k, first in enumerate(episodes[0]):
            reached = [e[k] for e in episodes if e[k]["time_s"] > 0]
            cells = [f"{np.mean([s[n] for s in reached]):.3f}" if reached else "—" for n in names]
            rows.append([first["section"], len(reached), *cells])
        lines += ["", f"## {policy}", "", *markdown.table(["section", "episodes", *names], rows)]
    path.write_text("\n".join(lines) + "\n")


def one_cell(policy_name: str, seed: int, frames_every: int = 0) -> dict[str, Any]:
    """One nominal cell (the benchmark's first seed and size draw) with the bead recorded."""
    import gymnasium as gym

    policy = load_policy(policy_name, ENV_ID)
    options: dict[str, Any] = {**CELLS, **getattr(policy, "env_kwargs", {})}
    env = gym.make(ENV_ID, render_mode="rgb_array", **options)
    base = cast("LatticeWeldEnv", env.unwrapped)
    policy = policy.bind(base)
    obs, _ = env.reset(seed=seed)
    frames: list[Any] = []
    k, done = 0, False
    info: dict[str, Any] = {}
    while not done:
        action, _ = policy.predict(obs[None], episode_start=np.array([k == 0]), deterministic=True)
        obs, _, te, tr, info = env.step(action[0])
        done = te or tr
        if frames_every and k % frames_every == 0:
            frames.append(env.render())
        k += 1
    frames.append(env.render())
    return {
        "bead": base.bead.copy(),
        "cell": base.cell,
        "reason": info["termination_reason"],
        "metrics": info["episode_metrics"],
        "frames": frames,
    }


#: Half-width of each corner's zoomed inset in the cell top view (m): the errors are mm on a
#: 1 m cell.
CORNER_ZOOM_M = 0.03


def plot_topview(beads: dict[str, dict[str, Any]], path: Path) -> None:
    """One nominal cell per policy from above, the bead coloured by its seam error, with a
    zoomed inset (±30 mm) at each of the cell's four corners."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    fig, axes = plt.subplots(
        1, len(beads), figsize=(4.6 * len(beads), 5.0), constrained_layout=True, squeeze=False
    )
    norm = plt.Normalize(0.0, 5.0)

    def draw(ax, run, stride: int, width: float, window: tuple[float, float] | None = None) -> None:
        x0, x1, y0, y1 = run["cell"]
        ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.3", lw=width)
        b = run["bead"][::stride]
        if len(b) > 1:
            segments = np.stack([b[:-1, :2], b[1:, :2]], axis=1)
            error_mm = np.abs(b[1:, 2]) * 1e3
            if window is not None:
                # An inset shows ±CORNER_ZOOM_M around its corner: only the segments with an end
                # near it (a whole bead per inset made the picture most of the cell run's tail).
                near = (np.abs(segments - np.asarray(window)) <= 2 * CORNER_ZOOM_M).all(axis=2).any(axis=1)
                segments, error_mm = segments[near], error_mm[near]
            lc = LineCollection(list(segments), cmap="viridis", norm=norm, linewidths=width)
            lc.set_array(error_mm)
            ax.add_collection(lc)

    for ax, (name, run) in zip(axes[0], beads.items(), strict=True):
        x0, x1, y0, y1 = run["cell"]
        draw(ax, run, 10, 3)
        m = run["metrics"]
        ax.set_title(
            f"{name}: {run['reason']}\nseam RMS {m['seam_rms_mm']:.2f} mm, corners {m['corners_done']}",
            fontsize=9,
        )
        ax.set_aspect("equal")
        ax.set_xlim(x0 - 0.05, x1 + 0.05)
        ax.set_ylim(y0 - 0.05, y1 + 0.05)
        ax.set_xlabel("X (m)")
        # Each corner zoomed, inside the cell beside it (axes-fraction bounds).
        z = CORNER_ZOOM_M
        for (cx, cy), (fx, fy) in zip(
            [(x0, y0), (x1, y0), (x1, y1), (x0, y1)],
            [(0.1, 0.1), (0.56, 0.1), (0.56, 0.62), (0.1, 0.62)],
            strict=True,
        ):
            inset = ax.inset_axes((fx, fy, 0.34, 0.28))
            draw(inset, run, 1, 1.5, window=(cx, cy))
            inset.set_xlim(cx - z, cx + z)
            inset.set_ylim(cy - z, cy + z)
            inset.set_aspect("equal")
            inset.set_xticks([cx - z, cx, cx + z], [f"{-z * 1e3:.0f}", "0", f"{z * 1e3:.0f}"], fontsize=6)
            inset.set_yticks([cy - z, cy, cy + z], [f"{-z * 1e3:.0f}", "0", f"{z * 1e3:.0f}"], fontsize=6)
            inset.tick_params(length=2, pad=1)
            ax.indicate_inset_zoom(inset, edgecolor="0.5", lw=0.6)
    axes[0][0].set_ylabel("Y (m)")
    sm = plt.cm.ScalarMappable(norm=norm, cmap="viridis")
    fig.colorbar(sm, ax=axes[0].tolist(), label="|seam error| (mm)", shrink=0.8)
    fig.suptitle(
        f"One nominal cell per policy (seed {SEED_BASE}); the bead coloured by its seam error; "
        f"insets: each corner, ±{CORNER_ZOOM_M * 1e3:.0f} mm (ticks in mm)"
    )
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write_gif(path: Path, policy: str, seed: int) -> None:
    from PIL import Image

    frames = one_cell(policy, seed, frames_every=50)["frames"]
    images = [Image.fromarray(f).resize((300, int(300 * f.shape[0] / f.shape[1]))) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=80, loop=0, optimize=True)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m agents.cell_benchmark",
        description=plain_doc(__doc__),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "--episodes",
        type=positive_int,
        default=100,
        help="seeded cells per policy and scenario (default 100)",
    )
    ap.add_argument("--out", type=Path, default=Path("out/cell_benchmark"), help="output directory")
    ap.add_argument("--policies", nargs="*", default=list(POLICIES), help="policies (default: all)")
    ap.add_argument(
        "--scenarios", nargs="*", default=list(CELL_SCENARIOS), choices=list(CELL_SCENARIOS), help="scenarios"
    )
    add_jobs_argument(ap)
    args = ap.parse_args(argv)
    run(args.episodes, args.out, tuple(args.policies), tuple(args.scenarios), args.jobs)


if __name__ == "__main__":
    run_command(main, "python -m agents.cell_benchmark")
