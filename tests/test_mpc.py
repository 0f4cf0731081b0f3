"""The MPC policy and the acceptable-weld rule, from Python: SB3's predict, both variants,
settings errors, the tables the core exports, and the agents' MPC names."""

import pickle

import gymnasium as gym
import latticeweld as lw
import numpy as np
import pytest
from latticeweld import _core


def _episode(policy, env, seed=10_000):
    obs, _ = env.reset(seed=seed)
    start, done = True, False
    while not done:
        action, _ = policy.predict(obs, episode_start=np.array([start]))
        start = False
        obs, _, te, tr, info = env.step(action)
        done = te or tr
    return info["episode_metrics"]


@pytest.mark.parametrize("oracle", [False, True])
def test_the_mpc_welds_an_acceptable_corner_on_a_single_env(oracle):
    env = gym.make("LatticeWeld/CornerTurn-v2")
    policy = lw.MpcPolicy(env, oracle=oracle)
    m = _episode(policy, env)
    assert m["completed"] and m["acceptable_weld"], m
    assert m["vertex_seam_max_mm"] < 0.3 and m["speed_max_err_settled_mm_s"] < 0.75
    stats = policy.stats()
    assert stats["solves"][0] >= m["steps"] - 1 and stats["fallbacks"][0] == 0
    assert stats["solve_us"].size == stats["solves"][0] and np.all(stats["solve_us"] > 0)


def test_batched_predictions_match_single_ones():
    venv = gym.make_vec("LatticeWeld/CornerTurn-v2", num_envs=3, vectorization_mode="vector_entry_point")
    obs, _ = venv.reset(seed=5)
    batch, singles = lw.MpcPolicy(venv), [lw.MpcPolicy("LatticeWeld/CornerTurn-v2") for _ in range(3)]
    for _ in range(20):
        a, _ = batch.predict(obs)
        assert a.shape == (3, 3) and a.dtype == np.float32
        for i, p in enumerate(singles):
            np.testing.assert_array_equal(a[i], p.predict(obs[i])[0])
        obs, *_ = venv.step(a)


def test_settings_are_applied_or_refused_by_name():
    p = lw.MpcPolicy("LatticeWeld/CornerTurn-v2", settings={"w_speed": 1.5, "horizon_blocks": 12})
    p.predict(np.zeros(13, np.float32) + 0.1)
    assert p._batch is not None
    applied = p._batch.settings()
    assert applied["w_speed"] == 1.5 and applied["horizon_blocks"] == 12
    assert set(applied) == set(lw.spec.MPC_DEFAULTS)
    for bad, name in [
        ({"horizon_blocks": 0}, "horizon_blocks"),
        ({"w_normal": -1}, "w_normal"),
        ({"nope": 1}, "nope"),
    ]:
        with pytest.raises(ValueError, match=name):
            lw.MpcPolicy("LatticeWeld/CornerTurn-v2", settings=bad)
    with pytest.raises(ValueError, match="task"):
        lw.MpcPolicy("LatticeWeld/StraightSeam-v0")
    with pytest.raises(ValueError, match="env instance"):
        lw.MpcPolicy("LatticeWeld/CornerTurn-v2", oracle=True).predict(np.zeros(13, np.float32))
    with pytest.raises(ValueError, match="observation"):
        lw.MpcPolicy("LatticeWeld/CornerTurn-v2").predict(np.full(13, np.nan, np.float32))


def test_the_tolerance_rule_and_tables_come_from_the_core():
    tol = lw.spec.WELD_TOLERANCES
    assert tol == {"seam_mm": 1.5, "speed_band": 0.1, "startup_window_s": 5.0}
    assert _core.acceptable_weld(True, 1.5, 0.75, 0.0075)
    assert not _core.acceptable_weld(True, 1.6, 0.1, 0.0075)
    assert not _core.acceptable_weld(True, 0.1, 0.8, 0.0075)
    assert _core.acceptable_weld(True, 1.6, 0.1, 0.0075, seam_mm=2.0)
    assert not _core.acceptable_weld(False, 0.1, 0.1, 0.0075)
    with pytest.raises(ValueError, match="seam_mm"):
        _core.acceptable_weld(True, 0.1, 0.1, 0.0075, seam_mm=0.0)
    assert _core.apex_bound_mm("corner_turn_v2") == pytest.approx(0.087890625)
    assert _core.apex_bound_mm("corner_turn_v2", v_ref=0.015) == pytest.approx(4 * 0.087890625)
    assert "``w_speed``" in lw.spec.mpc_settings_table() and "``seam_mm``" in lw.spec.tolerances_table()


