"""agents/: configs, a short training run, learned-policy evaluation, the benchmark report."""

import json

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from agents import benchmark, common, evaluate, policies, scenarios, train  # noqa: E402


@pytest.mark.parametrize("agent", common.AGENTS)
def test_configs_load_and_name_their_budget(agent):
    cfg = common.load_config(agent)
    assert cfg["n_timesteps"] > 0 and cfg["n_envs"] >= 1 and "env_kwargs" in cfg
    assert "hyperparams" not in cfg  # RL Zoo's flat format


@pytest.mark.parametrize("agent", ["residual_mpc", "residual_tuned", "ppo_dr_v3", "sac_residual_mpc"])
def test_the_v3_recipes_configs_draw_the_one_training_distribution(agent):
    # RL Zoo reads the YAML as it is, so each config spells the distribution out; it must be
    # agents.scenarios.V3_TRAINING_DISTRIBUTION, the one the recipes are compared on.
    env_kwargs = common.load_config(agent)["env_kwargs"]
    interface = {"action_mode", "residual", "residual_scale"}
    drawn = {k: tuple(v) if isinstance(v, list) else v for k, v in env_kwargs.items() if k not in interface}
    assert drawn == scenarios.V3_TRAINING_DISTRIBUTION


@pytest.mark.parametrize("path", sorted((common.CONFIGS / "experiments").glob("*.yml")), ids=lambda p: p.stem)
def test_every_experiment_config_builds_its_training_and_validation_envs(path):
    # The configs docs/benchmark.md's experiments name: each env section's options, and each
    # of its env sets', are valid options of that env (a typo or a refused value fails here).
    import yaml
    from latticeweld.sb3 import LatticeWeldVecEnv

    sections = [k for k in yaml.safe_load(path.read_text()) if k != "latticeweld"]
    assert sections
    for env_id in sections:
        cfg = common.config_section(path, env_id)
        venv = train.training_envs(env_id, cfg["n_envs"], cfg["env_kwargs"], cfg.get("train_env_sets"))
        assert venv.reset().shape == (cfg["n_envs"], venv.observation_space.shape[0])
        for env_set in cfg.get("validation_env_sets") or []:
            options = {**cfg["env_kwargs"], **env_set["env_kwargs"]}
            LatticeWeldVecEnv(env_id, num_envs=1, **options).reset()


def test_an_evaluations_step_limit_is_the_registered_time_in_the_scenarios_steps():
    # CornerTurn-v3: 1200 steps of 0.1 s. At 10 ms, 12000 control steps; acting every 0.1 s
    # there (action_period), 1200 steps again; LatticeCell-v0's 900 s likewise.
    assert evaluate.episode_limit("LatticeWeld/CornerTurn-v3", {}) == 1200
    assert evaluate.episode_limit("LatticeWeld/CornerTurn-v3", {"control_dt": 0.01}) == 12000
    assert (
        evaluate.episode_limit("LatticeWeld/CornerTurn-v3", {"control_dt": 0.01, "action_period": 0.1})
        == 1200
    )
    assert evaluate.episode_limit("LatticeWeld/CornerTurn-v3", {"action_period": 0.2}) == 600
    assert evaluate.episode_limit("LatticeWeld/LatticeCell-v0", {"control_dt": 0.02}) == 45000


def test_unknown_agent_is_a_clear_error():
    with pytest.raises(ValueError, match="agent"):
        common.load_config("dqn")


def test_every_shipped_model_sits_in_its_own_agents_slot():
    # CornerTurn-v3's ppo slots are the imitated policies' and the v3 agents': "ppo" there
    # would be dagger_mpc's model. Each slot has one owner, and each shipped run says it is its.
    slots = common.shipped_slots()
    for run in common.PRETRAINED.glob("*/*"):
        meta = json.loads(next(run.glob("*/meta.json")).read_text())
        assert slots.get(run) == meta["agent"], run
    assert "ppo" not in benchmark.available_policies("LatticeWeld/CornerTurn-v3")
    for env_id in ("LatticeWeld/CornerTurn-v3", common.DEFAULT_ENV):  # v3's own run on v2 too
        assert {"residual_mpc", "dagger_mpc"} <= set(benchmark.available_policies(env_id))
    with pytest.raises(ValueError, match=r"env_id = 'LatticeWeld/CornerTurn-v3' for agent 'ppo'"):
        policies.load_policy("ppo", "LatticeWeld/CornerTurn-v3")
    with pytest.raises(ValueError, match="env_id"):  # before any training
        train.train("ppo", timesteps=64, env_id="LatticeWeld/CornerTurn-v3", export=True)
    with pytest.raises(ValueError, match="for exporting 'residual_mpc'"):  # v3's slot, a v2 model
        train.train("residual_mpc", timesteps=64, env_id=common.DEFAULT_ENV, export=True)


def test_short_training_run_writes_rl_zoos_layout_and_evaluates(tmp_path):
    out = train.train(
        "ppo", timesteps=2048, out=tmp_path / "ppo" / "LatticeWeld-CornerTurn-v2_1", progress_bar=False
    )
    model, params = common.run_files(out)
    assert model == out / "LatticeWeld-CornerTurn-v2.zip" and model.exists()
    assert (out / "best_model.zip").exists() and (out / "last_model.zip").exists()
    for name in ("vecnormalize.pkl", "vecnormalize.json", "meta.json", "eval.csv", "config.yml", "args.yml"):
        assert (params / name).exists(), name
    meta = json.loads((params / "meta.json").read_text())
    assert meta["timesteps"] >= 2048 and 0 < meta["env_share_of_wall_time"] < 1
    assert meta["selected_timesteps"] == meta["timesteps"]  # one evaluation, at the end
    assert list((out / "tb").rglob("events*"))
    rows = evaluate.evaluate(str(out), "nominal", episodes=3)
    assert len(rows) == 3 and all(np.isfinite(r["episode_return"]) for r in rows)


def test_env_kwargs_split_into_interface_and_training_distribution():
    interface, distribution = common.split_env_kwargs(common.load_config("residual_ppo")["env_kwargs"])
    assert interface == {"action_mode": "computed_torque", "residual": "paper", "residual_scale": 0.1}
    assert distribution == {"mismatch": 0.2, "wheel_friction": 0.001, "slider_friction": 2.0}
    # A training setting is in neither: validation and evaluation keep the default sampling.
    assert common.split_env_kwargs({"sampling": "control_step", "noise": 1.0}) == ({}, {"noise": 1.0})


def test_analytic_evaluation_uses_the_shared_seeds():
    a = evaluate.evaluate("tuned", "nominal", episodes=4)
    b = evaluate.evaluate("tuned", "nominal", episodes=4)
    assert [r["seed"] for r in a] == [scenarios.SEED_BASE + i for i in range(4)]
    assert a == b
    s = evaluate.summarize(a)
    assert s["completion_rate"] == 1.0 and s["seam_rms_mm"] < 0.5


def test_benchmark_writes_the_report(tmp_path):
    out = benchmark.run(
        2,
        tmp_path / "bench",
        common.DEFAULT_ENV,
        ["paper", "tuned", "mpc"],
        ["nominal", "sensor_noise"],
        False,
    )
    text = (out / "summary.md").read_text()
    assert "| tuned |" in text and "## sensor_noise" in text
    # The acceptable-weld rate leads; the MPC's solver table and the trade-off are reported.
    assert "| policy | acceptable weld | completion |" in text and "| mpc | 100% | 100% |" in text
    assert "| mpc | nominal |" in text and "## The trade-off" in text and "| mpc:w_speed=15 |" in text
    for name in ("summary.csv", "episodes.csv", "timeseries.png", "boxplots.png", "tradeoff.png"):
        assert (out / name).stat().st_size > 0


def test_summary_statistics_reduce_real_metrics():
    import latticeweld as lw

    assert {st.metric for st in evaluate.SUMMARY} <= set(lw.spec.METRIC_NAMES)
    assert set(evaluate.CURVE_STATS) <= set(evaluate.STAT_BY_NAME)
    rows = [{m: float(i) for m in lw.spec.METRIC_NAMES} for i in range(20)]
    s = evaluate.summarize(rows)
    assert s["seam_rms_mm"] == 9.5 and s["p0_drift_max_mm"] == 19.0
    assert s["seam_rms_cvar10_mm"] == 18.5  # the worst two of twenty


def test_model_card_reports_the_models_evaluation(tmp_path):
    import shutil

    from agents import model_card

    src = common.pretrained_dir("residual_ppo")
    run = tmp_path / "ppo" / src.name
    shutil.copytree(src, run)
    text = model_card.card(run, episodes=2).read_text()
    assert "| model_mismatch | 0% | 100% |" in text and "learning_curve.png" in text
    assert text.startswith("---\nlibrary_name: stable-baselines3\n") and "mean_reward" in text
    assert "episode.gif" in text and "VecNormalize.load(" in text and "10× scale" in text
    assert "computed-torque actions" in text and "Completion is not an acceptable weld" in text
    snippet = text.split("```python\n")[1].split("```")[0]
    exec(compile(snippet, "card's load snippet", "exec"), {})
    # The repository's lint formats the code blocks of markdown files too.
    import subprocess
    import sys

    check = [sys.executable, "-m", "ruff", "format", "--check", "--stdin-filename", "snippet.py", "-"]
    assert subprocess.run(check, input=snippet, text=True, capture_output=True).returncode == 0, snippet
    assert (run / "LatticeWeld-CornerTurn-v2" / "learning_curve.png").stat().st_size > 0


def test_a_finished_imitation_run_ships_as_the_agent_named(tmp_path, monkeypatch):
    import shutil

    from agents import imitate

    run = tmp_path / "run"
    shutil.copytree(common.imitated_dir("dagger_rolling"), run)
    monkeypatch.setattr(imitate, "imitated_dir", lambda name: tmp_path / "pretrained" / name)
    imitate.main(["--export", "dagger_rolling", "--export-run", str(run)])
    shipped = tmp_path / "pretrained" / "dagger_rolling"
    assert (shipped / "LatticeWeld-CornerTurn-v3.zip").read_bytes() == (
        run / "LatticeWeld-CornerTurn-v3.zip"
    ).read_bytes()
    # The shipped copy is named the agent it ships as, in its meta and its card's title.
    meta = json.loads((common.run_files(shipped)[1] / "meta.json").read_text())
    assert meta["agent"] == "dagger_rolling"
    assert (shipped / "README.md").read_text().startswith(f"# dagger_rolling (seed {meta['seed']})")
    imitate.main(["--export-run", str(run)])  # --export alone, or absent: dagger_mpc
    assert (tmp_path / "pretrained" / "dagger_mpc" / "LatticeWeld-CornerTurn-v3.zip").exists()
    meta = json.loads((common.run_files(tmp_path / "pretrained" / "dagger_mpc")[1] / "meta.json").read_text())
    assert meta["agent"] == "dagger_mpc"
    with pytest.raises(ValueError, match=r"invalid export = 'nope': valid values are \['dagger_mpc'"):
        imitate._export(run, "nope")
    with pytest.raises(SystemExit):
        imitate.main(["--export", "nope", "--export-run", str(run)])


def test_an_imitation_runs_card_has_the_metadata_its_rounds_and_a_working_load_snippet(tmp_path):
    import shutil
    import subprocess
    import sys

    from agents import model_card

    src = common.imitated_dir("dagger_mpc")
    run = tmp_path / "ppo" / src.name
    shutil.copytree(src, run)
    text = model_card.imitation_card(run, episodes=2, gif=False).read_text()
    assert text.startswith("---\nlibrary_name: stable-baselines3\n") and "acceptable_weld_rate" in text
    meta = json.loads((common.run_files(run)[1] / "meta.json").read_text())
    assert f"| {meta['selected_round']} (selected) |" in text  # the rounds, from meta.json
    results = json.loads((common.run_files(run)[1] / "evaluation.json").read_text())
    assert f"| nominal | {results['nominal']['acceptable_rate']:.0%} |" in text  # measured here
    snippet = text.split("```python\n")[1].split("```")[0]
    exec(compile(snippet, "card's load snippet", "exec"), {})
    check = [sys.executable, "-m", "ruff", "format", "--check", "--stdin-filename", "snippet.py", "-"]
    assert subprocess.run(check, input=snippet, text=True, capture_output=True).returncode == 0, snippet


