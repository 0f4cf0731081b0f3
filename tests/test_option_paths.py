"""Every per-episode option means the same on every path (hypothesis): set at construction,
through ``reset(options=...)``, through ``set_options``, through SB3's ``set_attr`` and SB3's
``set_options``, it gives bit-identical observations; or every path refuses it. Bounded to
about a minute (derandomized, fixed example count)."""

from __future__ import annotations

from typing import Any

import latticeweld as lw
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytest.importorskip("stable_baselines3")
from latticeweld.sb3 import LatticeWeldVecEnv  # noqa: E402

ENV_ID = "LatticeWeld/CornerTurn-v3"
SETTINGS = settings(
    max_examples=150, deadline=None, derandomize=True, suppress_health_check=list(HealthCheck)
)


def _pair(lo: float, hi: float):
    return st.tuples(st.floats(lo, hi), st.floats(lo, hi)).map(lambda p: (min(p), max(p)))


#: Values inside and (some) outside each per-episode option's valid range, on CornerTurn-v3.
VALUES: dict[str, Any] = {
    "max_episode_steps": st.integers(-2, 3000),
    "v_ref": st.floats(-0.001, 0.06),
    "v_ref_range": _pair(0.003, 0.012),
    "seam_lost_bound": st.floats(0.0, 0.09),
    "noise": st.floats(-0.5, 3.0),
    "noise_range": _pair(0.0, 2.0),
    "mismatch": st.floats(-0.1, 0.6),
    "mismatch_range": _pair(0.0, 0.3),
    "measurement_delay": st.integers(-1, 11),
    "actuator_lag": st.floats(0.0, 0.05),
    "encoder_counts": st.sampled_from([0.0, 500.0, 20000.0, -1.0, 1.5]),
    "wheel_friction": st.floats(0.0, 0.002),
    "slider_friction": st.floats(0.0, 5.0),
    "magnet_hold": st.floats(0.0, 50.0),
    "init_spread": st.floats(0.0, 3.5),
    "init_spread_range": _pair(0.0, 2.0),
    "turn_offset": st.floats(0.15, 0.27),
    "turn_offset_range": _pair(0.17, 0.26),
    "start_rotation": st.floats(0.0, 1.6),
    "start_speed": st.floats(-0.1, 1.6),
    "start_speed_range": _pair(0.0, 1.0),
    "turn_point_tolerance": st.floats(0.0, 0.05),
}
options = st.dictionaries(st.sampled_from(sorted(VALUES)), st.none(), min_size=1, max_size=4).flatmap(
    lambda keys: st.fixed_dictionaries({k: VALUES[k] for k in keys})
)

ACTIONS = np.array([[0.05, 0.06, 0.01], [0.1, 0.08, -0.02], [0.0, 0.02, 0.03]], np.float32)


def _trace(reset, step) -> list[np.ndarray]:
    """The observations of a reset and the actions' steps, up to the step that ends the
    episode (a wide start spread or a rolling start can end it within the trace)."""
    out = [reset()]
    for a in ACTIONS:
        obs, done = step(a)
        out.append(obs)
        if done:
            break
    return out


def _single_step(env, a):
    obs, _, terminated, truncated, _ = env.step(a)
    return obs, terminated or truncated


def _sb3_step(venv, a):
    obs, _, dones, infos = venv.step(a[None])
    # At an episode's end SB3 returns the next episode's first observation; the last one is kept.
    return (infos[0]["terminal_observation"], True) if dones[0] else (obs[0], False)


def _single(build: dict[str, Any], per_episode: dict[str, Any] | None, how: str, seed: int):
    env = lw.CornerTurnEnv(task="corner_turn_v3", **build)
    if how == "set_options" and per_episode:
        env.set_options(**per_episode)
        per_episode = None
    return _trace(lambda: env.reset(seed=seed, options=per_episode)[0], lambda a: _single_step(env, a))


def _sb3(opts: dict[str, Any], how: str, seed: int):
    venv = LatticeWeldVecEnv(ENV_ID, num_envs=1, num_threads=1)
    if how == "set_attr":
        for k, v in opts.items():
            venv.set_attr(k, v)
    else:
        venv.set_options(opts)
    venv.seed(seed)
    return _trace(lambda: venv.reset()[0], lambda a: _sb3_step(venv, a))


def _outcome(run):
    try:
        return run()
    except ValueError as e:
        return ("refused", str(e).split(":")[0])


@SETTINGS
@given(opts=options, seed=st.integers(0, 2**31))
def test_every_path_gives_the_same_observations_or_every_path_refuses(opts, seed):
    runs = {
        "construction": lambda: _single(opts, None, "", seed),
        "reset(options)": lambda: _single({}, opts, "", seed),
        "set_options": lambda: _single({}, opts, "set_options", seed),
        "sb3 set_attr": lambda: _sb3(opts, "set_attr", seed),
        "sb3 set_options": lambda: _sb3(opts, "set_options", seed),
    }
    results = {name: _outcome(run) for name, run in runs.items()}
    refused = {n for n, r in results.items() if isinstance(r, tuple)}
    if refused:
        # An SB3 set_attr applies one key at a time, so a pair that is only valid together
        # may be refused there alone; every other path agrees.
        assert refused >= set(runs) - {"sb3 set_attr"}, results
        return
    reference = results["construction"]
    for name, trace in results.items():
        for k, (a, b) in enumerate(zip(reference, trace, strict=True)):
            assert a.tobytes() == b.tobytes(), f"{name} differs from construction at step {k}: {opts}"