def test_the_tuned_band_variant_is_an_analytic_policy():
    env = gym.make("LatticeWeld/CornerTurn-v2")
    m = _episode(lw.AnalyticPolicy("tuned_band", env), env)
    assert m["completed"]
    with pytest.raises(ValueError, match="tuned_band"):
        lw.AnalyticPolicy("tuned_fast", env)  # type: ignore[arg-type]


agents = pytest.importorskip("agents.evaluate")
policies = pytest.importorskip("agents.policies")


def test_agents_name_the_mpc_and_its_settings():
    assert policies.parse_mpc("mpc") == (False, {})
    assert policies.parse_mpc("mpc_oracle:w_speed=2,horizon_blocks=20") == (
        True,
        {"w_speed": 2.0, "horizon_blocks": 20.0},
    )
    assert policies.parse_mpc("tuned") is None
    with pytest.raises(ValueError, match="w_speed"):
        policies.parse_mpc("mpc:w_speed")
    with pytest.raises(ValueError, match="w_speed"):
        policies.load_policy("mpc:w_speed=-1")
    rows = agents.evaluate("mpc", "nominal", episodes=2)
    assert all(r["acceptable_weld"] and r["mpc_solves"] > 600 and r["mpc_fallbacks"] == 0 for r in rows)
    s = agents.summarize(rows)
    assert s["acceptable_rate"] == 1.0 and s["mpc_solves"] == sum(r["mpc_solves"] for r in rows)
    # Re-scored under a stricter band, by the core's rule.
    agents.apply_tolerance(rows, seam_mm=1.5, speed_band=1e-3)
    assert not any(r["acceptable_weld"] for r in rows)


def test_the_cell_mpc_skill_knows_the_robot_as_built():
    # What the robot knows of itself (its delay, actuator lag and encoders), given to the
    # cell, reaches the MPC corner skill's own CornerTurn config; what it does not know
    # (the episode's perturbations) does not.
    realism = {"measurement_delay": 1, "actuator_lag_range": (0.0, 0.01), "encoder_counts": 20000}
    vectorization = {"num_envs": 2, "vectorization_mode": "vector_entry_point"}
    env = gym.make_vec("LatticeWeld/LatticeCell-v0", **vectorization, noise=0.5, **realism)
    hybrid = policies.load_policy("hybrid_mpc", "LatticeWeld/LatticeCell-v0").bind(env)
    config = hybrid._mpc.config
    assert {k: config[k] for k in realism} == realism and "noise" not in config


def test_the_cell_learned_skill_reads_the_cell_through_its_own_observer():
    from types import SimpleNamespace

    from agents.cell_benchmark import CELLS

    # Its observer takes the cell's CornerTurn config, like the MPC skill's; past the channels
    # the cell shares it sees what CornerTurn-v3 shows: no corner counted, not turning, x0.
    realism = {"measurement_delay": 1, "encoder_counts": 20000}
    env = gym.make_vec(
        "LatticeWeld/LatticeCell-v0",
        num_envs=2,
        vectorization_mode="vector_entry_point",
        action_mode="computed_torque",
        turn_offset=0.24,
        **realism,
    )
    hybrid = policies.load_policy("hybrid_dagger", "LatticeWeld/LatticeCell-v0").bind(env)
    assert hybrid._observer is not None and hybrid._observer._task == "corner_turn_v3"
    assert {k: hybrid._observer._config[k] for k in realism} == realism
    np.testing.assert_allclose(hybrid._skill_tail, [0.0, 0.0, 2.4], rtol=1e-6)  # x0 in 0.1 m
    # One nominal cell: four corners, each inside the seam tolerance.
    (row,) = agents.evaluate("hybrid_dagger", CELLS, 1, "LatticeWeld/LatticeCell-v0", sections=True)
    assert row["completed"] and row["corners_done"] == 4
    corners = [s for s in row["sections"] if s["section"].startswith("corner")]
    assert len(corners) == 4 and max(s["seam_max_mm"] for s in corners) < 1.5
    with pytest.raises(ValueError, match="one with a History cannot act in the cell"):
        memory = SimpleNamespace(observer=object(), history=SimpleNamespace(depth=2), env_kwargs={})
        policies.HybridCellPolicy(memory)