def test_cell_benchmark_writes_the_report_the_top_view_and_the_gif(tmp_path):
    from agents import cell_benchmark

    out = cell_benchmark.run(2, tmp_path / "cell", ("tuned", "hybrid_mpc"), ("nominal",))
    text = (out / "summary.md").read_text()
    # Columns: acceptable weld, completion. Tuned completes its cells with 4 mm corners; the
    # MPC corner skill lays them inside the tolerance.
    assert "| tuned | 0% | 100% |" in text and "| hybrid_mpc | 100% | 100% |" in text
    assert "| corner 4 | 2 |" in (out / "sections.md").read_text()
    for name in ("summary.csv", "episodes.csv", "topview.png", "cell.gif"):
        assert (out / name).stat().st_size > 0


def test_a_slower_cells_time_limit_is_stretched_so_that_it_can_be_welded():
    from agents import cell_benchmark
    from agents.evaluate import evaluate

    slow = cell_benchmark.CELL_SCENARIOS["v_ref_5mm_s"]
    assert slow == {"v_ref": 0.005, "max_episode_steps": 13500}  # 900 s x 7.5 / 5
    assert cell_benchmark.CELL_SCENARIOS["v_ref_10mm_s"]["max_episode_steps"] == 9000
    # The second benchmark cell at 5 mm/s takes more than the 900 s the default speed needs.
    options = {**slow, **cell_benchmark.CELLS}
    (stretched,) = evaluate("hybrid_mpc", options, 1, cell_benchmark.ENV_ID, seed_base=10_001)
    assert stretched["termination_reason"] == "success" and stretched["duration_s"] > 900
    (default,) = evaluate(
        "hybrid_mpc", {**options, "max_episode_steps": 9000}, 1, cell_benchmark.ENV_ID, seed_base=10_001
    )
    assert default["termination_reason"] == "time_limit"


def test_cell_benchmark_keeps_the_pairs_it_measured_when_a_run_stops(tmp_path, monkeypatch):
    from agents import cell_benchmark

    real = evaluate.evaluate

    def stop_at_the_second_pair(policy, *args, **kwargs):
        if policy != "tuned":
            raise KeyboardInterrupt
        return real(policy, *args, **kwargs)

    monkeypatch.setattr(evaluate, "evaluate", stop_at_the_second_pair)
    with pytest.raises(KeyboardInterrupt):
        cell_benchmark.run(2, tmp_path / "cell", ("tuned", "paper"), ("nominal",))
    summary = (tmp_path / "cell" / "summary.csv").read_text().splitlines()
    episodes = (tmp_path / "cell" / "episodes.csv").read_text().splitlines()
    assert len(summary) == 2 and summary[1].startswith("nominal,tuned,")
    assert len(episodes) == 3 and all(row.startswith("nominal,tuned,") for row in episodes[1:])


def test_pairs_evaluated_in_worker_processes_give_the_same_rows_in_the_same_order():
    # Two processes, each pair in one: the rows equal the in-process run's, the MPC's solve
    # times come back with its pair, and the order is the work's.
    work = [("tuned", "nominal"), ("mpc", "sensor_noise"), ("paper", "friction")]
    here = list(evaluate.evaluate_pairs(work, 2, "LatticeWeld/CornerTurn-v2"))
    there = list(evaluate.evaluate_pairs(work, 2, "LatticeWeld/CornerTurn-v2", jobs=2))
    assert [rows for rows, _ in there] == [rows for rows, _ in here]
    assert [bool(times) for _, times in there] == [False, True, False]
    with pytest.raises(ValueError, match="jobs = 0"):
        next(evaluate.evaluate_pairs(work, 2, "LatticeWeld/CornerTurn-v2", jobs=0))


def test_the_study_ships_the_seed_that_validated_best(tmp_path):
    import json

    from agents import common
    from agents.study import best_seed, run_dir

    env_id = "LatticeWeld/CornerTurn-v2"
    validations = {
        0: {"acceptable_rate": 0.5, "completion_rate": 1.0, "episode_return": 600.0},
        1: {"acceptable_rate": 0.5, "completion_rate": 1.0, "episode_return": 650.0},
        2: {"acceptable_rate": 0.5, "completion_rate": 0.9, "episode_return": 900.0},
        3: None,
        4: {"acceptable_rate": 0.6, "completion_rate": 0.6, "episode_return": 100.0},
        5: {"completion_rate": 1.0, "episode_return": 2000.0},  # validated before the metric
    }
    for seed, v in validations.items():
        params = common.run_files(run_dir(tmp_path, "ppo", env_id, seed))[1]
        params.mkdir(parents=True)
        (params / "meta.json").write_text(json.dumps({"selected_validation": v}))
    # Acceptable welds first, then completion, then return; no validation never wins.
    assert best_seed("ppo", env_id, [0, 1, 2, 3, 5], tmp_path) == 1
    assert best_seed("ppo", env_id, list(validations), tmp_path) == 4


def _copy_of_the_shipped_ppo(tmp_path):
    import shutil

    src = common.pretrained_dir("ppo", common.DEFAULT_ENV)
    dst = tmp_path / src.name
    shutil.copytree(src, dst)
    return src, dst


def test_a_run_without_the_json_statistics_loads_the_pickled_ones(tmp_path):
    src, dst = _copy_of_the_shipped_ppo(tmp_path)
    params = common.run_files(dst)[1]
    (params / "vecnormalize.json").unlink()
    shipped, copy = policies.load_policy("ppo"), policies.load_policy(str(dst))
    np.testing.assert_allclose(copy.obs_mean, shipped.obs_mean)
    obs = np.random.default_rng(0).normal(size=(4, len(shipped.obs_mean))).astype(np.float32)
    np.testing.assert_array_equal(
        copy.predict(obs, deterministic=True)[0], shipped.predict(obs, deterministic=True)[0]
    )
    (params / "vecnormalize.pkl").unlink()
    with pytest.raises(ValueError, match="vecnormalize"):
        policies.load_policy(str(dst))


def test_damaged_runs_are_refused_naming_the_file(tmp_path):
    src, dst = _copy_of_the_shipped_ppo(tmp_path)
    model, params = common.run_files(dst)
    (params / "meta.json").write_text("{not json")
    with pytest.raises(ValueError, match="meta.json"):
        policies.load_policy(str(dst))
    (params / "meta.json").write_text((common.run_files(src)[1] / "meta.json").read_text())
    model.write_bytes(model.read_bytes()[:1000])
    with pytest.raises(ValueError, match=f"invalid model file {model}"):
        policies.load_policy(str(dst))
    with pytest.raises(FileNotFoundError, match="valid policies are"):
        policies.load_policy("/nope")


def test_imitation_decays_each_rounds_starting_rate_and_records_it(tmp_path, monkeypatch):
    from agents import imitate

    starts = []
    real_fit = imitate._fit

    def recording_fit(policy, x, y, epochs, rng, lr_end, lr_start, *rest):
        starts.append(lr_start)
        return real_fit(policy, x, y, epochs, rng, lr_end, lr_start, *rest)

    monkeypatch.setattr(imitate, "_fit", recording_fit)
    run = imitate.imitate(
        seed=0, rounds=3, num_envs=2, steps=5, epochs=1, val_episodes=1, out=tmp_path / "r_1", lr_decay=0.05
    )
    assert starts == pytest.approx([imitate.LR_START, imitate.LR_START * 0.05, imitate.LR_END])  # floored
    meta = json.loads((common.run_files(run)[1] / "meta.json").read_text())
    assert meta["config"]["lr_decay"] == 0.05 and "--rounds 3 --lr-decay 0.05" in meta["command"]
    with pytest.raises(ValueError, match=r"lr_decay = 0.0: valid values are in \(0, 1\]"):
        imitate.imitate(lr_decay=0.0)
    with pytest.raises(SystemExit):
        imitate.main(["--lr-decay", "1.5"])


def _delayed_imitation_venv():
    """Two CornerTurn-v3 envs in the imitation interface, on a robot with a one-period delay."""
    import latticeweld as lw
    from gymnasium.vector import AutoresetMode

    from agents import imitate

    return lw.CornerTurnVectorEnv(
        num_envs=2,
        task="corner_turn_v3",
        autoreset_mode=AutoresetMode.SAME_STEP,
        measurement_delay=1,
        **imitate.INTERFACE,
    )


class _Recording:
    """An env that records every action it is stepped with."""

    def __init__(self, env):
        self.env, self.applied = env, []
        self.num_envs = env.num_envs

    def reset(self, **kw):
        return self.env.reset(**kw)

    def step(self, action):
        self.applied.append(np.array(action))
        return self.env.step(action)


def _replayed_labels(actions, told: bool) -> np.ndarray:
    """Seed 5's episodes replayed with `actions` applied: a fresh measured MPC labels each
    state, told the applied actions or not."""
    import latticeweld as lw

    env, mpc = _delayed_imitation_venv(), lw.MpcPolicy(_delayed_imitation_venv())
    obs, _ = env.reset(seed=5)
    start = np.ones(2, bool)
    out = []
    for action in actions:
        out.append(mpc.predict(obs, episode_start=start)[0])
        if told:
            mpc.record_applied(action)
        obs, _, te, tr, _ = env.step(action)
        start = te | tr
    return np.concatenate(out)


def test_the_measured_expert_labels_the_learners_states_told_its_actions(tmp_path):
    import latticeweld as lw

    from agents import imitate
    from agents.policies import History

    def learner(x):  # a learner that brakes the right wheel: states the expert never visits
        return np.tile(np.float32([-0.3, 0.2, 0.0]), (len(x), 1))

    env = _delayed_imitation_venv()
    expert = lw.MpcPolicy(env)
    rng = np.random.default_rng(0)
    _, labels = imitate._rollout(env, expert, learner, History(0, True), None, 0.0, 30, rng, 5)

    # The same episodes replayed, the learner acting (its action ignores the observation).
    actions = [learner(np.zeros((2, 1)))] * 30
    np.testing.assert_array_equal(labels, _replayed_labels(actions, told=True))
    assert not np.array_equal(labels, _replayed_labels(actions, told=False))

    run = imitate.imitate(
        seed=0,
        rounds=1,
        num_envs=2,
        steps=5,
        epochs=1,
        val_episodes=1,
        out=tmp_path / "r_1",
        expert="mpc",
        wheel_speed_filter=0.25,
        estimated_pose=True,
        action_noise=0.004,
        band_relative=True,
        asinh_scale=2.0,
        asinh_mix=0.5,
        vertex_steps=True,
    )
    meta = json.loads((common.run_files(run)[1] / "meta.json").read_text())
    assert meta["config"]["expert"] == "mpc" and meta["config"]["estimated_pose"] is True
    assert meta["config"]["action_noise"] == 0.004
    expected = (
        " --wheel-speed-filter 0.25 --estimated-pose --vertex-steps --expert mpc --action-noise 0.004"
        " --band-relative --asinh-scale 2 --asinh-mix 0.5"
    )
    assert meta["command"].endswith(expected)
    card = (run / "README.md").read_text()
    assert "DAgger from `mpc` (the MPC on the robot's observations" in card and "EKF pose" in card
    assert "control steps at v_ref its estimated tip is short of the corner's vertex" in card
    assert "N(0, 0.004²) noise per component" in card and "1/v_ref² of its episode" in card
    assert "asinh(a / s), s = 2 × each channel's median |expert action| (0.5 of the loss" in card
    assert meta["config"]["band_relative"] is True and meta["config"]["asinh_scale"] == 2.0
    # The loaded policy reads its observations as it was trained to.
    loaded = policies.load_policy(str(run))
    assert loaded.observer is not None and loaded.observer.estimated_pose and loaded.observer.gain == 0.25
    inputs = lw.spec.task_of(imitate.ENV_ID)[0].obs_dim + 1
    assert loaded.observer.vertex_steps and loaded.model.observation_space.shape == (inputs,)
    with pytest.raises(ValueError, match="estimated_pose = True: .* needs wheel_speed_filter"):
        imitate.imitate(estimated_pose=True)
    with pytest.raises(ValueError, match="vertex_steps = True: .* needs wheel_speed_filter"):
        imitate.imitate(vertex_steps=True)
    # A fine-tuning from it reads through the same predictor, the feature included.
    init = train.load_init_policy(str(run), imitate.ENV_ID)
    assert train.training_observer({}, init) == policies.ObserverSettings(0.25, True, True)
    with pytest.raises(ValueError, match="vertex_steps = False: the init_policy reads through True"):
        train.training_observer({"vertex_steps": False}, init)
    observed = train.training_envs(
        imitate.ENV_ID, 2, {"action_mode": "computed_torque"}, None, init.observer.settings
    )
    assert observed.observation_space == loaded.model.observation_space
    assert observed.observation_space.contains(observed.reset()[0])
    with pytest.raises(ValueError, match=r"expert must be one of \['mpc_oracle', 'mpc'\], .* got 'lqr'"):
        imitate.imitate(expert="lqr")
    assert imitate.expert_of("mpc_oracle:w_speed=15") == (True, {"w_speed": 15.0})
    assert imitate.expert_of("mpc") == (False, {})
    with pytest.raises(ValueError, match="w_speed"):  # the MPC's own check of its settings
        imitate.imitate(expert="mpc:w_speed=-1", rounds=1, num_envs=2, steps=5, epochs=1, val_episodes=1)


