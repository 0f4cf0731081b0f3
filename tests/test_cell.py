"""LatticeCell-v0 from Python: the whole cell welded by the tuned supervisor, per-section
metrics, the vector env bit-identical to single envs, bad options refused, rendering."""

import gymnasium as gym
import latticeweld as lw
import numpy as np
import pytest

ENV_ID = "LatticeWeld/LatticeCell-v0"


def weld(env, policy, seed):
    obs, _ = env.reset(seed=seed)
    policy.reset()
    while True:
        action, _ = policy.predict(obs)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return info


def test_the_tuned_supervisor_welds_randomised_cells():
    env = gym.make(ENV_ID, cell_width_range=(0.8, 1.2), cell_length_range=(1.0, 1.3))
    policy = lw.TunedPolicy(env)
    sizes = set()
    for seed in range(3):
        info = weld(env, policy, seed)
        m = info["episode_metrics"]
        assert info["termination_reason"] == "success" and m["corners_done"] == 4, m
        assert m["closure_gap_mm"] == 0.0 and m["seam_rms_mm"] < 1.0
        sections = info["section_metrics"]
        assert [s["section"] for s in sections[:3]] == ["straight 1", "corner 1", "straight 2"]
        assert len(sections) == 9 and all(s["time_s"] > 0 for s in sections)
        sizes.add(env.unwrapped.cell)
    assert len(sizes) == 3  # the sizes are drawn per episode


def test_the_papers_supervisor_fails_at_the_first_handover():
    env = gym.make(ENV_ID)
    info = weld(env, lw.PaperPolicy(env), 0)
    assert info["termination_reason"] == "seam_lost" and info["episode_metrics"]["corners_done"] == 1


def test_the_observation_carries_the_robots_own_corner_count():
    env = gym.make(ENV_ID)
    policy = lw.TunedPolicy(env)
    obs, _ = env.reset(seed=1)
    names = [c[0] for c in lw.spec.OBS_CHANNELS[: env.observation_space.shape[0]]]
    count, turning = names.index("corner_count"), names.index("turning")
    seen = []
    for _ in range(2700):  # past the second corner (about 250 s)
        action, _ = policy.predict(obs)
        obs, *_ = env.step(action)
        seen.append((obs[count], obs[turning]))
    assert (0.0, 1.0) in seen and (1.0, 0.0) in seen and max(c for c, _ in seen) == 2.0


def test_vector_env_is_bit_identical_to_single_envs():
    n, steps = 3, 1300
    venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", noise=1.0)
    vpolicy = lw.TunedPolicy(venv)
    obs, _ = venv.reset(seed=7)
    singles = [gym.make(ENV_ID, noise=1.0) for _ in range(n)]
    spolicies = [lw.TunedPolicy(e) for e in singles]
    sobs = [e.reset(seed=7 + i)[0] for i, e in enumerate(singles)]
    for _ in range(steps):
        actions, _ = vpolicy.predict(obs)
        obs, *_ = venv.step(actions)
        for i, (e, p) in enumerate(zip(singles, spolicies, strict=True)):
            a, _ = p.predict(sobs[i])
            sobs[i] = e.step(a)[0]
            np.testing.assert_array_equal(obs[i], sobs[i])
    assert venv.unwrapped.section_metrics(0)[0]["section"] == "straight 1"


@pytest.mark.parametrize(
    "options, match",
    [
        ({"cell_width": 0.6}, r"cell_width = 0.6: valid range is \[0.710, 1.5\] m"),
        ({"cell_length_range": (0.7, 1.2)}, r"cell_length = 0.7: valid range is \[0.890, 1.5\] m"),
        ({"cell_width": 2.0}, r"cell_width = 2: valid range is \[0.5, 1.5\]"),
        ({"magnet_hold": 5.0}, "magnet_hold"),
    ],
)
def test_infeasible_cells_are_refused_with_their_range(options, match):
    with pytest.raises(ValueError, match=match):
        gym.make(ENV_ID, **options)
    with pytest.raises(ValueError, match="only applies to LatticeCell"):
        gym.make("LatticeWeld/CornerTurn-v1", cell_width=1.2)


def test_rendering_draws_the_whole_cell_with_its_bead():
    env = gym.make(ENV_ID, render_mode="rgb_array", cell_width=1.2)
    policy = lw.TunedPolicy(env)
    obs, _ = env.reset(seed=0)
    for _ in range(1500):
        action, _ = policy.predict(obs)
        obs, *_ = env.step(action)
    frame = env.render()
    assert frame.shape[0] < frame.shape[1]  # 1.2 m wide, 1 m long
    assert len(env.unwrapped._core.bead) > 1000
    red = (frame[..., 0] > 200) & (frame[..., 1] < 90) & (frame[..., 2] < 60)
    assert red.sum() > 500  # the bead