def test_a_learned_skills_actions_on_the_turning_rows_alone_are_its_actions_on_all_rows():
    # The hybrid runs its learned skill on the turning envs only; a row's action must not
    # depend on the rows beside it, at any batch size and torch thread count.
    import torch

    skill = policies.load_policy("dagger_mpc", "LatticeWeld/CornerTurn-v3")
    rng = np.random.default_rng(3)
    x = rng.normal(size=(130, skill.model.observation_space.shape[0])).astype(np.float32)
    every = skill.deterministic_action(x)
    for turning in (rng.random(130) < 0.2, np.arange(130) == 129, np.ones(130, bool)):
        np.testing.assert_array_equal(skill.deterministic_action(x[turning]), every[turning])
    threads = torch.get_num_threads()
    with policies.one_torch_thread():
        assert torch.get_num_threads() == 1
        np.testing.assert_array_equal(skill.deterministic_action(x), every)
    assert torch.get_num_threads() == threads


def test_a_hybrid_takes_any_corner_skill_by_name():
    # hybrid:<skill> is the named hybrid when the skill is the same: the same actions in a cell.
    env = gym.make_vec("LatticeWeld/LatticeCell-v0", num_envs=2, vectorization_mode="vector_entry_point")
    named = policies.load_policy("hybrid_mpc", "LatticeWeld/LatticeCell-v0").bind(env)
    generic = policies.load_policy("hybrid:mpc", "LatticeWeld/LatticeCell-v0").bind(env)
    obs, _ = env.reset(seed=4)
    start, turned = np.ones(2, bool), 0
    turning = lw.spec.OBS_CHANNEL_INDEX["turning"]
    while turned < 20:  # into the first corner, where the skill acts
        a, _ = named.predict(obs, episode_start=start)
        b, _ = generic.predict(obs, episode_start=start)
        np.testing.assert_array_equal(a, b)
        turned += int(obs[0, turning] > 0.5)
        obs, _, te, tr, _ = env.step(a)
        start = te | tr
    with pytest.raises(FileNotFoundError, match="no trained model at no_such_run"):
        policies.load_policy("hybrid:no_such_run", "LatticeWeld/LatticeCell-v0")
    # A residual skill needs its controller inside its env, which the cell env has not.
    with pytest.raises(ValueError, match="invalid corner skill: one trained as a residual"):
        policies.load_policy("hybrid:residual_mpc", "LatticeWeld/LatticeCell-v0")
    # A skill that acts once per action period cannot take over a cell's every control step.
    from types import SimpleNamespace

    with pytest.raises(ValueError, match="invalid corner skill: one trained with action_period = 0.1"):
        policies.HybridCellPolicy(SimpleNamespace(env_kwargs={"action_period": 0.1}))


_AS_BUILT = {"measurement_delay": 1, "actuator_lag": 0.01, "encoder_counts": 20000}


def _handover(record: bool, seed: int, steps_tuned: int) -> float:
    """The tuned controller drives the first steps while the measured MPC watches (told the
    applied actions or not), then the MPC drives: its peak seam error after the handover (mm)."""
    env = gym.make("LatticeWeld/CornerTurn-v3", action_mode="computed_torque", **_AS_BUILT).unwrapped
    mpc, tuned = lw.MpcPolicy(env), lw.TunedPolicy(env)
    obs, _ = env.reset(seed=seed)
    peak, k, done = 0.0, 0, False
    while not done:
        start = np.array([k == 0])
        action, _ = mpc.predict(obs, episode_start=start)
        if k < steps_tuned:
            action, _ = tuned.predict(obs, episode_start=start)
            if record:
                mpc.record_applied(action)
        obs, _, te, tr, info = env.step(action)
        k, done = k + 1, te or tr
        if k > steps_tuned + 2:
            peak = max(peak, abs(info["seam_error_mm"]))
    assert info["episode_metrics"]["completed"]
    return peak