def test_residual_composition_and_its_target_invert_each_other_inside_the_action_box():
    base = np.float32([[0.2, -0.9, 0.0], [0.95, 0.0, -0.5]])
    expert = np.float32([[0.3, -0.7, 0.1], [-0.2, 0.4, 1.0]])
    target = policies.residual_target(base, expert, 0.5)
    np.testing.assert_allclose(target, [[0.2, 0.4, 0.2], [-1.0, 0.8, 1.0]], atol=1e-6)  # -2.3 clipped
    applied = policies.compose_residual(base, target, 0.5)
    # Exact where the gap fits the scale; the clipped row's first channel gets as near as it can.
    np.testing.assert_allclose(applied, [[0.3, -0.7, 0.1], [0.45, 0.4, 0.0]], atol=1e-6)
    # The learned action is clipped to [-1, 1] first, then the sum to the action box.
    np.testing.assert_allclose(
        policies.compose_residual(base, np.float32([[5, 5, 5]] * 2), 0.5),
        [[0.7, -0.4, 0.5], [1.0, 0.5, 0.0]],
        atol=1e-6,
    )
    for residual, scale, match in (
        ("mpc", 1.0, "invalid residual = 'mpc'"),
        ("tuned", 0.0, r"residual_scale = 0.0: valid range is \(0, 2\]"),
        ("tuned", 2.5, "residual_scale = 2.5"),
        ("tuned", True, "residual_scale = True"),
    ):
        with pytest.raises(ValueError, match=match):
            policies.check_residual(residual, scale)


def test_the_policys_tuned_base_acts_as_the_envs_residual_prior_on_the_training_distribution():
    """A residual run's base runs in the policy: on the same seeded episodes, drawn per
    episode as in training, it applies what the env's own ``residual="tuned"`` prior applies."""
    import latticeweld as lw
    from gymnasium.vector import AutoresetMode

    from agents import imitate

    options, sets = imitate.DISTRIBUTIONS["as_built_disturbed_handover"]
    kwargs = {
        "num_envs": 4,
        "num_threads": 1,
        "task": "corner_turn_v3",
        "autoreset_mode": AutoresetMode.SAME_STEP,
        **imitate.INTERFACE,
        **options,
        **sets[1][1],
    }
    with_prior = lw.CornerTurnVectorEnv(residual="tuned", **kwargs)
    plain = lw.CornerTurnVectorEnv(**kwargs)
    base = lw.AnalyticPolicy("tuned", plain)
    a, _ = with_prior.reset(seed=7)
    b, _ = plain.reset(seed=7)
    start = np.ones(4, bool)
    ends = 0
    for _ in range(700):
        a, *_ = with_prior.step(np.zeros((4, 3), np.float32))
        b, _, te, tr, _ = plain.step(base.predict(b, episode_start=start)[0])
        np.testing.assert_array_equal(a, b)
        start = te | tr
        ends += int(start.sum())
    assert ends > 0  # the episodes ended and restarted on new draws


def test_a_residual_learner_applies_its_base_plus_its_scaled_action_labelled_with_the_gap(tmp_path):
    import latticeweld as lw

    from agents import imitate
    from agents.policies import History

    own = np.float32([0.02, -0.01, 0.3])
    env = _delayed_imitation_venv()
    recording = _Recording(env)
    rng = np.random.default_rng(0)
    inputs, labels = imitate._rollout(
        recording,
        lw.MpcPolicy(env),
        lambda x: np.tile(own, (len(x), 1)),
        History(0, True),
        None,
        0.0,
        30,
        rng,
        5,
        base=lw.AnalyticPolicy("tuned", env),
        residual_scale=0.5,
    )
    applied = np.stack(recording.applied)
    # The same episodes replayed with those actions: a fresh tuned controller's action at each
    # state, and a fresh measured MPC's (told the applied actions).
    replay, tuned = _delayed_imitation_venv(), lw.AnalyticPolicy("tuned", _delayed_imitation_venv())
    obs, _ = replay.reset(seed=5)
    start = np.ones(2, bool)
    bases = []
    for action in applied:
        bases.append(tuned.predict(obs, episode_start=start)[0])
        obs, _, te, tr, _ = replay.step(action)
        start = te | tr
    base = np.stack(bases)
    np.testing.assert_array_equal(
        applied, policies.compose_residual(base, np.broadcast_to(own, base.shape), 0.5)
    )
    experts = _replayed_labels(applied, told=True)
    np.testing.assert_array_equal(labels, policies.residual_target(base.reshape(-1, 3), experts, 0.5))
    assert np.abs(labels).max() > 0.0
    np.testing.assert_array_equal(inputs[:, -3:], base.reshape(-1, 3))  # the base's action, read last

    run = imitate.imitate(
        seed=0,
        rounds=1,
        num_envs=2,
        steps=5,
        epochs=1,
        val_episodes=1,
        out=tmp_path / "r_1",
        residual="tuned",
        residual_scale=0.5,
    )
    meta = json.loads((common.run_files(run)[1] / "meta.json").read_text())
    assert meta["agent"] == "dagger_residual_tuned"
    assert (meta["config"]["residual"], meta["config"]["residual_scale"]) == ("tuned", 0.5)
    assert meta["command"].endswith(" --residual tuned --residual-scale 0.5")
    assert (
        "a residual on the `tuned` controller: it reads the base's action after its other inputs, "
        "applies clip(base + 0.5 × its action)"
    ) in (run / "README.md").read_text()
    # The loaded run applies its base plus half its network's action, its base bound to the env.
    loaded = policies.load_policy(str(run))
    assert (loaded.residual, loaded.residual_scale) == ("tuned", 0.5)
    # The base's whole action box reaches the network inside the normalisation's clip.
    probe = np.zeros((1, loaded.model.observation_space.shape[0]), np.float32)
    probe[0, -3:] = [1.0, -1.0, 0.3]
    np.testing.assert_allclose(loaded.normalize(probe)[0, -3:], [10.0, -10.0, 3.0], rtol=1e-6)
    venv = lw.CornerTurnVectorEnv(
        num_envs=2, task="corner_turn_v3", turn_offset=0.2, v_ref=0.01, **imitate.INTERFACE
    )
    loaded.bind(venv)
    tuned = lw.AnalyticPolicy("tuned", venv)
    obs, _ = venv.reset(seed=3)
    start = np.ones(2, bool)
    for _ in range(40):
        action, _ = loaded.predict(obs, episode_start=start, deterministic=True)
        base = tuned.predict(obs, episode_start=start)[0]
        # The network reads the base's action after the observation.
        net = loaded.deterministic_action(np.hstack([obs, base]))
        expected = policies.compose_residual(base, net, 0.5)
        np.testing.assert_array_equal(action, expected)
        obs, _, te, tr, _ = venv.step(action)
        start = te | tr
    with pytest.raises(ValueError, match="invalid corner skill: one that corrects the 'tuned' controller"):
        policies.HybridCellPolicy(loaded)
    with pytest.raises(ValueError, match="invalid init_policy = .*: it corrects the 'tuned' controller"):
        train.load_init_policy(str(run), imitate.ENV_ID)
    with pytest.raises(ValueError, match="invalid residual = 'mpc'"):
        imitate.imitate(residual="mpc")
    with pytest.raises(ValueError, match="residual_scale = 0.5: .* needs residual"):
        imitate.imitate(residual_scale=0.5)
    with pytest.raises(SystemExit):
        imitate.main(["--residual", "mpc"])


def test_rollout_action_noise_perturbs_the_applied_action_and_keeps_the_experts_labels():
    import latticeweld as lw

    from agents import imitate
    from agents.policies import History

    own = np.float32([0.02, 0.01, 0.0])

    def learner(x):
        return np.tile(own, (len(x), 1))

    def rollout(noise: float):
        env = _delayed_imitation_venv()
        recording = _Recording(env)
        rng = np.random.default_rng(0)
        _, labels = imitate._rollout(
            recording, lw.MpcPolicy(env), learner, History(0, True), None, 0.0, 40, rng, 5, noise
        )
        return labels, np.stack(recording.applied)

    _, clean = rollout(0.0)
    np.testing.assert_array_equal(clean, np.broadcast_to(own, clean.shape))  # no noise: the learner's action
    labels, applied = rollout(0.01)
    deviation = applied - own
    assert 0.008 < deviation.std() < 0.012 and abs(deviation.mean()) < 0.003

    # Each label is the expert's clean action at the visited state, the expert told the noisy action.
    np.testing.assert_array_equal(labels, _replayed_labels(applied, told=True))

    with pytest.raises(ValueError, match=r"invalid action_noise = -0.01: valid range is \[0, 0.1\]"):
        imitate.imitate(action_noise=-0.01)
    with pytest.raises(ValueError, match="invalid action_noise = nan"):
        imitate.imitate(action_noise=float("nan"))
    with pytest.raises(SystemExit):
        imitate.main(["--action-noise", "oops"])


def test_imitation_writes_a_loadable_run_that_is_evaluated_on_its_own_task(tmp_path):
    from agents import imitate

    run = imitate.imitate(
        seed=0, rounds=1, num_envs=3, steps=20, epochs=1, val_episodes=2, out=tmp_path / "r_1"
    )
    model, params = common.run_files(run)
    assert model.exists() and (params / "vecnormalize.json").exists() and (run / "README.md").exists()
    meta = json.loads((params / "meta.json").read_text())
    assert meta["env_id"] == "LatticeWeld/CornerTurn-v3" and meta["selected_round"] == 0
    table = imitate.report([run, run]).splitlines()
    assert len(table) == 4 and table[2].startswith("| 0 | 0 | ") and "noise / realistic / magnet" in table[0]
    policy = policies.load_policy(str(run))
    # A v3 policy on the v2 benchmark runs on v3 (its observation), the same seeded episodes.
    assert policies.policy_env(policy, "LatticeWeld/CornerTurn-v2") == "LatticeWeld/CornerTurn-v3"
    rows = evaluate.evaluate(policy, "nominal", 2)
    assert len(rows) == 2 and all(r["completed"] == r["acceptable_weld"] for r in rows)
    # Re-validated at the training's episode count, the run gives its selected round's rates.
    assert imitate.revalidate(run, 2) == {c: meta["selected_validation"][c] for c in imitate.VALIDATION}


def test_a_re_validation_ranks_runs_by_the_rounds_selection_rule(tmp_path, monkeypatch):
    from agents import imitate

    def fake_run(name, seed, select_without):
        params = tmp_path / name / "LatticeWeld-CornerTurn-v3"
        params.mkdir(parents=True)
        (tmp_path / name / "LatticeWeld-CornerTurn-v3.zip").touch()
        meta = {"seed": seed, "selected_round": 3, "config": {"select_without": select_without}}
        (params / "meta.json").write_text(json.dumps(meta))
        return tmp_path / name

    cases = list(imitate.VALIDATION)
    rates = {  # a: worst 0.9; b: worst 0.5 in rolling, which it leaves out (then 0.95); c: ties a's worst
        "a": dict.fromkeys(cases, 0.9),
        "b": {**dict.fromkeys(cases, 0.95), "rolling": 0.5},
        "c": {**dict.fromkeys(cases, 1.0), "noise": 0.9},
    }
    monkeypatch.setattr(imitate, "revalidate", lambda run, episodes: rates[run.name])
    runs = [fake_run("a", 0, []), fake_run("b", 1, ["rolling"]), fake_run("c", 2, [])]
    lines = imitate.validation_table(runs, 100).splitlines()
    assert lines[0].startswith("100 validation episodes per case")
    order = [line.split(" | ")[1] for line in lines[4:]]  # the seed column, best first
    assert order == ["1", "2", "0"]  # b (95.0), then c before a on the mean at the same worst case
    assert lines[4].endswith("| 50 | 95.0 | 95.00 |")  # b's rolling shown, left out of its score
    monkeypatch.undo()
    with pytest.raises(ValueError, match="invalid run = .*: its meta.json has no train_options"):
        imitate.revalidate(runs[0], 1)


