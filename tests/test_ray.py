"""Ray (the optional `ray` extra): the distributed evaluation equals the single-process one,
the seed sweep runs as Tune trials, and RLlib's PPO trains on the native batched env and
goes through the same evaluation. Tiny budgets, one local Ray instance for the module."""

import numpy as np
import pytest

ray = pytest.importorskip("ray")

from agents import distributed  # noqa: E402
from agents.evaluate import evaluate, summarize  # noqa: E402
from agents.policies import load_policy  # noqa: E402


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    distributed.init("local", num_cpus=2)
    yield
    ray.shutdown()


def test_distributed_evaluation_equals_the_single_process_run_metric_for_metric():
    work = [("tuned", "nominal"), ("ppo", "sensor_noise"), ("residual_ppo", "model_mismatch")]
    got = distributed.evaluate_many(work, 6, "LatticeWeld/CornerTurn-v2", block=4, evaluate=evaluate)
    for (policy, scenario), rows in zip(work, got, strict=True):
        ref = evaluate(policy, scenario, 6, "LatticeWeld/CornerTurn-v2")
        assert rows == ref, (policy, scenario)
        assert summarize(rows) == summarize(ref)


def test_the_benchmark_takes_the_ray_option(tmp_path):
    from agents import benchmark

    a = benchmark.run(4, tmp_path / "a", "LatticeWeld/CornerTurn-v2", ["tuned"], ["nominal"], False)
    b = benchmark.run(
        4, tmp_path / "b", "LatticeWeld/CornerTurn-v2", ["tuned"], ["nominal"], False, "local", 3
    )
    assert (a / "episodes.csv").read_text() == (b / "episodes.csv").read_text()


def test_the_seed_sweep_runs_as_tune_trials_and_reports(tmp_path, monkeypatch):
    import io
    import sys

    from agents.sweep import sweep

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    md = sweep("ppo", [0, 1], tmp_path, timesteps=2048)
    text = md.read_text()
    assert "| 0 |" in text and "| 1 |" in text and "2 training seeds" in text
    # On a terminal, a bar with an ETA ("elapsed<remaining") counts the trials.
    assert "sweep: 100%" in terminal.getvalue() and "2/2" in terminal.getvalue()


def test_rllib_ppo_trains_on_the_native_batched_env_and_is_evaluated_like_the_others(tmp_path):
    from agents.rllib_ppo import RLlibPolicy, build, observation_stats

    algo = build(seed=0, num_envs=4)
    try:
        result = algo.train()
        assert result["num_env_steps_sampled_lifetime"] >= 1024
        stats = observation_stats(algo)
        assert stats is not None and stats[0].shape == (13,) and (stats[1] > 0).all()
        rows = evaluate(RLlibPolicy(algo.get_module(), stats), "nominal", 2, "LatticeWeld/CornerTurn-v2")
        assert len(rows) == 2 and all(r["steps"] > 0 for r in rows)
        # A saved checkpoint goes through the benchmark by its path, with its statistics.
        ckpt = tmp_path / "best"
        algo.save_to_path(str(ckpt))
        np.savez(ckpt / "obs_stats.npz", mean=stats[0], var=stats[1])
        loaded = load_policy(str(ckpt))
        assert isinstance(loaded, RLlibPolicy)
        assert evaluate(loaded, "nominal", 2, "LatticeWeld/CornerTurn-v2") == rows
    finally:
        algo.stop()
