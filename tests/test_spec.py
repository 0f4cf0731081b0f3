"""The data model is declared once, in Rust: the Python side, the envs' info and docs agree with it."""

import gymnasium as gym
import latticeweld as lw
import numpy as np
import pytest
from latticeweld import spec


def test_every_registered_task_comes_from_the_core_table():
    ids = {t.id for t in spec.TASKS}
    assert {
        "LatticeWeld/CornerTurn-v0",
        "LatticeWeld/CornerTurn-v1",
        "LatticeWeld/CornerTurn-v2",
        "LatticeWeld/StraightSeam-v0",
        "LatticeWeld/LatticeCell-v0",
    } <= ids
    for t in spec.TASKS:
        s = gym.spec(t.id)
        assert s.max_episode_steps == t.max_episode_steps and s.kwargs["task"] == t.name
        env = gym.make(t.id).unwrapped
        assert env.observation_space.shape == (t.obs_dim,)
        assert env._core.env_spec.env_id == t.id


@pytest.mark.parametrize("env_id", [t.id for t in spec.TASKS])
def test_info_and_metrics_keys_are_the_core_tables(env_id):
    env = gym.make(env_id).unwrapped
    obs, info = env.reset(seed=0)
    assert tuple(info) == spec.STEP_INFO_KEYS
    done = False
    policy = lw.TunedPolicy(env)
    while not done:
        obs, _, te, tr, info = env.step(policy.predict(obs)[0])
        done = te or tr
    assert info["termination_reason"] == "success"
    assert set(info["episode_metrics"]) == set(spec.METRIC_NAMES) | {"termination_reason"}
    assert spec.OUTCOME_NAMES[info["termination_code"]] == info["termination_reason"]


def test_vector_env_reports_the_same_keys_and_reasons():
    venv = gym.make_vec("LatticeWeld/CornerTurn-v1", num_envs=3, vectorization_mode="vector_entry_point")
    obs, info = venv.reset(seed=0)
    assert set(spec.STEP_INFO_KEYS) <= set(info)
    obs, _, te, tr, info = venv.step(np.full((3, 3), 1.0, np.float32))
    while not (te | tr).any():
        obs, _, te, tr, info = venv.step(np.full((3, 3), 1.0, np.float32))
    assert set(info["episode_metrics"]) >= set(spec.METRIC_NAMES)
    for i in np.flatnonzero(te | tr):
        assert info["termination_reason"][i] == spec.OUTCOME_NAMES[info["termination_code"][i]]


@pytest.mark.parametrize("task", spec.TASKS, ids=lambda t: t.name)
def test_docstrings_list_every_option_channel_metric_and_outcome(task):
    doc = getattr(lw, task.env_class).__doc__
    for section in (
        "## Description",
        "## Action Space",
        "## Observation Space",
        "## Rewards",
        "## Starting State",
        "## Episode End",
        "## Arguments",
        "## Version History",
    ):
        assert section in doc
    for name, *_ in spec.OPTIONS:
        assert f"``{name}``" in doc, name
    for name, *_ in spec.OBS_CHANNELS[: task.obs_dim]:
        assert f"``{name}``" in doc, name
    for name in spec.METRIC_NAMES:
        assert f"``{name}``" in doc, name
    for name in spec.OUTCOME_NAMES:
        assert f"``{name}``" in doc, name


def test_env_spec_scales_decode_observations():
    env = gym.make("LatticeWeld/CornerTurn-v1").unwrapped
    obs, _ = env.reset(seed=3)
    m = env.measured(obs)
    assert list(m) == [c[0] for c in spec.OBS_CHANNELS[: env.observation_space.shape[0]]]
    assert abs(m["x_s"] - 0.08) < 0.002 and abs(m["v_ref"] - 0.0075) < 1e-9
    assert env.options["turn_point_tolerance"] == 0.02 and env.options["residual"] == "none"


def test_the_types_module_is_generated_from_the_current_core_tables(monkeypatch, capsys):
    from latticeweld import _core, _typegen

    assert _typegen.main(["--check"]) == 0, "run python -m latticeweld._typegen"
    # A table the file does not follow fails the check, naming the command.
    monkeypatch.setattr(_core, "VARIANTS", [*_core.VARIANTS, "lqr"])
    assert '"lqr"' in _typegen.render()
    assert _typegen.main(["--check"]) == 1
    assert "python -m latticeweld._typegen" in capsys.readouterr().err


def test_the_literal_types_list_the_core_names():
    from typing import get_args

    from latticeweld import types

    assert set(get_args(types.TaskName)) == set(spec.TASK_BY_NAME)
    assert get_args(types.TerminationReason) == spec.OUTCOME_NAMES
    options = {name: valid for name, _, valid, *_ in spec.OPTIONS}
    for name, literal in (
        ("action_mode", types.ActionMode),
        ("residual", types.Residual),
        ("sampling", types.Sampling),
    ):
        assert options[name] == "one of " + ", ".join(f"'{v}'" for v in get_args(literal))
    assert set(types.EpisodeMetrics.__annotations__) == set(spec.METRIC_NAMES) | {"termination_reason"}
    assert tuple(types.StepInfo.__annotations__) == spec.STEP_INFO_KEYS


def test_defaults_follow_the_latest_version_of_each_family():
    assert spec.LATEST_CORNER_ID == "LatticeWeld/CornerTurn-v3"
    env = lw.CornerTurnEnv()
    assert env.unwrapped._task == spec.LATEST_BY_KIND["corner_turn"].name == "corner_turn_v3"
    assert lw.CornerTurnVectorEnv(num_envs=1)._task == "corner_turn_v3"
    assert lw.LatticeCellEnv()._task == "lattice_cell" and lw.StraightSeamEnv()._task == "straight_seam"
    obs, _ = env.reset(seed=0)
    for policy in (lw.PaperPolicy(), lw.TunedPolicy(), lw.MpcPolicy()):
        action, _ = policy.predict(obs)
        assert action.shape == (3,)
    # An observation of another version is named as such.
    old, _ = lw.CornerTurnEnv(task="corner_turn_v2").reset(seed=0)
    with pytest.raises(ValueError, match=r"13-channel observation is that of \['LatticeWeld/CornerTurn-v1'"):
        lw.PaperPolicy().predict(old)