def test_an_ensemble_acts_with_its_members_mean_or_one_members_sample():
    class Constant:  # a member that always acts the same: deterministic a, sampled a / 2
        def __init__(self, a):
            self.a = np.float32(a)

        def predict(self, obs, state=None, episode_start=None, deterministic=False):
            return np.tile(self.a if deterministic else self.a / 2, (len(obs), 1)), state

    ens = policies.Ensemble([Constant([0.2, -0.4, 0.0]), Constant([0.6, 0.4, 2.0])], seed=3)
    action, _ = ens.predict(np.zeros((5, 4), np.float32), deterministic=True)
    np.testing.assert_allclose(action, np.tile([0.4, 0.0, 0.5], (5, 1)), atol=1e-7)  # each clipped first
    sampled, _ = ens.predict(np.zeros((200, 4), np.float32), deterministic=False)
    # Every row is one member's sample, and both members are drawn.
    rows = {tuple(round(float(v), 6) for v in row) for row in sampled}
    assert rows == {(0.1, -0.2, 0.0), (0.3, 0.2, 1.0)}
    with pytest.raises(ValueError, match="at least one member"):
        policies.Ensemble([])


def test_an_ensemble_run_saves_its_members_and_loads_as_trained(tmp_path):
    import torch

    from agents import imitate

    kwargs = {"seed": 0, "rounds": 1, "num_envs": 2, "steps": 20, "epochs": 1, "val_episodes": 1}
    run = imitate.imitate(**kwargs, ensemble=2, out=tmp_path / "ens_1")
    single = imitate.imitate(**kwargs, out=tmp_path / "one_1")
    model, params = common.run_files(run)
    meta = json.loads((params / "meta.json").read_text())
    assert meta["config"]["ensemble"] == 2 and meta["command"].endswith(" --ensemble 2")
    assert (params / "member_1.zip").exists() and "an ensemble of 2" in (run / "README.md").read_text()
    loaded = policies.load_policy(str(run))
    assert isinstance(loaded.model, policies.Ensemble) and len(loaded.model.members) == 2
    first, second = (m.policy.state_dict() for m in loaded.model.members)
    assert any(not torch.equal(first[k], second[k]) for k in first)  # initialised from their own seeds
    # Member 0 is the single policy of the same seed, weight for weight.
    alone = policies.load_policy(str(single)).model.policy.state_dict()
    assert all(torch.equal(first[k], alone[k]) for k in first)
    # The loaded ensemble acts with its members' mean.
    obs_dim = loaded.model.members[0].observation_space.shape[0]
    x = loaded.normalize(np.random.default_rng(0).normal(size=(3, obs_dim)).astype(np.float32))
    means = np.mean([np.clip(m.predict(x, deterministic=True)[0], -1, 1) for m in loaded.model.members], 0)
    np.testing.assert_allclose(loaded.model.predict(x, deterministic=True)[0], means, atol=1e-7)
    # Bad input: the size, a run's recorded size, a missing member.
    with pytest.raises(ValueError, match="invalid ensemble = 0: valid values are integers >= 1"):
        imitate.imitate(ensemble=0)
    with pytest.raises(SystemExit):
        imitate.main(["--ensemble", "0"])
    (params / "member_1.zip").unlink()
    with pytest.raises(ValueError, match="invalid model file .*member_1.zip: cannot be loaded"):
        policies.load_policy(str(run))
    meta["config"]["ensemble"] = "two"
    (params / "meta.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="its ensemble must be an integer >= 1, got 'two'"):
        policies.load_policy(str(run))
    assert model.exists()


def test_the_activation_is_the_one_asked_for_saved_and_loaded(tmp_path):
    import gymnasium as gym
    import torch
    from stable_baselines3 import PPO

    from agents import imitate

    kwargs = {"seed": 0, "rounds": 1, "num_envs": 2, "steps": 20, "epochs": 1, "val_episodes": 1}
    run = imitate.imitate(**kwargs, activation="relu", out=tmp_path / "relu_1")
    meta = json.loads((common.run_files(run)[1] / "meta.json").read_text())
    assert meta["config"]["activation"] == "relu" and meta["command"].endswith(" --activation relu")
    assert "[256, 256], relu," in (run / "README.md").read_text()
    layers = policies.load_policy(str(run)).model.policy.mlp_extractor.policy_net
    assert [type(m) for m in layers if not isinstance(m, torch.nn.Linear)] == [torch.nn.ReLU] * 2
    # The default is SB3's own: the same layers and initial weights as a plain MlpPolicy.
    space = gym.spaces.Box(-1.0, 1.0, (16,), np.float32)
    default = imitate._model(3, space, 0, True).policy
    plain = PPO(
        "MlpPolicy",
        type(
            "Shell", (gym.Env,), {"observation_space": space, "action_space": gym.spaces.Box(-1, 1, (3,))}
        )(),
        seed=3,
        policy_kwargs={"net_arch": imitate.NET_ARCH},
    ).policy
    assert isinstance(default.mlp_extractor.policy_net[1], torch.nn.Tanh)
    mine, sb3 = default.state_dict(), plain.state_dict()
    assert mine.keys() == sb3.keys() and all(torch.equal(mine[k], sb3[k]) for k in mine)
    with pytest.raises(ValueError, match=r"invalid activation = 'gelu': valid values are \['tanh', 'relu'\]"):
        imitate.imitate(activation="gelu")
    with pytest.raises(SystemExit):
        imitate.main(["--activation", "gelu"])


def test_apex_weights_weigh_the_states_near_the_apex_and_keep_the_mean_loss_scale():
    from agents import imitate

    x = np.zeros((8, 16), np.float32)
    x[:, imitate.HEADING_CHANNEL] = [0.0, -0.2, -0.46, -0.5, -0.54, -0.56, -0.8, -1.0]
    w = imitate.apex_weights(x, 4.0)
    assert w is not None and w.mean() == pytest.approx(1.0)
    near = np.abs(x[:, imitate.HEADING_CHANNEL] + 0.5) < imitate.APEX_WINDOW
    assert near.tolist() == [False, False, True, True, True, False, False, False]
    np.testing.assert_allclose(w[near] / w[~near].max(), 4.0, rtol=1e-6)
    assert imitate.apex_weights(x, 1.0) is None
    with pytest.raises(ValueError, match="apex_weight = 0.5: valid values are >= 1"):
        imitate.imitate(apex_weight=0.5)


def test_start_weights_weigh_each_episodes_first_seconds_and_compose_with_the_apex():
    from agents import imitate

    x = np.zeros((6, 16), np.float32)
    x[:, imitate.ELAPSED_CHANNEL] = np.array([0.0, 1.0, 1.9, 2.1, 30.0, 1.0]) / imitate.ELAPSED_SCALE_S
    x[:, imitate.HEADING_CHANNEL] = [0.0, 0.0, 0.0, 0.0, -0.5, -0.5]
    assert imitate.sample_weights(x, 1.0, 1.0) is None
    w = imitate.sample_weights(x, 1.0, 3.0)
    assert w is not None and w.mean() == pytest.approx(1.0)
    np.testing.assert_allclose(w / w[3], [3.0, 3.0, 3.0, 1.0, 1.0, 3.0], rtol=1e-6)
    # Both: an early state at the apex gets the product.
    both = imitate.sample_weights(x, 2.0, 3.0)
    assert both is not None and both.mean() == pytest.approx(1.0)
    np.testing.assert_allclose(both / both[3], [3.0, 3.0, 3.0, 1.0, 2.0, 6.0], rtol=1e-6)
    # A shorter window: only the first state (elapsed 0) is inside 0.5 s.
    first = imitate.sample_weights(x, 1.0, 3.0, start_window_s=0.5)
    assert first is not None
    np.testing.assert_allclose(first / first[3], [3.0, 1.0, 1.0, 1.0, 1.0, 1.0], rtol=1e-6)
    with pytest.raises(ValueError, match="start_weight = 0.5: valid values are >= 1"):
        imitate.imitate(start_weight=0.5)
    with pytest.raises(ValueError, match=r"start_window_s = 0.0: valid values are in \(0, 60\] s"):
        imitate.imitate(start_weight=2.0, start_window_s=0.0)
    with pytest.raises(ValueError, match="start_window_s = 0.5: .* needs start_weight > 1"):
        imitate.imitate(start_window_s=0.5)


def test_band_relative_weights_count_an_action_error_against_its_episodes_speed_band():
    from agents import imitate

    x = np.zeros((4, 16), np.float32)
    x[:, imitate.V_REF_CHANNEL] = np.array([0.004, 0.008, 0.012, 0.004]) / imitate.V_REF_SCALE_M_S
    x[:, imitate.HEADING_CHANNEL] = [0.0, 0.0, 0.0, -0.5]
    w = imitate.sample_weights(x, 1.0, 1.0, band_relative=True)
    assert w is not None and w.mean() == pytest.approx(1.0)
    # The band is ±10% of v_ref: half the speed, a quarter of the squared tolerance, four times the weight.
    np.testing.assert_allclose(w / w[2], [9.0, 2.25, 1.0, 9.0], rtol=1e-5)
    both = imitate.sample_weights(x, 2.0, 1.0, band_relative=True)
    assert both is not None
    np.testing.assert_allclose(both / both[2], [9.0, 2.25, 1.0, 18.0], rtol=1e-5)  # composes with the apex


def test_the_asinh_scale_compares_actions_relative_to_each_channels_typical_size():
    import gymnasium as gym
    import torch

    from agents import imitate

    y = np.array([[0.001, 0.0, -0.5], [-0.003, 0.0, 0.1], [0.002, 0.0, 1.0]], np.float32)
    # F x the median |action| per channel, floored where the expert leaves a channel at zero.
    np.testing.assert_allclose(imitate.asinh_scales(y, 2.0), [0.004, imitate.MIN_ASINH_SCALE, 1.0], rtol=1e-6)

    # The loss _fit reports, with a learning rate of 0 (the model untouched), against a second
    # formulation in NumPy: both actions on the scale asinh(a / s), each channel weighted by the
    # inverse of its compared spread.
    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, (64, 2)).astype(np.float32)
    y = np.stack([0.002 * x[:, 0], 0.01 * x[:, 1], np.where(x[:, 0] > 0.8, 0.9, 0.003 * x[:, 1])], 1)
    y = y.astype(np.float32)
    model = imitate._model(0, gym.spaces.Box(-1, 1, (2,), np.float32), 0, False)
    with torch.no_grad():
        pred = model.policy.get_distribution(torch.as_tensor(x)).distribution.mean.numpy()

    def spread_weighted(p, t):
        return (((p - t) ** 2) / (t.std(axis=0) + 1e-3) ** 2).mean()

    plain = spread_weighted(pred.astype(np.float64), y.astype(np.float64))
    for factor, mix in ((None, 1.0), (1.0, 1.0), (10.0, 1.0), (10.0, 0.25)):
        loss = imitate._fit(
            model.policy, x, y, 1, rng, lr_end=0.0, lr_start=0.0, asinh_scale=factor, asinh_mix=mix
        )
        expected = plain
        if factor is not None:
            s = imitate.asinh_scales(y, factor).astype(np.float64)
            expected = mix * spread_weighted(np.arcsinh(pred / s), np.arcsinh(y / s)) + (1 - mix) * plain
        assert loss == pytest.approx(expected, rel=1e-4), (factor, mix)

    with pytest.raises(ValueError, match="invalid asinh_scale = 0.0: valid values are finite and > 0"):
        imitate.imitate(asinh_scale=0.0)
    with pytest.raises(ValueError, match="invalid asinh_scale = nan"):
        imitate.imitate(asinh_scale=float("nan"))
    with pytest.raises(SystemExit):
        imitate.main(["--asinh-scale", "-1"])
    with pytest.raises(
        ValueError, match=r"invalid asinh_mix = 0.5: valid range is \(0, 1\], .* needs asinh_scale"
    ):
        imitate.imitate(asinh_mix=0.5)
    with pytest.raises(ValueError, match="invalid asinh_mix = 0.0"):
        imitate.imitate(asinh_scale=10.0, asinh_mix=0.0)


