"""RL Zoo: the configs train with rl_zoo3.train, the shipped models play with rl_zoo3.enjoy
and record with record_video (tiny budgets; the scripts run as a user runs them)."""

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("rl_zoo3")

from agents import common  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str, cwd: Path = ROOT) -> str:
    proc = subprocess.run([sys.executable, "-m", *args], cwd=cwd, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    return proc.stdout


#: Agents RL Zoo can train as configured: not those that start from a policy (init_policy).
ZOO_TRAINABLE = [a for a in common.AGENTS if common.load_config(a).get("init_policy") is None]


@pytest.mark.parametrize("agent", ZOO_TRAINABLE)
def test_rl_zoo_trains_from_the_projects_configs(agent, tmp_path):
    algo, env_id = common.AGENTS[agent].algo, common.agent_env(agent)
    cfg = common.load_config(agent)
    steps = cfg.get("n_steps", 8) * cfg["n_envs"]  # one PPO rollout; SAC stays before learning_starts
    run(
        "rl_zoo3.train", "--algo", algo, "--env", env_id, "--gym-packages", "latticeweld",
        "-conf", str(ROOT / "agents/configs" / f"{agent}.yml"), "-n", str(steps), "-f", str(tmp_path),
        "--eval-freq", "-1", "--vec-env", "dummy", "--seed", "0",
    )  # fmt: skip
    model, params = common.run_files(common.run_dir(tmp_path, algo, env_id, 1))
    assert model.exists() and (params / "config.yml").exists()


def test_the_shim_trains_with_the_curriculum_and_evaluates_without(tmp_path):
    import yaml

    run(
        "agents.zoo", "train", "--algo", "ppo", "--env", common.DEFAULT_ENV, "--gym-packages", "latticeweld",
        "-conf", str(ROOT / "agents/configs/ppo.yml"), "-n", "256", "-f", str(tmp_path), "--eval-freq", "128",
        "--eval-episodes", "1", "--vec-env", "dummy", "--seed", "0",
    )  # fmt: skip
    _, params = common.run_files(common.run_dir(tmp_path, "ppo", common.DEFAULT_ENV, 1))
    args = dict(yaml.unsafe_load((params / "args.yml").read_text()))
    cfg = common.load_config("ppo")
    interface = cfg["env_kwargs"]
    assert args["env_kwargs"] == {**interface, **cfg["train_only_env_kwargs"]}
    assert args["eval_env_kwargs"] == interface
    assert (params.parent / "evaluations.npz").exists()  # RL Zoo evaluated, on the nominal start


def test_the_shim_leaves_explicit_kwargs_and_configs_without_a_curriculum_alone():
    from agents.zoo import curriculum_args

    base = ["--algo", "ppo", "-conf", str(ROOT / "agents/configs/ppo.yml"), "--env"]
    assert curriculum_args([*base, common.DEFAULT_ENV, "--env-kwargs", "noise:1.0"]) == []
    assert curriculum_args([*base, common.DEFAULT_ENV, "--eval-env-kwargs=noise:1.0"]) == []
    assert curriculum_args([*base, "LatticeWeld/CornerTurn-v0"]) == []  # v0 has none
    assert "--eval-env-kwargs" in curriculum_args([*base, common.DEFAULT_ENV])


def shipped():
    for agent, a in common.AGENTS.items():
        for env_id in a.envs:
            if common.run_files(common.pretrained_dir(agent, env_id))[0].exists():
                yield agent, env_id


@pytest.mark.parametrize("agent, env_id", list(shipped()))
def test_rl_zoo_enjoy_plays_every_shipped_model(agent, env_id):
    a = common.AGENTS[agent]
    out = run(
        "rl_zoo3.enjoy", "--algo", a.algo, "--env", env_id, "-f", "agents/pretrained",
        "--exp-id", str(a.exp_id), "--gym-packages", "latticeweld", "-n", "50", "--no-render",
        "--deterministic",
    )  # fmt: skip
    assert f"Loading agents/pretrained/{a.algo}/" in out


def test_record_video_with_the_installed_package_alone(tmp_path):
    # latticeweld.zoo is part of the package: no agents/, no PYTHONPATH.
    run(
        "latticeweld.zoo", "record_video", "--algo", "ppo", "--env", common.DEFAULT_ENV,
        "-f", "agents/pretrained", "--exp-id", "1", "-n", "10", "-o", str(tmp_path), "--deterministic",
    )  # fmt: skip
    assert list(tmp_path.glob("*.mp4"))


def test_the_tuning_recipe_finishes_two_trials_at_a_small_budget(tmp_path):
    out = run(
        "rl_zoo3.train", "--algo", "ppo", "--env", "LatticeWeld/CornerTurn-v3",
        "--gym-packages", "latticeweld", "-conf", "agents/configs/ppo_tune.yml", "-optimize",
        "--n-trials", "2", "--n-jobs", "1",
        "--sampler", "random", "--pruner", "none", "-n", "2048", "--n-evaluations", "1",
        "--eval-episodes", "1", "--no-optim-plots", "-f", str(tmp_path), "--vec-env", "dummy", "--seed", "0",
    )  # fmt: skip
    assert "Number of finished trials:  2" in out  # RL Zoo prints two spaces
    assert list((tmp_path / "ppo").glob("report_LatticeWeld-CornerTurn-v3_2-trials-*.csv"))


def test_the_shim_refuses_a_config_that_starts_from_a_policy():
    # RL Zoo cannot start PPO from dagger_mpc's network and observer: it would train from
    # scratch under the agent's name, so the shim refuses and names the way that can.
    from agents import zoo

    args = [
        "--algo",
        "ppo",
        "--env",
        "LatticeWeld/CornerTurn-v3",
        "-conf",
        str(ROOT / "agents/configs/ppo_from_dagger.yml"),
    ]
    assert zoo.init_policy_of(args) == "dagger_mpc"
    with pytest.raises(SystemExit, match="init_policy = 'dagger_mpc'.*python -m agents.train"):
        zoo.main(["train", *args])
    assert "ppo_from_dagger" not in ZOO_TRAINABLE and "residual_mpc" in ZOO_TRAINABLE
