"""The multi-seed study as parallel Ray Tune trials: one trial per training seed (a grid),
scheduled on the local Ray instance or a cluster, each running agents.train with one CPU;
then the study's report (learning curves and the per-seed table).

    .venv/bin/python -m agents.sweep --agent ppo --seeds 0 1 2 3 4 [--ray ADDRESS] [--timesteps N]

Why Ray Tune rather than RL Zoo's Optuna: a seed study is a grid, not a search, so Optuna's
sampler and pruner add nothing, and its distributed mode needs a shared database; Tune runs
the grid as Ray tasks on the same cluster as the distributed benchmark (agents.distributed)
and takes hyperparameter axes the same way (``param_space``). On a cluster the run
directories are written on the nodes that ran them: give ``--out`` a shared filesystem.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from agents import common, distributed
from agents.cli_args import non_negative_int, positive_int, run_command
from agents.common import AGENTS, DEFAULT_ENV, agent_env, plain_doc, progress
from agents.study import report, run_dir


def sweep(
    agent: str,
    seeds: list[int],
    out: Path,
    env_id: str = DEFAULT_ENV,
    timesteps: int | None = None,
    address: str | None = None,
) -> Path:
    from ray import tune

    out = out.resolve()
    distributed.init(address)

    def trial(config: dict) -> None:
        from agents.train import train

        seed = int(config["seed"])
        d = train(agent, env_id, seed, timesteps, run_dir(out, agent, env_id, seed), progress_bar=False)
        meta = json.loads((common.run_files(d)[1] / "meta.json").read_text())
        best = meta["selected_validation"] or {}
        tune.report(
            {
                "selected_acceptable": best.get("acceptable_rate", 0.0),
                "selected_completion": best.get("completion_rate", 0.0),
                "selected_timesteps": meta["selected_timesteps"],
                "wall_time_s": meta["wall_time_s"],
            }
        )

    class Progress(tune.Callback):
        """A bar with an ETA on the driver, one tick per trial that ends (Tune's own
        status tables have none)."""

        def __init__(self) -> None:
            self.bar = progress(total=len(seeds), desc="sweep", unit="trial")

        def on_trial_complete(self, iteration, trials, trial, **info) -> None:
            self.bar.update()

        def on_trial_error(self, iteration, trials, trial, **info) -> None:
            self.bar.update()

        def on_experiment_end(self, trials, **info) -> None:
            self.bar.close()

    t0 = time.perf_counter()
    tuner = tune.Tuner(
        tune.with_resources(trial, {"cpu": 1}),
        param_space={"seed": tune.grid_search(list(seeds))},
        run_config=tune.RunConfig(
            storage_path=str(out / "tune"), name=f"{agent}-seeds", verbose=0, callbacks=[Progress()]
        ),
    )
    results = tuner.fit()
    errors = [results[i].error for i in range(len(results)) if results[i].error]
    if errors:
        raise RuntimeError(f"{len(errors)} trials failed: {errors[0]}")
    print(f"{len(seeds)} trials in {time.perf_counter() - t0:.0f} s")
    return report(agent, env_id, list(seeds), out, parallel=len(seeds))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        prog="python -m agents.sweep",
        description=plain_doc(__doc__),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    ap.add_argument("--agent", choices=sorted(AGENTS), required=True, help="agent to train")
    ap.add_argument("--env", default=None, help=f"env id (default: the agent's own, {DEFAULT_ENV} for most)")
    ap.add_argument(
        "--seeds",
        type=non_negative_int,
        nargs="+",
        default=[0, 1, 2, 3, 4],
        help="training seeds (default 0-4)",
    )
    ap.add_argument("--timesteps", type=positive_int, default=None, help="override the config's n_timesteps")
    ap.add_argument(
        "--out", type=Path, default=Path("out/sweep"), help="output directory (default out/sweep)"
    )
    ap.add_argument(
        "--ray", default=None, metavar="ADDRESS", help="a Ray cluster's address (default: local Ray)"
    )
    args = ap.parse_args(argv)
    env_id = args.env or agent_env(args.agent)
    print(f"wrote {sweep(args.agent, args.seeds, args.out, env_id, args.timesteps, args.ray)}")


if __name__ == "__main__":
    run_command(main, "python -m agents.sweep")