def test_the_round_selection_can_leave_validation_cases_out(tmp_path, monkeypatch):
    import agents.evaluate as ev
    from agents import imitate

    cases = list(imitate.VALIDATION)
    calls = []

    def fake_evaluate(predictor, options, episodes, env_id, seed_base):
        calls.append(len(calls))
        return calls[-1]

    def fake_summarize(call):  # round 0 welds only rolling starts; round 1 all but them
        round_, case = divmod(call, len(cases))
        rolling = cases[case] == "rolling"
        return {"acceptable_rate": (0.5 if rolling else 0.1) if round_ == 0 else (0.0 if rolling else 0.9)}

    monkeypatch.setattr(ev, "evaluate", fake_evaluate)
    monkeypatch.setattr(ev, "summarize", fake_summarize)
    tiny = dict(seed=0, rounds=2, num_envs=2, steps=5, epochs=1, val_episodes=1)
    every = imitate.imitate(**tiny, out=tmp_path / "every_1")
    meta = json.loads((common.run_files(every)[1] / "meta.json").read_text())
    assert meta["selected_round"] == 0 and meta["config"]["select_without"] == []
    calls.clear()
    without = imitate.imitate(**tiny, out=tmp_path / "without_1", select_without=("rolling",))
    meta = json.loads((common.run_files(without)[1] / "meta.json").read_text())
    assert meta["selected_round"] == 1 and meta["config"]["select_without"] == ["rolling"]
    assert meta["history"][1]["rolling"] == 0.0  # validated and logged all the same
    assert meta["command"].endswith(" --select-without rolling")
    assert "over the cases but rolling:" in (without / "README.md").read_text()
    with pytest.raises(ValueError, match=r"invalid select_without = \['roling'\]: valid values are distinct"):
        imitate.imitate(select_without=("roling",))
    with pytest.raises(ValueError, match="at least one left to select by"):
        imitate.imitate(select_without=tuple(cases))
    with pytest.raises(ValueError, match=r"invalid select_without = \['rolling', 'rolling'\]"):
        imitate.imitate(select_without=("rolling", "rolling"))
    with pytest.raises(SystemExit):
        imitate.main(["--select-without", "bogus"])


