"""Write a model card (README.md, a learning-curve PNG and a GIF) beside every shipped model,
in the form of Hugging Face's stable-baselines3 cards: YAML front matter (``library_name``,
tags, a ``model-index`` with the mean return ± std per scenario), a load snippet with the
VecNormalize statistics, the hyperparameters inline, a GIF of one nominal episode.

    .venv/bin/python -m agents.model_card [--episodes 100] [--reuse]

An imitation run's card (agents.imitate) has the same metadata, GIF and evaluation, with its
recipe and every DAgger round's validation in place of the hyperparameters and the curve, and
a snippet that loads it with its observer (``agents.policies.load_policy``).

Everything comes from the run's ``meta.json`` and the evaluation this command runs (every
benchmark scenario on the seeded episodes of agents.evaluate), saved beside it as
``evaluation.json`` (``--reuse`` rewrites the cards from it without evaluating again). Models
without an eval.csv (the v0 ones, trained before checkpoint selection) get no curve.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path
from typing import Any

import numpy as np
from latticeweld import markdown

from agents.cli_args import positive_int, run_command
from agents.common import AGENTS, IMITATED, PRETRAINED, imitated_dir, plain_doc, run_files
from agents.evaluate import STAT_BY_NAME, evaluate, summarize
from agents.scenarios import SCENARIOS, SEED_BASE

CARD_STATS = (
    "acceptable_rate",
    "completion_rate",
    "seam_rms_mm",
    "seam_max_mm",
    "speed_rmse_mm_s",
    "p0_drift_max_mm",
    "episode_return",
)
#: What an action means, by the training env's ``action_mode`` (docs/envs.md).
ACTION_MEANING = {
    "torque": "wheel and slider torques",
    "computed_torque": "computed-torque actions (wheel accelerations of eq 25, slider torque)",
}


def selection_rule(meta: dict[str, Any]) -> str:
    """How the run's checkpoint was selected: its meta's validation names the ranked statistics
    (runs trained before the acceptable-weld rate ranked by completion, then return)."""
    if "acceptable_rate" in (meta.get("selected_validation") or {}):
        return "(acceptable-weld rate, completion, return)"
    return "(completion, return)"


def shipped_runs() -> list[Path]:
    """The shipped RL Zoo-config runs (imitation runs carry their own card: agents.imitate)."""
    imitated = {imitated_dir(name) for name in IMITATED}
    return sorted(p for p in PRETRAINED.glob("*/*_*") if run_files(p)[0].exists() and p not in imitated)


def learning_curve(eval_csv: Path, png: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open(eval_csv) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    steps = [r["timesteps"] for r in rows]
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.5), constrained_layout=True)
    ax[0].plot(steps, [100 * r["completion_rate"] for r in rows], marker=".", label="completion")
    if all("acceptable_rate" in r for r in rows):
        ax[0].plot(steps, [100 * r["acceptable_rate"] for r in rows], ls="--", label="acceptable welds")
        ax[0].legend(fontsize=8)
    ax[0].set(xlabel="training steps", ylabel="validation rate (%)", title=title)
    ax[1].plot(steps, [r["episode_return"] for r in rows], marker=".")
    ax[1].set(xlabel="training steps", ylabel="validation return")
    for a in ax:
        a.grid(alpha=0.3)
    fig.savefig(png, dpi=90)
    plt.close(fig)


def evaluation(run: Path, env_id: str, episodes: int) -> dict[str, dict[str, float]]:
    """Every scenario's summary, and its return's standard deviation (``episode_return_std``)."""
    out = {}
    for scenario in SCENARIOS:
        rows = evaluate(str(run), scenario, episodes, env_id)
        out[scenario] = {
            **summarize(rows),
            "episode_return_std": float(np.std([r["episode_return"] for r in rows])),
            "v_ref_mm_s": float(np.mean([r["v_ref_mm_s"] for r in rows])),
        }
    return out


def episode_gif(run: Path, env_id: str, path: Path, every: int = 20) -> None:
    """One nominal episode (the benchmark's first seed), a frame every ``every`` steps."""
    import gymnasium as gym
    import latticeweld  # noqa: F401  (registers the envs)
    from PIL import Image

    from agents.policies import load_policy

    policy = load_policy(str(run), env_id)
    env = gym.make(env_id, render_mode="rgb_array", **policy.env_kwargs)
    obs, _ = env.reset(seed=SEED_BASE)
    frames: list[np.ndarray] = []
    start, step, done = True, 0, False
    while not done:
        if step % every == 0:
            frames.append(np.asarray(env.render()))
        action, _ = policy.predict(obs[None], episode_start=np.array([start]), deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action[0])
        start, step, done = False, step + 1, terminated or truncated
    frames.append(np.asarray(env.render()))
    env.close()
    images = [Image.fromarray(f).resize((320, int(320 * f.shape[0] / f.shape[1]))) for f in frames]
    images[0].save(path, save_all=True, append_images=images[1:], duration=80, loop=0, optimize=True)


def front_matter(meta: dict[str, Any], results: dict[str, dict[str, float]]) -> str:
    """Hugging Face's model-card metadata: one model-index result per scenario."""
    import yaml

    env_id = meta["env_id"]
    entries = []
    for scenario, s in results.items():
        metrics = [
            {
                "type": "mean_reward",
                "value": f"{s['episode_return']:.2f} +/- {s['episode_return_std']:.2f}",
                "name": "mean_reward",
                "verified": False,
            },
            {
                "type": "acceptable_weld_rate",
                "value": f"{s['acceptable_rate']:.0%}",
                "name": "acceptable weld rate",
                "verified": False,
            },
        ]
        entries.append(
            {
                "task": {"type": "reinforcement-learning", "name": "reinforcement-learning"},
                "dataset": {"name": f"{env_id} ({scenario})", "type": env_id},
                "metrics": metrics,
            }
        )
    data = {
        "library_name": "stable-baselines3",
        "tags": [env_id, "deep-reinforcement-learning", "reinforcement-learning", "stable-baselines3"],
        "model-index": [{"name": meta["algo"].upper(), "results": entries}],
    }
    return "---\n" + yaml.safe_dump(data, sort_keys=False, allow_unicode=True) + "---\n"


def caveats(meta: dict[str, Any], results: dict[str, dict[str, float]]) -> list[str]:
    """What the table alone would hide: a completion without an acceptable weld, a weld speed
    far from v_ref, returns on another scale."""
    notes = []
    nominal = results.get("nominal")
    if nominal is not None:
        if nominal["completion_rate"] > 0 and nominal["acceptable_rate"] < nominal["completion_rate"]:
            notes.append(
                f"**Completion is not an acceptable weld.** Nominal: {nominal['completion_rate']:.0%} "
                f"completed, {nominal['acceptable_rate']:.0%} inside the welding tolerances "
                "(±1.5 mm, v_ref ± 10% after start-up; docs/model.md §11)."
            )
        v_ref_mm_s = nominal["v_ref_mm_s"]
        if nominal["speed_rmse_mm_s"] > 0.1 * v_ref_mm_s:
            notes.append(
                f"**It does not hold the weld speed:** nominal weld-speed RMSE "
                f"{nominal['speed_rmse_mm_s']:.1f} mm/s against v_ref = {v_ref_mm_s} mm/s (largest "
                f"error {nominal.get('speed_max_err_mm_s', float('nan')):.1f} mm/s)."
            )
    if "paper_period" in results:
        notes.append(
            "Returns are sums over control steps: `paper_period` (control_dt = 0.01 s) takes 10× "
            "the steps of the other scenarios (0.1 s), so its return is on a 10× scale."
        )
    return notes


def load_snippet(run: Path, meta: dict[str, Any]) -> str:
    """Python that loads the model with its frozen statistics, formatted as ruff formats it."""
    model, params = run_files(run)

    def literal(v: Any) -> str:
        return f'"{v}"' if isinstance(v, str) else repr(v)

    # One argument per line, with the trailing comma that keeps ruff from joining them.
    kwargs = "".join(f"    {k}={literal(v)},\n" for k, v in meta["config"].get("env_kwargs", {}).items())
    algo = meta["algo"].upper()
    where = f"agents/pretrained/{run.parent.name}/{run.name}"
    return f"""```python
from stable_baselines3 import {algo}
from stable_baselines3.common.vec_env import VecNormalize

from latticeweld.sb3 import LatticeWeldVecEnv

run = "{where}"
venv = LatticeWeldVecEnv(
    "{meta["env_id"]}",
    num_envs=1,
{kwargs})
venv = VecNormalize.load(f"{{run}}/{params.name}/vecnormalize.pkl", venv)
venv.training, venv.norm_reward = False, False  # frozen statistics, raw rewards
model = {algo}.load(f"{{run}}/{model.name}")
obs = venv.reset()
action, _ = model.predict(obs, deterministic=True)
```"""


def video_section(run: Path, reuse: bool) -> str:
    """The card's GIF of one nominal episode, recorded unless `reuse` finds one."""
    params = run_files(run)[1]
    if not (reuse and (params / "episode.gif").exists()):
        env_id = json.loads((params / "meta.json").read_text())["env_id"]
        episode_gif(run, env_id, params / "episode.gif")
    return f"![one nominal episode]({params.name}/episode.gif)\n\n"


def measured(run: Path, episodes: int, reuse: bool) -> dict[str, dict[str, float]]:
    """The run's evaluation (:func:`evaluation`), saved beside it as evaluation.json; with
    `reuse`, the saved one."""
    params = run_files(run)[1]
    saved = params / "evaluation.json"
    if reuse and saved.exists():
        return json.loads(saved.read_text())
    env_id = json.loads((params / "meta.json").read_text())["env_id"]
    results = evaluation(run, env_id, episodes)
    saved.write_text(json.dumps(results, indent=1))
    return results


def evaluation_section(results: dict[str, dict[str, float]]) -> str:
    """The card's Evaluation section: every scenario's summary, on the benchmark's seeds."""
    episodes = int(next(iter(results.values()))["episodes"])
    table = markdown.table(
        ["scenario", *(STAT_BY_NAME[k].header for k in CARD_STATS), "return std"],
        (
            [
                scenario,
                *(STAT_BY_NAME[k].fmt.format(s[k]) for k in CARD_STATS),
                f"{s['episode_return_std']:.1f}",
            ]
            for scenario, s in results.items()
        ),
    )
    return f"""## Evaluation

{episodes} seeded episodes per scenario (seeds {SEED_BASE}+, the benchmark's), deterministic actions,
the env's own metrics; the policy runs with the options it was trained with (action mode, residual)
on top of each scenario's. docs/benchmark.md compares it with the analytic controllers.

{chr(10).join(table)}
"""


def imitation_card(run: Path, episodes: int, reuse: bool = False, gif: bool = True) -> Path:
    """The card of an imitation run (agents.imitate): Hugging Face's metadata, the recipe and
    its rounds (:func:`agents.imitate.card_text`), how to load it, and its evaluation."""
    from agents.imitate import card_text

    params = run_files(run)[1]
    meta = json.loads((params / "meta.json").read_text())
    results = measured(run, episodes, reuse)
    video = video_section(run, reuse) if gif else ""
    notes = "".join(f"- {n}\n" for n in caveats(meta, results))
    where = f"agents/pretrained/{run.parent.name}/{run.name}"
    usage = f"""## Usage

The policy reads its observations through the MPC's observer, which keeps a state per env:
load it with `agents.policies.load_policy`, which builds the observer from `meta.json`, and
bind it to the env it acts on (the observer takes the robot's period, limits, delay and lag).

```python
import gymnasium as gym
import numpy as np

from agents.policies import load_policy

policy = load_policy("{where}")
venv = gym.make_vec(
    "{meta["env_id"]}", num_envs=4, vectorization_mode="vector_entry_point", **policy.env_kwargs
)
policy = policy.bind(venv)
obs, _ = venv.reset(seed=0)
action, _ = policy.predict(obs, episode_start=np.ones(4, bool), deterministic=True)
```
"""
    text = (
        front_matter(meta, results)
        + "\n"
        + card_text(meta)
        + "\n"
        + video
        + notes
        + ("\n" if notes else "")
        + usage
        + "\n"
        + evaluation_section(results)
    )
    (run / "README.md").write_text(text)
    return run / "README.md"


def card(run: Path, episodes: int, reuse: bool = False, gif: bool = True) -> Path:
    import yaml

    model, params = run_files(run)
    meta = json.loads((params / "meta.json").read_text())
    env_id = meta["env_id"]
    agent = meta.get("agent", meta["algo"])
    results = measured(run, episodes, reuse)
    curve = ""
    if (params / "eval.csv").exists():
        learning_curve(params / "eval.csv", params / "learning_curve.png", f"{agent} on {env_id}")
        curve = (
            "## Learning curve\n\nValidation on 100 seeded episodes of the training distribution every "
            f"{meta['config'].get('eval_freq', 100000):,} steps (seeds 20000+, disjoint from the evaluation's); "
            f"the checkpoint with the best {selection_rule(meta)} is this model.\n\n"
            f"![learning curve]({params.name}/learning_curve.png)\n"
        )
    video = video_section(run, reuse) if gif else ""
    extra = meta["config"].get("train_only_env_kwargs")
    train_only = (
        f"; training envs only: `{json.dumps(extra)}` (share {meta['config'].get('train_only_share', 1)})"
        if extra
        else ""
    )
    selected = meta.get("selected_timesteps")
    first = meta.get("first_95pct")
    versions = ", ".join(f"{k} {v}" for k, v in meta.get("versions", {}).items())
    summary = AGENTS[agent].summary if agent in AGENTS else agent
    if "start_rotation_range" in (extra or {}):
        summary += ", trained with the start-state curriculum (docs/envs.md)"
    mode = meta["config"].get("env_kwargs", {}).get("action_mode", "torque")
    notes = "".join(f"- {n}\n" for n in caveats(meta, results))
    hyperparameters = yaml.safe_dump(meta["config"], sort_keys=False).strip()
    text = f"""{front_matter(meta, results)}
# {agent}: {meta["algo"].upper()} on {env_id}

{summary}; it acts with {ACTION_MEANING[mode]}. Generated by `python -m agents.model_card`
from the run's `meta.json`; the numbers below are measured by it.

{video}{notes}
| | |
|---|---|
| algorithm | stable-baselines3 {meta["algo"].upper()}, `{meta["config"].get("policy", "MlpPolicy")}` |
| env | `{env_id}` with `{json.dumps(meta["config"].get("env_kwargs", {}))}` (training env){train_only} |
| command | `{meta.get("command", "python -m agents.train --agent " + agent)}` |
| seed | {meta["seed"]} |
| budget | {meta["timesteps"]:,} steps on {meta["n_envs"]} envs, {meta["wall_time_s"]:.0f} s wall time ({meta.get("machine", "")}) |
| selected checkpoint | {f"{selected:,} steps" if selected else "the final model (no selection)"} |
| first ≥ 95% validation | {f"{int(first['timesteps']):,} steps, {first['wall_s']:.0f} s" if first else "—"} |
| versions | {versions} |
| files | `{model.name}` (model), `{params.name}/vecnormalize.pkl` (and `.json`: observation statistics), `{params.name}/config.yml`, `args.yml` (RL Zoo), `meta.json`, `eval.csv`, `evaluation.json` |

## Usage

{load_snippet(run, meta)}

Play it: `python -m latticeweld.zoo enjoy --algo {meta["algo"]} --env {env_id} -f agents/pretrained --exp-id {run.name.rsplit("_", 1)[1]}`;
evaluate it: `python -m agents.evaluate --policy agents/pretrained/{run.parent.name}/{run.name}`.

## Hyperparameters

```yaml
{hyperparameters}
```

{evaluation_section(results)}
{curve}"""
    (run / "README.md").write_text(text)
    return run / "README.md"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m agents.model_card",
        description=plain_doc(__doc__),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument(
        "--episodes", type=positive_int, default=100, help="seeded episodes per scenario (default 100)"
    )
    ap.add_argument("--reuse", action="store_true", help="rewrite the cards from each run's evaluation.json")
    args = ap.parse_args(argv)
    for run in shipped_runs():
        print(f"wrote {card(run, args.episodes, args.reuse)}", flush=True)
    for name in IMITATED:
        print(f"wrote {imitation_card(imitated_dir(name), args.episodes, args.reuse)}", flush=True)


if __name__ == "__main__":
    run_command(main, "python -m agents.model_card")