def test_the_measured_mpc_told_the_applied_actions_takes_over_cleanly():
    # On the robot as built (a delay and an actuator lag), the MPC's observer predicts with
    # the commands applied; told another controller's, it hands over with a smaller seam error.
    told, untold = [], []
    for seed in (100, 101, 102):
        for steps_tuned in (10, 30):
            told.append(_handover(True, seed, steps_tuned))
            untold.append(_handover(False, seed, steps_tuned))
    assert sum(told) < 0.8 * sum(untold), (told, untold)
    assert max(told) < max(untold), (told, untold)


def test_recording_its_own_actions_changes_nothing_and_bad_records_are_refused():
    def actions(record: bool) -> np.ndarray:
        venv = lw.CornerTurnVectorEnv(
            num_envs=2, task="corner_turn_v3", action_mode="computed_torque", **_AS_BUILT
        )
        mpc = lw.MpcPolicy(venv)
        obs, _ = venv.reset(seed=7)
        out = []
        for _ in range(40):
            a, _ = mpc.predict(obs)
            if record:
                mpc.record_applied(a)
            out.append(a)
            obs, *_ = venv.step(a)
        return np.array(out)

    np.testing.assert_array_equal(actions(True), actions(False))

    venv = lw.CornerTurnVectorEnv(num_envs=2, task="corner_turn_v3", action_mode="computed_torque")
    mpc = lw.MpcPolicy(venv)
    with pytest.raises(RuntimeError, match="call predict first"):
        mpc.record_applied(np.zeros((2, 3), np.float32))
    obs, _ = venv.reset(seed=7)
    a, _ = mpc.predict(obs)
    with pytest.raises(ValueError, match=r"actions.*\(2, 3\)"):
        mpc.record_applied(np.zeros((3, 3), np.float32))
    bad = np.zeros((2, 3), np.float32)
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"actions\[1, 2\].*finite"):
        mpc.record_applied(bad)
    # Refused records leave the policy as it was: the same next action as an untouched twin.
    twin = lw.MpcPolicy(venv)
    twin.predict(obs)
    obs2, *_ = venv.step(a)
    np.testing.assert_array_equal(mpc.predict(obs2)[0], twin.predict(obs2)[0])
    with pytest.raises(ValueError, match="mpc_oracle"):
        lw.MpcPolicy(venv, oracle=True).record_applied(a)
    torque = lw.CornerTurnVectorEnv(num_envs=2, task="corner_turn_v3")
    mpc_t = lw.MpcPolicy(torque)
    mpc_t.predict(torque.reset(seed=1)[0])
    with pytest.raises(ValueError, match="computed_torque"):
        mpc_t.record_applied(np.zeros((2, 3), np.float32))


def test_a_residual_mpc_env_with_a_zero_policy_is_the_mpc_on_a_plain_env():
    # A second formulation: the MPC outside the env (lw.MpcPolicy on a plain batch) against
    # the MPC inside it (residual="mpc"), on a noisy robot with a delay; 1 and 2 threads.
    options = dict(task="corner_turn_v3", action_mode="computed_torque", noise=1.0, measurement_delay=1)
    plain = lw.CornerTurnVectorEnv(num_envs=4, num_threads=1, **options)
    mpc = lw.MpcPolicy(plain)
    obs, _ = plain.reset(seed=7)
    start = np.ones(4, bool)
    reference = []
    for _ in range(250):
        action, _ = mpc.predict(obs, episode_start=start)
        obs, _, te, tr, _ = plain.step(action)
        start = te | tr
        reference.append(obs.copy())
    for threads in (1, 2):
        residual = lw.CornerTurnVectorEnv(num_envs=4, num_threads=threads, residual="mpc", **options)
        got, _ = residual.reset(seed=7)
        for k in range(250):
            got, _, _, _, info = residual.step(np.zeros((4, 3), np.float32))
            assert np.array_equal(got, reference[k]), (threads, k)
        assert np.array_equal(info["applied_action"], action)


def test_a_residual_mpc_env_refuses_torque_actions_by_name_and_pickles_mid_episode():
    with pytest.raises(ValueError, match="residual.*computed_torque"):
        lw.CornerTurnEnv(residual="mpc")
    env = lw.CornerTurnEnv(residual="mpc", action_mode="computed_torque", noise=0.5)
    env.reset(seed=3)
    push = np.array([0.1, -0.05, 0.2], np.float32)
    for _ in range(120):
        env.step(push)
    clone = pickle.loads(pickle.dumps(env))
    for _ in range(60):
        a = env.step(-push)[0]
        assert np.array_equal(clone.step(-push)[0], a)