def test_history_shows_each_envs_own_past_and_restarts_with_its_episode():
    h = policies.History(2)
    o0 = np.array([[1.0, 1.0], [2.0, 2.0]], np.float32)
    x = h.features(o0, np.array([True, True]))
    # At the start the past is the first observation, and no action has been applied.
    assert x.tolist() == [[1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0], [2, 2, 2, 2, 2, 2, 0, 0, 0, 0, 0, 0]]
    a0 = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]], np.float32)
    h.push(o0, a0)
    o1 = o0 + 10
    x = h.features(o1, np.array([False, True]))  # env 1's episode restarts
    np.testing.assert_array_equal(x[0], np.float32([11, 11, 1, 1, 1, 1, 0.1, 0.2, 0.3, 0, 0, 0]))
    np.testing.assert_array_equal(x[1], [12, 12, 12, 12, 12, 12, 0, 0, 0, 0, 0, 0])
    h.push(o1, a0 * 2)
    x = h.features(o1 + 10, np.array([False, False]))
    np.testing.assert_array_equal(x[0, 2:6], [11, 11, 1, 1])  # newest first, the oldest dropped
    np.testing.assert_allclose(x[0, 6:], [0.2, 0.4, 0.6, 0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="episode_start"):
        h.features(o1, None)
    assert policies.History(0).features(o0, None) is o0
    with pytest.raises(ValueError, match="history must be >= 0"):
        policies.History(-1)


def test_a_policy_with_history_gives_the_same_actions_whatever_the_batch_split(tmp_path):
    from agents import imitate

    run = imitate.imitate(
        seed=0, rounds=1, num_envs=2, steps=20, epochs=1, val_episodes=2, out=tmp_path / "r_1", history=2
    )
    policy = policies.load_policy(str(run))
    assert policy.history.depth == 2
    whole = evaluate.evaluate(policy, "nominal", 4)
    halves = evaluate.evaluate(policy, "nominal", 2) + evaluate.evaluate(
        policy, "nominal", 2, seed_base=scenarios.SEED_BASE + 2
    )
    key = ("episode_return", "seam_rms_mm", "steps")
    assert [[r[k] for k in key] for r in whole] == [[r[k] for k in key] for r in halves]


def _wheel_speed_runs(noise):
    """A v3 computed-torque corner under the tuned controller: its observations with sensor
    noise `noise` and without, on the same actions (the noise-free run's)."""
    import gymnasium as gym

    kwargs = {"num_envs": 4, "vectorization_mode": "vector_entry_point", "action_mode": "computed_torque"}
    clean = gym.make_vec("LatticeWeld/CornerTurn-v3", **kwargs)
    noisy = gym.make_vec("LatticeWeld/CornerTurn-v3", noise=noise, **kwargs)
    tuned = policies.load_policy("tuned", "LatticeWeld/CornerTurn-v3").bind(clean)
    obs, _ = clean.reset(seed=5)
    seen, _ = noisy.reset(seed=5)
    out = []
    for _ in range(300):  # inside the episodes: no reset
        action, _ = tuned.predict(obs)
        out.append((obs, seen, action))
        obs, *_ = clean.step(action)
        seen, *_ = noisy.step(action)
    return clean, out


def test_the_wheel_speed_filter_removes_most_of_the_encoders_noise():
    # Against the noise-free run's wheel speeds and weld speed: the filtered noisy channels
    # err far less than the raw ones, and the weld-speed channel follows the filtered speeds.
    env, steps = _wheel_speed_runs({"wheel_speed": 0.01})
    observer = policies.ObservationPredictor(0.25, env)
    raw_err, filtered_err = [], []
    for k, (clean, noisy, action) in enumerate(steps):
        x = observer.features(noisy, np.full(len(noisy), k == 0))
        observer.push(action)
        if k >= 20:  # the filter settled
            raw_err.append(noisy[:, [4, 5, 8]] - clean[:, [4, 5, 8]])
            filtered_err.append(x[:, [4, 5, 8]] - clean[:, [4, 5, 8]])
        np.testing.assert_array_equal(np.delete(x, [4, 5, 8], 1), np.delete(noisy, [4, 5, 8], 1))
    raw, filtered = (np.sqrt(np.mean(np.square(e), axis=(0, 1))) for e in (raw_err, filtered_err))
    assert np.all(filtered < 0.5 * raw), (raw, filtered)


def test_a_wheel_speed_filter_of_gain_one_changes_nothing_and_bad_settings_are_refused():
    env, steps = _wheel_speed_runs({})
    observer = policies.ObservationPredictor(1.0, env)
    for k, (clean, _, action) in enumerate(steps[:50]):
        seen = observer.features(clean, np.full(len(clean), k == 0))
        np.testing.assert_allclose(seen, clean, atol=1e-5)
        observer.push(action)
    for gain in (0.0, 1.5, -1.0):
        with pytest.raises(ValueError, match=r"wheel_speed_filter .* valid values are in \(0, 1\]"):
            policies.ObservationPredictor(gain)
    import gymnasium as gym

    with pytest.raises(ValueError, match="action_mode"):
        policies.ObservationPredictor(0.25, gym.make("LatticeWeld/CornerTurn-v3"))


def test_the_vertex_steps_feature_counts_the_control_steps_to_the_vertex():
    # The MPC welds a v3 corner; after the observation's channels (as the predictor without
    # the feature gives them) comes the arc from the estimated tip to the vertex, in control
    # steps at v_ref: against the env's own progress (info, from the true state) on a
    # noise-free robot, and in the space's bounds.
    import gymnasium as gym
    import latticeweld as lw

    kwargs = {"num_envs": 2, "vectorization_mode": "vector_entry_point", "action_mode": "computed_torque"}
    venv = gym.make_vec("LatticeWeld/CornerTurn-v3", v_ref=0.01, turn_offset=0.2, **kwargs)
    with_feature = policies.ObservationPredictor(0.25, venv, estimated_pose=True, vertex_steps=True)
    without = policies.ObservationPredictor(0.25, venv, estimated_pose=True)
    space = with_feature.space(venv.single_observation_space)
    assert space.shape == (venv.single_observation_space.shape[0] + 1,)
    assert without.space(venv.single_observation_space) == venv.single_observation_space
    assert (space.low[-1], space.high[-1]) == (-lw._core.VERTEX_STEPS_BOUND, lw._core.VERTEX_STEPS_BOUND)
    mpc = lw.MpcPolicy(venv)
    obs, _ = venv.reset(seed=3)
    start, progress, errors, steps = np.ones(2, bool), np.zeros(2), [], []
    for _ in range(600):
        x = with_feature.features(obs, start)
        np.testing.assert_array_equal(x[:, :-1], without.features(obs, start))
        assert space.contains(x[0])
        arc = 0.2 - progress
        near = np.abs(arc / (0.01 * 0.1)) < lw._core.VERTEX_STEPS_BOUND - 1
        errors += list((x[near, -1] * 0.01 * 0.1 - arc[near]) * 1e3)
        steps.append(x[:, -1])
        action, _ = mpc.predict(obs, episode_start=start)
        with_feature.push(action)
        without.push(action)
        obs, _, terminated, truncated, info = venv.step(action)
        progress, start = info["progress_m"], terminated | truncated
        if start.any():  # the first corner welded (0.4 m of seam at 10 mm/s: about 400 steps)
            assert info["progress_m"][start].min() > 0.39, info["progress_m"]
            break
    assert len(errors) > 80 and np.max(np.abs(errors)) < 0.1, np.max(np.abs(errors))
    steps = np.array(steps)
    # Before the vertex at the start, past it at the end.
    assert steps[0].min() == lw._core.VERTEX_STEPS_BOUND and steps[-1].max() < 0


def test_the_observation_predictor_moves_a_delayed_observation_to_now():
    # The env's own undelayed twin on the same actions is the reference: through the
    # predictor the delayed run's heading and seam-sensor channels are far closer to it.
    import gymnasium as gym

    kwargs = {"num_envs": 4, "vectorization_mode": "vector_entry_point", "action_mode": "computed_torque"}
    now = gym.make_vec("LatticeWeld/CornerTurn-v2", **kwargs)
    late = gym.make_vec("LatticeWeld/CornerTurn-v2", measurement_delay=1, **kwargs)
    predictor = policies.ObservationPredictor(0.25, late)
    assert predictor._config["measurement_delay"] == 1
    tuned = policies.load_policy("tuned", "LatticeWeld/CornerTurn-v2").bind(now)
    obs, _ = now.reset(seed=2)
    seen, _ = late.reset(seed=2)
    raw_err, predicted_err = [], []
    for k in range(200):
        predicted = predictor.features(seen, np.full(4, k == 0))
        action, _ = tuned.predict(obs)
        predictor.push(action)
        if k >= 5:
            raw_err.append(seen[:, [0, 3]] - obs[:, [0, 3]])
            predicted_err.append(predicted[:, [0, 3]] - obs[:, [0, 3]])
        obs, *_ = now.step(action)
        seen, *_ = late.step(action)
    raw, predicted = (np.sqrt(np.mean(np.square(e), axis=(0, 1))) for e in (raw_err, predicted_err))
    assert np.all(predicted < 0.25 * raw), (raw, predicted)


def test_imitation_with_a_wheel_speed_filter_ships_it_with_the_run(tmp_path):
    from agents import imitate

    run = imitate.imitate(
        seed=0,
        rounds=1,
        num_envs=2,
        steps=20,
        epochs=1,
        val_episodes=2,
        out=tmp_path / "r_1",
        wheel_speed_filter=0.25,
    )
    policy = policies.load_policy(str(run))
    assert policy.observer is not None and policy.observer.gain == 0.25
    meta = json.loads((common.run_files(run)[1] / "meta.json").read_text())
    assert "--wheel-speed-filter 0.25" in meta["command"]
    # Configured for the paper's 10 ms period by the evaluation (bind), then acting on it.
    rows = evaluate.evaluate(policy, "paper_period", 2)
    assert len(rows) == 2 and policy.observer._config["control_dt"] == pytest.approx(0.01)
    # One env's observation acts as a batch of one (the benchmark's time series steps one env).
    import gymnasium as gym

    obs, _ = gym.make("LatticeWeld/CornerTurn-v3", action_mode="computed_torque").reset(seed=1)

    def actions(x):
        policy.reset()
        return [policy.predict(x, episode_start=np.array([k == 0]), deterministic=True)[0] for k in range(3)]

    single, batch = actions(obs), actions(obs[None])
    assert single[0].shape == (3,)
    np.testing.assert_array_equal(np.array(single), np.array(batch)[:, 0])


def test_a_run_is_named_after_its_env_whatever_its_directory(tmp_path):
    run = tmp_path / "train"  # `--out train`: not RL Zoo's <EnvName>_<id> name
    model, params = common.run_files(run, "LatticeWeld/CornerTurn-v2")
    assert (model.name, params.name) == ("LatticeWeld-CornerTurn-v2.zip", "LatticeWeld-CornerTurn-v2")
    params.mkdir(parents=True)
    model.write_bytes(b"")
    assert common.run_files(run) == (model, params)  # a reader finds it in the run
    zoo = tmp_path / "LatticeWeld-CornerTurn-v3_4"
    assert common.run_files(zoo)[0].name == "LatticeWeld-CornerTurn-v3.zip"  # RL Zoo's layout


def test_run_directories_are_numbered_and_found_as_rl_zoo_does(tmp_path):
    from huggingface_sb3 import EnvironmentName
    from rl_zoo3.utils import get_latest_run_id, get_model_path

    env_id = "LatticeWeld/CornerTurn-v2"
    name = EnvironmentName(env_id)
    algo = tmp_path / "ppo"
    assert common.next_run_dir(tmp_path, "ppo", env_id).name == f"{name}_1"  # no folder yet
    # Names RL Zoo counts and names it does not (another env's, a suffix, a non-number).
    for d in ("_3", "_12", "_x", "_7_old", "_old_70", "-extra_40", "_5a"):
        (algo / f"{name}{d}").mkdir(parents=True)
    (algo / "LatticeWeld-CornerTurn-v3_99").mkdir()
    latest = get_latest_run_id(str(algo), name)
    assert latest == 12
    assert common.next_run_dir(tmp_path, "ppo", env_id) == common.run_dir(tmp_path, "ppo", env_id, latest + 1)
    # A run written here is the one RL Zoo's loader finds for that exp id.
    run = common.run_dir(tmp_path, "ppo", env_id, 12)
    model, _ = common.run_files(run, env_id)
    model.write_bytes(b"")
    assert get_model_path(12, str(tmp_path), "ppo", name)[1] == str(model)


def test_a_study_at_a_small_budget_reports_what_it_ran(tmp_path):
    import yaml

    from agents import study

    cfg = yaml.safe_load((common.CONFIGS / "ppo.yml").read_text())
    own = cfg["latticeweld"]["LatticeWeld/CornerTurn-v2"]
    own["eval_freq"], own["eval_episodes"] = 256, 3
    config = tmp_path / "small.yml"
    config.write_text(yaml.safe_dump(cfg))
    out = tmp_path / "study"
    study.main(
        ["--agent", "ppo", "--seeds", "0", "--timesteps", "512", "--config", str(config), "--out", str(out)]
    )
    import json

    meta = json.loads(
        (common.run_files(study.run_dir(out, "ppo", common.DEFAULT_ENV, 0))[1] / "meta.json").read_text()
    )
    section = cfg["LatticeWeld/CornerTurn-v2"]
    assert meta["timesteps"] == section["n_envs"] * section["n_steps"]  # one rollout: the budget reached
    report = next(out.glob("*.md")).read_text()
    assert "Validation: 3 seeded nominal episodes" in report and "100 seeded" not in report


def test_long_commands_show_progress_with_an_eta_on_a_terminal_only(monkeypatch):
    import io
    import sys

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    for stream, shown in ((Terminal(), True), (io.StringIO(), False)):
        monkeypatch.setattr(sys, "stderr", stream)
        bar = common.progress(total=4, desc="benchmark", unit="pair")
        for _ in range(4):
            bar.update()
        bar.close()
        text = stream.getvalue()
        # tqdm's "elapsed<remaining" is the ETA.
        assert ("benchmark: 100%" in text and "4/4" in text and "<" in text) == shown, text


def test_evaluate_takes_options_on_top_of_the_scenario(capsys):
    evaluate.main(
        ["--policy", "tuned", "--scenario", "friction", "--options", '{"noise": 1.0}', "--episodes", "2"]
    )
    got = json.loads(capsys.readouterr().out)
    want = evaluate.summarize(
        evaluate.evaluate("tuned", {**scenarios.SCENARIOS["friction"], "noise": 1.0}, 2)
    )
    assert got == pytest.approx(want) and got != pytest.approx(
        evaluate.summarize(evaluate.evaluate("tuned", "friction", 2))
    )
    with pytest.raises(SystemExit):
        evaluate.main(["--policy", "tuned", "--options", "[1]"])


def test_benchmark_tables_put_runs_side_by_side(tmp_path):
    for name, rate in (("a", 1.0), ("b", 0.37)):
        (tmp_path / f"{name}.csv").write_text(
            f"scenario,policy,acceptable_rate,seam_rms_mm\nnominal,{name},{rate},0.05\nmagnet,{name},0.5,0.07\n"
        )
    table = benchmark.acceptable_table([tmp_path / "a.csv", tmp_path / "b.csv"]).splitlines()
    assert table[0] == "| scenario | a | b |"
    assert table[2:] == ["| nominal | 100% | 37% |", "| magnet | 50% | 50% |"]
    rms = benchmark.acceptable_table([tmp_path / "a.csv"], "seam_rms_mm").splitlines()
    assert rms[2] == "| nominal | 0.050 |"
    (tmp_path / "c.csv").write_text(
        "scenario,policy,acceptable_rate\nnominal,c,1.0\nmagnet,c,0.6\nrolling_start,c,0.0\n"
    )
    rows = benchmark.acceptable_table([tmp_path / "a.csv", tmp_path / "c.csv"], aggregate=True).splitlines()
    # rolling_start (a cell's handover) is left out of the worst case and the mean.
    assert rows[-2:] == [
        "| worst case (without rolling_start) | 50% | 60% |",
        "| mean (without rolling_start) | 75% | 80% |",
    ]


def test_the_against_table_reads_the_residual_target_scenario_by_scenario(tmp_path):
    stats = [*benchmark.RESIDUAL_APEX, *benchmark.RESIDUAL_KEPT]
    base = dict.fromkeys(stats, 1.0) | {"acceptable_rate": 0.3, "completion_rate": 1.0}

    def row(policy, scenario, **changed):
        values = base | changed
        return ",".join([scenario, policy, *(str(values[k]) for k in stats)])

    lines = [
        "scenario,policy," + ",".join(stats),
        row("tuned", "nominal"),
        row("tuned", "magnet"),
        row("tuned", "friction"),
        # nominal: both apex statistics 10% lower, the rest as good: met.
        row("res", "nominal", vertex_seam_max_mm=0.9, apex_seam_max_mm=0.9, energy_j=1.05),
        # magnet: the energy 6% higher and the rate 1 point lower: only the energy fails it.
        row(
            "res", "magnet", vertex_seam_max_mm=0.5, apex_seam_max_mm=0.5, energy_j=1.06, acceptable_rate=0.29
        ),
        # friction: the apex seam max only 5% lower.
        row("res", "friction", vertex_seam_max_mm=0.5, apex_seam_max_mm=0.95),
    ]
    (tmp_path / "s.csv").write_text("\n".join(lines) + "\n")
    table = benchmark.against_table([tmp_path / "s.csv"], "tuned").splitlines()
    assert table[0] == "### res against tuned: target met in 1 of 3 scenarios"
    assert table[4] == "| nominal | -10% | -10% | — | yes |"
    assert table[5] == "| magnet | -50% | -50% | energy (J) +6% | no |"
    assert table[6] == "| friction | -50% | -5% | — | no |"
    assert benchmark.worsening("acceptable_rate", 0.2, 0.3) == pytest.approx(0.1)  # points
    with pytest.raises(ValueError, match="invalid base = 'mpc': no row of it"):
        benchmark.against_table([tmp_path / "s.csv"], "mpc")
    with pytest.raises(SystemExit):
        benchmark.main(["--against", "tuned"])


def test_a_racing_policy_does_not_flatten_the_time_series_panel():
    t = np.linspace(0.0, 60.0, 601)
    steady = {f"p{i}": 7.5 + 0.3 * np.sin(t + i) for i in range(4)}
    racing = np.where(t > 30, 7.5 + 2.0 * (t - 30), 7.5)  # up to 67.5 mm/s
    lo, hi, off = benchmark.robust_limits({**steady, "sac": racing})
    assert off == {"sac"}
    assert lo <= min(v.min() for v in steady.values()) and hi >= max(v.max() for v in steady.values())
    assert hi - lo < 2.0  # the steady policies fill the panel, not 60 mm/s of it
    # Nobody off scale: the range is everyone's extremes.
    assert benchmark.robust_limits(steady)[2] == set()


@pytest.mark.parametrize("warmup", [0, 8192])
def test_the_critic_warmup_holds_the_residual_actor_at_its_base(tmp_path, warmup):
    import yaml
    from stable_baselines3 import PPO

    config = yaml.safe_load((common.CONFIGS / "residual_mpc.yml").read_text())
    env_id = common.agent_env("residual_mpc")
    config["latticeweld"][env_id].update(eval_episodes=2, critic_warmup_steps=warmup)
    path = tmp_path / "residual_mpc.yml"
    path.write_text(yaml.safe_dump(config))
    out = train.train("residual_mpc", timesteps=4096, out=tmp_path / "run", progress_bar=False, config=path)
    model = PPO.load(out / "last_model.zip")
    actor_moved = bool(model.policy.action_net.weight.abs().sum() > 0)
    log_std = model.policy.log_std.detach().numpy()
    # One PPO update moves a free actor off its zero start; the warm-up keeps it there.
    assert actor_moved == (warmup == 0)
    assert np.all(log_std == -2.0) == (warmup > 0)
    meta = json.loads((common.run_files(out)[1] / "meta.json").read_text())
    assert meta["env_id"] == "LatticeWeld/CornerTurn-v3"


@pytest.mark.parametrize("warmup", [0, 100_000])
def test_sacs_residual_actor_starts_at_its_base_and_the_warmup_holds_it_there(tmp_path, warmup):
    import yaml
    from stable_baselines3 import SAC

    agent = "sac_residual_mpc"
    config = yaml.safe_load((common.CONFIGS / f"{agent}.yml").read_text())
    env_id = common.agent_env(agent)
    config["latticeweld"][env_id].update(eval_episodes=2, critic_warmup_steps=warmup)
    path = tmp_path / f"{agent}.yml"
    path.write_text(yaml.safe_dump(config))
    out = train.train(agent, timesteps=1024, out=tmp_path / "run", progress_bar=False, config=path)
    actor = SAC.load(out / "last_model.zip").policy.actor
    log_std_init = config[env_id]["policy_kwargs"]["log_std_init"]
    held = (
        bool(actor.mu.weight.abs().sum() == 0)
        and bool(actor.log_std.weight.abs().sum() == 0)
        and bool(np.all(actor.log_std.bias.detach().numpy() == log_std_init))
    )
    # 128 SAC updates move a free actor; with the warm-up it is exactly its zero start.
    assert held == (warmup > 0)


def test_sacs_prior_at_the_base_charges_the_squared_action_in_its_log_probability():
    # log π(a) − log p(a) for p = N(0, std²) per component: the same sampled action, its
    # log-probability raised by |a|² / (2 std²), so far actions cost more the smaller std is.
    import gymnasium as gym
    import torch
    from stable_baselines3 import SAC

    model = SAC("MlpPolicy", gym.make("LatticeWeld/CornerTurn-v3"), device="cpu", seed=0)
    obs = torch.as_tensor(np.random.default_rng(0).normal(size=(8, 16)), dtype=torch.float32)
    torch.manual_seed(3)
    plain_actions, plain = model.actor.action_log_prob(obs)
    train.regularise_toward_base(model, 0.1)
    torch.manual_seed(3)
    actions, relative = model.actor.action_log_prob(obs)
    torch.testing.assert_close(actions, plain_actions)
    torch.testing.assert_close(relative, plain + (actions**2).sum(dim=1) / (2 * 0.1**2))
    assert bool((relative >= plain).all())


def test_sacs_prior_at_a_base_action_charges_the_distance_from_it():
    # A fine-tuning's prior is centred at its initial actor's action: the same sampled action,
    # its log-probability raised by |a − base(obs)|² / (2 std²), and not at all at the base.
    import gymnasium as gym
    import torch
    from stable_baselines3 import SAC

    model = SAC("MlpPolicy", gym.make("LatticeWeld/CornerTurn-v3"), device="cpu", seed=0)
    obs = torch.as_tensor(np.random.default_rng(0).normal(size=(8, 16)), dtype=torch.float32)
    torch.manual_seed(3)
    plain_actions, plain = model.actor.action_log_prob(obs)
    base = train.frozen_actor(model)
    train.regularise_toward_base(model, 0.05, base)
    torch.manual_seed(3)
    actions, relative = model.actor.action_log_prob(obs)
    torch.testing.assert_close(actions, plain_actions)
    centre = model.actor(obs, deterministic=True).detach()
    torch.testing.assert_close(base(obs), centre)
    torch.testing.assert_close(relative, plain + ((actions - centre) ** 2).sum(dim=1) / (2 * 0.05**2))
    # The base stays the actor as it was: a changed actor is measured against the old one.
    with torch.no_grad():
        model.actor.mu.bias.add_(0.1)
    torch.testing.assert_close(base(obs), centre)


@pytest.mark.parametrize(("value", "agent"), [(0.0, "sac_residual_mpc"), (0.1, "residual_mpc")])
def test_a_bad_action_prior_is_refused_by_name(tmp_path, value, agent):
    # A prior needs a positive width, and only SAC has one.
    import yaml

    config = yaml.safe_load((common.CONFIGS / f"{agent}.yml").read_text())
    config["latticeweld"][common.agent_env(agent)]["action_prior_std"] = value
    path = tmp_path / f"{agent}.yml"
    path.write_text(yaml.safe_dump(config))
    with pytest.raises(ValueError, match="action_prior_std"):
        train.train(agent, timesteps=256, out=tmp_path / "run", progress_bar=False, config=path)


def test_bad_validation_env_sets_are_refused_by_name(tmp_path):
    import yaml

    config = yaml.safe_load((common.CONFIGS / "residual_mpc.yml").read_text())
    for bad in (
        [{"share": 0.25}],
        [{"share": 5.0, "env_kwargs": {}}],
        [{"share": 0.6, "env_kwargs": {}}] * 2,
    ):
        config["latticeweld"][common.agent_env("residual_mpc")]["validation_env_sets"] = bad
        path = tmp_path / "residual_mpc.yml"
        path.write_text(yaml.safe_dump(config))
        with pytest.raises(ValueError, match="validation_env_sets"):
            train.train("residual_mpc", timesteps=256, out=tmp_path / "run", progress_bar=False, config=path)


def test_a_bad_critic_warmup_is_refused_by_name(tmp_path):
    import yaml

    config = yaml.safe_load((common.CONFIGS / "residual_mpc.yml").read_text())
    config["latticeweld"][common.agent_env("residual_mpc")]["critic_warmup_steps"] = -5
    path = tmp_path / "residual_mpc.yml"
    path.write_text(yaml.safe_dump(config))
    with pytest.raises(ValueError, match="critic_warmup_steps"):
        train.train("residual_mpc", timesteps=256, out=tmp_path / "run", progress_bar=False, config=path)


def test_every_imitation_distribution_builds_its_rollout_sets_and_the_handover_set_rolls():
    from agents import imitate

    v_weld = imitate.OBS_CHANNEL_INDEX["v_weld"]
    for name, (_, sets) in imitate.DISTRIBUTIONS.items():
        venvs = imitate.rollout_envs(name, 32)
        assert sum(v.num_envs for v in venvs) == 32 and len(venvs) == len(sets), name
        starts = [v.reset(seed=4)[0] for v in venvs]
        for v in venvs:
            v.close()
        if name == "as_built_disturbed_handover":
            # Only the last set rolls at its start (a set's options replace the distribution's).
            assert all(np.all(np.abs(obs[:, v_weld]) < 0.05) for obs in starts[:-1])
            assert np.any(starts[-1][:, v_weld] > 0.3)


@pytest.mark.parametrize("agent", ["ppo", "sac"])
def test_the_network_fast_path_acts_as_sb3s_predict_to_the_bit(agent):
    # A PPO and a SAC model's deterministic actions through their network's operations alone
    # equal SB3's predict, inside and far outside the observations' normal range (clipped and
    # squashed actions included); the learned policy then acts through that path.
    model = policies.load_policy(agent, "LatticeWeld/CornerTurn-v2").model
    act = policies.deterministic_network(model)
    assert act is not None
    rng = np.random.default_rng(7)
    for scale in (0.5, 3.0, 30.0):
        x = rng.normal(0.0, scale, (policies.INFERENCE_CHUNK, model.observation_space.shape[0]))
        x = x.astype(np.float32)
        np.testing.assert_array_equal(act(x), model.predict(x, deterministic=True)[0])
    assert policies.load_policy(agent, "LatticeWeld/CornerTurn-v2")._network().__name__ == "act"


def test_a_model_the_fast_path_does_not_cover_acts_through_predict(tmp_path):
    # gSDE's deterministic action is not the plain network's: such a model keeps SB3's predict.
    import gymnasium as gym
    from stable_baselines3 import PPO

    env = gym.make("LatticeWeld/CornerTurn-v2")
    model = PPO("MlpPolicy", env, use_sde=True, n_steps=8, batch_size=8, device="cpu")
    assert policies.deterministic_network(model) is None
    policy = policies.LearnedPolicy(model=model)
    shape = (policies.INFERENCE_CHUNK, model.observation_space.shape[0])
    x = np.random.default_rng(0).normal(size=shape).astype(np.float32)
    np.testing.assert_array_equal(
        policy.deterministic_action(x), np.clip(model.predict(x, deterministic=True)[0], -1.0, 1.0)
    )


def test_jobs_and_ray_are_refused_together_and_jobs_must_be_positive(capsys):
    for argv in (["--jobs", "2", "--ray"], ["--jobs", "0"]):
        with pytest.raises(SystemExit) as stop:
            benchmark.main(argv)
        assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "--jobs and --ray are exclusive" in err and "0 is out of range" in err


def test_training_env_sets_side_by_side_act_as_one_batched_env():
    # Two sets with the same options are the single batched env of their total size, step
    # for step: env i gets seed + i, actions and results keep their order, and the
    # curriculum's set_attr reaches the envs it names across the sets.
    from latticeweld.sb3 import LatticeWeldVecEnv

    options = {"action_mode": "computed_torque", "max_episode_steps": 40}
    whole = LatticeWeldVecEnv("LatticeWeld/CornerTurn-v3", num_envs=6, **options)
    sides = train.training_envs("LatticeWeld/CornerTurn-v3", 6, options, [{"share": 0.5, "env_kwargs": {}}])
    assert sides.num_envs == 6 and [p.num_envs for p in sides.parts] == [3, 3]
    for venv in (whole, sides):
        venv.seed(11)
        venv.set_attr("start_rotation", 0.2, indices=[1, 4])
    np.testing.assert_array_equal(sides.reset(), whole.reset())
    assert sides.get_attr("start_rotation") == whole.get_attr("start_rotation")
    rng = np.random.default_rng(0)
    for _ in range(60):  # through the 40-step limit: autoresets included
        action = rng.uniform(-1, 1, (6, 3)).astype(np.float32)
        whole.step_async(action)
        sides.step_async(action)
        (o1, r1, d1, i1), (o2, r2, d2, i2) = whole.step_wait(), sides.step_wait()
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        np.testing.assert_array_equal(d1, d2)
        assert [sorted(i) for i in i1] == [sorted(i) for i in i2]


def test_a_training_env_set_gets_its_own_construction_options_and_bad_sets_are_refused():
    sets = [{"share": 0.25, "env_kwargs": {"control_dt": 0.01}}]
    venv = train.training_envs("LatticeWeld/CornerTurn-v3", 8, {}, sets)
    assert [p._core.env_spec.control_dt for p in venv.parts] == [0.1, 0.01]
    assert [p.num_envs for p in venv.parts] == [6, 2]
    for bad in (
        [{"share": 0.01, "env_kwargs": {}}],
        [{"share": 1.0, "env_kwargs": {}}],
        [{"env_kwargs": {}}],
    ):
        with pytest.raises(ValueError, match="train_env_sets"):
            train.training_envs("LatticeWeld/CornerTurn-v3", 8, {}, bad)


def test_validation_covers_each_training_env_set_on_its_share_of_the_seeds():
    scenario = {"v_ref_range": (0.004, 0.012)}
    sets = [{"share": 0.25, "env_kwargs": {"control_dt": 0.01, "max_episode_steps": 15000}}]
    blocks = train.validation_blocks(scenario, 100, sets)
    assert blocks == [
        (scenario, 75, 0),
        ({**scenario, "control_dt": 0.01, "max_episode_steps": 15000}, 25, 75),
    ]
    assert train.validation_blocks(scenario, 100) == [(scenario, 100, 0)]


#: A short run's section of each fine-tuning config: one env per 0.1 share of its env sets.
_SHORT_RUN = {
    "ppo_from_dagger": {"n_envs": 10, "n_steps": 128, "batch_size": 640},
    "sac_from_dagger": {"n_envs": 10},
}


def _fine_tune_config(tmp_path, agent="ppo_from_dagger", **latticeweld):
    import yaml

    config = yaml.safe_load((common.CONFIGS / f"{agent}.yml").read_text())
    env_id = common.agent_env(agent)
    config[env_id].update(_SHORT_RUN[agent])
    config["latticeweld"][env_id].update(latticeweld)
    path = tmp_path / f"{agent}.yml"
    path.write_text(yaml.safe_dump(config))
    return path


@pytest.mark.parametrize("agent", ["ppo_from_dagger", "sac_from_dagger"])
def test_the_fine_tuning_configs_distribution_is_its_initial_policys(agent):
    # RL Zoo's YAML spells it out; it must be agents.imitate's as_built_disturbed, with the
    # same shares of envs in the same sets: the draws dagger_mpc was trained on (its
    # as_built_disturbed_handover adds a set of rolling starts).
    from agents import imitate

    cfg = common.load_config(agent)
    options, sets = imitate.DISTRIBUTIONS["as_built_disturbed"]
    drawn = {k: tuple(v) if isinstance(v, list) else v for k, v in cfg["env_kwargs"].items()}
    assert drawn == {"action_mode": "computed_torque", **options}
    configured = [(x["share"], x["env_kwargs"]) for x in cfg["train_env_sets"]]
    rest = 1.0 - sum(share for share, _ in configured)
    assert sorted(map(repr, [(round(rest, 6), {}), *configured])) == sorted(map(repr, sets))
    trained_on = policies.load_policy("dagger_mpc").meta["config"]["distribution"]
    assert imitate.DISTRIBUTIONS[trained_on][0] == options


def test_the_training_observation_is_the_one_the_policy_reads_when_it_acts():
    # The observed VecEnv against a twin batched env read by dagger_mpc's own predictor (its
    # LearnedPolicy path) on the same seeds and actions: bit-identical observations, with
    # episodes ending and restarting inside the steps; each ended episode's last observation
    # (terminal_observation) against a one-env predictor fed that episode alone.
    from latticeweld.sb3 import LatticeWeldVecEnv

    init = train.load_init_policy("dagger_mpc", "LatticeWeld/CornerTurn-v3")
    observer = init.observer.settings
    options = {
        "action_mode": "computed_torque",
        "max_episode_steps": 25,
        "noise_range": (0.0, 1.0),
        "v_ref_range": (0.004, 0.012),
        "measurement_delay": 1,
    }
    observed = train.training_envs("LatticeWeld/CornerTurn-v3", 3, options, None, observer)
    twin = LatticeWeldVecEnv("LatticeWeld/CornerTurn-v3", num_envs=3, **options)
    observed.seed(7)
    twin.seed(7)
    init.bind(twin)
    seen, raw = observed.reset(), twin.reset()
    start = np.ones(3, bool)
    episodes: list[list] = [[(raw[i], None)] for i in range(3)]
    ended = 0
    for _ in range(60):
        expected = init.observer.features(raw, start)
        np.testing.assert_array_equal(seen, expected)
        action = init.deterministic_action(expected)
        init.observer.push(action)
        seen, _, done, infos = observed.step(action)
        raw, _, done_twin, infos_twin = twin.step(action)
        np.testing.assert_array_equal(done, done_twin)
        for i in range(3):
            if done[i]:
                ended += 1
                alone = init.observer.settings.predictor(twin)
                steps = [*episodes[i][1:], (infos_twin[i]["terminal_observation"], None)]
                last = alone.features(episodes[i][0][0][None], np.ones(1, bool))
                for (obs, _), (_, act) in zip(steps, episodes[i][1:] + [(None, action[i])], strict=True):
                    alone.push(act[None])
                    last = alone.features(np.asarray(obs, np.float32)[None], None)
                np.testing.assert_array_equal(infos[i]["terminal_observation"], last[0])
                episodes[i] = [(raw[i], None)]
            else:
                episodes[i].append((raw[i], action[i]))
        start = done_twin
    assert ended >= 6  # two ends per env at 25 steps


def test_a_fine_tuning_starts_as_its_initial_policy_and_acts_through_its_observer(tmp_path):
    # Held by the critic warm-up for the whole short run, the selected checkpoint is
    # dagger_mpc itself: on the same seeded episodes (the robot as built, its delay predicted
    # over) it welds exactly as dagger_mpc does.
    path = _fine_tune_config(tmp_path, eval_freq=1280, eval_episodes=10, critic_warmup_steps=100_000)
    out = train.train(
        "ppo_from_dagger", timesteps=2560, out=tmp_path / "run", progress_bar=False, config=path
    )
    meta = json.loads((common.run_files(out, common.IMITATION_ENV)[1] / "meta.json").read_text())
    assert meta["config"]["wheel_speed_filter"] == 0.25 and meta["config"]["estimated_pose"] is True
    tuned, shipped = policies.load_policy(str(out)), policies.load_policy("dagger_mpc")
    for policy in (tuned, shipped):
        assert policy.observer is not None and policy.observer.estimated_pose
    rows = [
        [
            {k: v for k, v in r.items() if k != "policy"}
            for r in evaluate.evaluate(p, "realistic", 3, common.IMITATION_ENV)
        ]
        for p in (tuned, shipped)
    ]
    assert rows[0] == rows[1]
    assert {r["completed"] for r in rows[0]} == {True}


@pytest.mark.parametrize(
    ("update", "message"),
    [
        ({"init_policy": "nowhere"}, r"init_policy = 'nowhere': valid values are \['dagger_mpc'"),
        ({"init_policy": 3}, r"init_policy = 3: valid values"),
        ({"zero_init_actor": True}, r"zero_init_actor = True: the actor starts as the init_policy"),
    ],
)
def test_a_fine_tuning_refuses_what_it_cannot_start_from(tmp_path, update, message):
    path = _fine_tune_config(tmp_path, **update)
    with pytest.raises(ValueError, match=message):
        train.train("ppo_from_dagger", timesteps=256, out=tmp_path / "run", progress_bar=False, config=path)


def test_a_fine_tuning_refuses_a_network_other_than_its_initial_policys(tmp_path):
    import yaml

    path = _fine_tune_config(tmp_path)
    config = yaml.safe_load(path.read_text())
    config[common.IMITATION_ENV]["policy_kwargs"]["net_arch"] = [64, 64]
    path.write_text(yaml.safe_dump(config))
    with pytest.raises(
        ValueError, match=r"policy_kwargs \['net_arch'\]: the init_policy's are \{net_arch: \[256, 256\]\}"
    ):
        train.train("ppo_from_dagger", timesteps=256, out=tmp_path / "run", progress_bar=False, config=path)


def test_a_sac_actor_warm_started_from_a_ppo_policy_acts_as_it_does():
    # SAC squashes its mean through tanh; the clipped-mean actor undoes that inside the box,
    # so dagger_mpc's layers copied in give its actions, the clipped ones at ±1 included.
    import gymnasium as gym
    import torch
    from stable_baselines3 import SAC

    from agents import warm_start
    from agents.clipped_mean_sac import ClippedMeanSACPolicy

    init = warm_start.load_init_policy("dagger_mpc", common.IMITATION_ENV)
    kwargs = warm_start.init_policy_kwargs(init, "sac", {"log_std_init": -6.2})

    class Spaces(gym.Env):  # the spaces as the init policy reads and acts (its observer's)
        observation_space = init.model.observation_space
        action_space = init.model.action_space

    model = SAC(ClippedMeanSACPolicy, Spaces(), device="cpu", seed=0, policy_kwargs=kwargs)
    warm_start.warm_start_actor(model, init, -6.2)
    z = np.random.default_rng(1).normal(scale=2.0, size=(512, init.model.observation_space.shape[0]))
    z = z.astype(np.float32)
    src = init.model.policy
    with torch.no_grad():
        expected = src.action_net(src.mlp_extractor.policy_net(torch.as_tensor(z))).clamp(-1, 1).numpy()
    acted = model.predict(z, deterministic=True)[0]
    assert np.abs(expected).max() == 1.0  # the batch reaches the clip
    np.testing.assert_allclose(acted, expected, atol=2e-6)
    std = model.actor.get_action_dist_params(torch.as_tensor(z))[1].exp()
    torch.testing.assert_close(std, torch.full_like(std, np.exp(-6.2)))


def test_a_sac_fine_tuning_starts_as_its_initial_policy_and_acts_through_its_observer(tmp_path):
    # Held by the critic warm-up, the selected SAC checkpoint is dagger_mpc: on the same seeded
    # episodes (the robot as built, its delay predicted over) it ends each weld as dagger_mpc
    # does, with the same quality to 2%: the squash's float32 rounding (the actions agree to
    # 2e-6, the test above) is all that differs, and the closed loop carries it.
    path = _fine_tune_config(
        tmp_path, "sac_from_dagger", eval_freq=1280, eval_episodes=10, critic_warmup_steps=100_000
    )
    out = train.train(
        "sac_from_dagger", timesteps=2560, out=tmp_path / "run", progress_bar=False, config=path
    )
    tuned, shipped = policies.load_policy(str(out)), policies.load_policy("dagger_mpc")
    assert tuned.meta["algo"] == "sac" and tuned.observer is not None and tuned.observer.estimated_pose
    rows = [evaluate.evaluate(p, "realistic", 3, common.IMITATION_ENV) for p in (tuned, shipped)]
    assert [r["termination_reason"] for r in rows[0]] == [r["termination_reason"] for r in rows[1]]
    for a, b in zip(*rows, strict=True):
        for key in ("seam_rms_mm", "vertex_seam_max_mm", "speed_rmse_mm_s", "duration_s"):
            assert a[key] == pytest.approx(b[key], rel=0.02), key


@pytest.mark.parametrize(
    ("section", "message"),
    [
        ({"policy": "CnnPolicy"}, r"policy = 'CnnPolicy': a SAC fine-tuning's valid value is 'MlpPolicy'"),
        (
            {"policy_kwargs": {"log_std_init": -6.2, "net_arch": {"pi": [64, 64], "qf": [64, 64]}}},
            r"net_arch = .*: the actor's layers are the init_policy's, \{pi: \[256, 256\]\}",
        ),
    ],
)
def test_a_sac_fine_tuning_refuses_another_network(tmp_path, section, message):
    import yaml

    path = _fine_tune_config(tmp_path, "sac_from_dagger")
    config = yaml.safe_load(path.read_text())
    config[common.IMITATION_ENV].update(section)
    path.write_text(yaml.safe_dump(config))
    with pytest.raises(ValueError, match=message):
        train.train("sac_from_dagger", timesteps=256, out=tmp_path / "run", progress_bar=False, config=path)


def _exploration_noise_module():
    import importlib.util

    path = common.ROOT.parent / "benchmarks" / "exploration_noise.py"
    spec = importlib.util.spec_from_file_location("exploration_noise", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_exploration_noise_of_zero_is_the_policy_and_noise_reaches_the_robot_and_its_observer():
    noisy = _exploration_noise_module().NoisyActions
    env = common.IMITATION_ENV
    plain = evaluate.evaluate("dagger_mpc", "nominal", 2, env)
    quiet = evaluate.evaluate(noisy(policies.load_policy("dagger_mpc"), 0.0), "nominal", 2, env)
    strip = lambda rows: [{k: v for k, v in r.items() if k != "policy"} for r in rows]  # noqa: E731
    assert strip(quiet) == strip(plain)
    # A large noise breaks the speed band soon after the start-up window, and the policy's
    # observer was told every noisy action it applied (its filtered wheel speeds follow them).
    policy = policies.load_policy("dagger_mpc")
    loud = noisy(policy, 0.05, seed=1)
    clean: list[np.ndarray] = []
    told: list[np.ndarray] = []
    act, push = policy.deterministic_action, policy.observer.push
    policy.deterministic_action = lambda x: (clean.append(act(x)), clean[-1])[1]
    policy.observer.push = lambda a: (told.append(np.array(a)), push(a))[1]
    rows = evaluate.evaluate(loud, "nominal", 2, env)
    assert {r["termination_reason"] for r in rows} == {"speed_out_of_band"}
    assert max(r["duration_s"] for r in rows) < 20.0
    applied = np.concatenate(told)
    offset = applied - np.concatenate(clean)
    assert np.all(np.abs(applied) <= 1.0)
    assert 0.04 < float(np.std(offset[np.abs(applied) < 1.0])) < 0.06


@pytest.mark.parametrize("name", ["mpc", "dagger_mpc"])
def test_an_observer_refuses_a_measurement_delay_drawn_per_episode(name):
    # Built for the construction delay, the MPC and dagger_mpc welded 0% of corners whose
    # delay of one period was drawn per episode (100% with it fixed): both now refuse, naming
    # the option; with the delay fixed they weld.
    options = {"measurement_delay_range": (1.0, 1.0)}
    with pytest.raises(ValueError, match=r"measurement_delay_range = \(1, 1\).*measurement_delay fixed"):
        evaluate.evaluate(name, options, 2, common.IMITATION_ENV)
    rows = evaluate.evaluate(name, {"measurement_delay": 1}, 2, common.IMITATION_ENV)
    assert all(r["acceptable_weld"] for r in rows)


def test_a_run_reads_through_the_predictor_its_config_names(tmp_path):
    # Without an init_policy the config's own wheel_speed_filter is applied, in training and
    # validation, and recorded, so the run acts through the same predictor.
    import yaml

    path = _fine_tune_config(tmp_path, eval_freq=1280, eval_episodes=10)
    config = yaml.safe_load(path.read_text())
    env_id = common.IMITATION_ENV
    del config["latticeweld"][env_id]["init_policy"]
    config["latticeweld"][env_id].update(wheel_speed_filter=0.5, estimated_pose=False, critic_warmup_steps=0)
    path.write_text(yaml.safe_dump(config))
    out = train.train(
        "ppo_from_dagger", timesteps=1280, out=tmp_path / "run", progress_bar=False, config=path
    )
    policy = policies.load_policy(str(out))
    assert policy.observer is not None and policy.observer.gain == 0.5 and not policy.observer.estimated_pose


@pytest.mark.parametrize(
    ("update", "message"),
    [
        ({"wheel_speed_filter": 0.5}, r"wheel_speed_filter = 0.5: the init_policy reads through 0.25"),
        ({"estimated_pose": False}, r"estimated_pose = False: the init_policy reads through True"),
        (
            {"init_policy": None, "wheel_speed_filter": 1.5},
            r"wheel_speed_filter = 1.5: valid values are numbers in \(0, 1\]",
        ),
        (
            {"init_policy": None, "estimated_pose": True},
            r"estimated_pose = True: it needs a wheel_speed_filter",
        ),
        (
            {"init_policy": None, "vertex_steps": True},
            r"vertex_steps = True: it needs a wheel_speed_filter",
        ),
        ({"vertex_steps": 1}, r"vertex_steps = 1: valid values are true and false"),
    ],
)
def test_a_runs_predictor_is_applied_exactly_or_refused(tmp_path, update, message):
    path = _fine_tune_config(tmp_path, **update)
    with pytest.raises(ValueError, match=message):
        train.train("ppo_from_dagger", timesteps=256, out=tmp_path / "run", progress_bar=False, config=path)


def test_a_residual_run_refuses_a_predictor():
    cfg = {**common.load_config("residual_mpc"), "wheel_speed_filter": 0.25}
    with pytest.raises(ValueError, match=r"wheel_speed_filter = 0.25 with residual = 'mpc'"):
        train.training_observer(cfg)
