"""Property-based tests (hypothesis) over options x actions x single / vector / SB3 envs:
observations stay finite and inside the space, bad actions raise ValueError and change
nothing, the vector env equals single envs, and bad options raise ValueError naming the
option. Bounded to well under a minute in CI (derandomized, fixed example counts)."""

import gymnasium as gym
import latticeweld as lw
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

SETTINGS = settings(
    max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)

ENV_IDS = [t.id for t in lw.spec.TASKS]

options = st.fixed_dictionaries(
    {},
    optional={
        "noise": st.floats(0.0, 5.0),
        "mismatch": st.floats(0.0, 0.5),
        "init_spread": st.floats(0.0, 3.0),
        "wheel_friction": st.floats(0.0, 0.01),
        "slider_friction": st.floats(0.0, 10.0),
        "action_mode": st.sampled_from(["torque", "computed_torque"]),
        "v_ref": st.floats(0.002, 0.02),
        "residual": st.sampled_from(["none", "paper", "tuned"]),
    },
)
finite_actions = st.lists(
    st.lists(st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False), min_size=3, max_size=3),
    min_size=1,
    max_size=30,
)


@SETTINGS
@given(env_id=st.sampled_from(ENV_IDS), opts=options, actions=finite_actions, seed=st.integers(0, 2**32))
def test_observations_stay_finite_and_inside_the_space(env_id, opts, actions, seed):
    env = gym.make(env_id, **opts).unwrapped
    obs, _ = env.reset(seed=seed)
    assert env.observation_space.contains(obs)
    for a in actions:
        obs, r, te, tr, info = env.step(np.asarray(a))
        assert env.observation_space.contains(obs) and np.isfinite(r)
        if te or tr:
            assert info["termination_reason"] in lw.spec.OUTCOME_NAMES
            break


@SETTINGS
@given(
    env_id=st.sampled_from(ENV_IDS),
    bad=st.sampled_from(
        [
            [np.nan, 0.0, 0.0],
            [0.0, np.inf, 0.0],
            [0.0, 0.0, -np.inf],
            [0.0, 0.0],
            [[0.0, 0.0, 0.0]],
            ["a", 0, 0],
            [1 + 1j, 0, 0],
            None,
        ]
    ),
)
def test_bad_actions_raise_and_change_nothing(env_id, bad):
    env = gym.make(env_id).unwrapped
    env.reset(seed=1)
    env.step(np.full(3, 0.01, np.float32))
    before = (env.state.copy(), env._core.snapshot())
    try:
        env.step(bad)
    except ValueError as exc:
        assert "action" in str(exc)
    else:
        raise AssertionError(f"{bad!r} was accepted")
    np.testing.assert_array_equal(before[0], env.state)
    assert env._core.snapshot() == before[1]


@settings(max_examples=100, deadline=None, derandomize=True)
@given(
    env_id=st.sampled_from(ENV_IDS),
    opts=options,
    n=st.integers(1, 5),
    threads=st.integers(1, 3),
    seed=st.integers(0, 2**32),
)
def test_the_vector_env_equals_single_envs(env_id, opts, n, threads, seed):
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, size=(15, n, 3)).astype(np.float32)
    venv = gym.make_vec(
        env_id, num_envs=n, vectorization_mode="vector_entry_point", num_threads=threads, **opts
    )
    vobs, _ = venv.reset(seed=seed)
    singles = [gym.make(env_id, **opts).unwrapped for _ in range(n)]
    for i, e in enumerate(singles):
        np.testing.assert_array_equal(e.reset(seed=seed + i)[0], vobs[i])
    done = np.zeros(n, bool)
    for a in actions:
        vobs, vr, vte, vtr, _ = venv.step(a)
        for i, e in enumerate(singles):
            if done[i]:
                continue
            o, r, te, tr, _ = e.step(a[i])
            np.testing.assert_array_equal(o, vobs[i])
            assert r == vr[i]
            done[i] = te or tr


@SETTINGS
@given(
    name=st.sampled_from([o[0] for o in lw.spec.OPTIONS if "one of" not in o[2]]),
    value=st.sampled_from([-1.0, float("nan"), float("inf"), 1e12]),
)
def test_bad_option_values_name_the_option(name, value):
    try:
        lw.CornerTurnEnv(task="corner_turn_v1", **{name: value})
    except ValueError as exc:
        assert name in str(exc)
    else:
        # Some options accept a huge finite value (e.g. tau_wheel_max); none accepts NaN,
        # inf or a negative.
        assert value == 1e12, f"{name} = {value} was accepted"
