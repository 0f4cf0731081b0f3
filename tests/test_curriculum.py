"""CornerTurn-v2's reward against v1's on the same episode, the start-state curriculum
(``start_rotation``) with the trainer's training-only options, and rolling starts
(``start_speed``)."""

import gymnasium as gym
import latticeweld as lw
import numpy as np
import pytest
from latticeweld.spec import EPISODE_OPTIONS


def tuned_episode(env_id, seed=3):
    env = gym.make(env_id)
    policy = lw.TunedPolicy(env)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    while True:
        obs, r, terminated, truncated, info = env.step(policy.predict(obs)[0])
        observations.append(obs)
        rewards.append(r)
        if terminated or truncated:
            return np.array(observations), np.array(rewards), info


def test_v2_differs_from_v1_only_in_the_success_reward():
    obs1, r1, info1 = tuned_episode("LatticeWeld/CornerTurn-v1")
    obs2, r2, info2 = tuned_episode("LatticeWeld/CornerTurn-v2")
    assert info1["termination_reason"] == info2["termination_reason"] == "success"
    np.testing.assert_array_equal(obs1, obs2)
    np.testing.assert_array_equal(r1[:-1], r2[:-1])
    steps_left = 1200 - len(r1)
    assert r1[-1] - r2[-1] == pytest.approx(0.5 * steps_left - 50.0, abs=1e-9)


def test_start_rotation_zero_is_the_paper_start_bit_for_bit():
    a = gym.make("LatticeWeld/CornerTurn-v2")
    b = gym.make("LatticeWeld/CornerTurn-v2", start_rotation=0.0)
    np.testing.assert_array_equal(a.reset(seed=5)[0], b.reset(seed=5)[0])
    step = np.array([0.2, -0.1, 0.3], np.float32)
    np.testing.assert_array_equal(a.step(step)[0], b.step(step)[0])


@pytest.mark.parametrize("theta", [0.3, 0.785, 1.2, 1.45])
def test_a_start_into_the_turn_has_the_tip_on_the_seam_and_the_robot_turned(theta):
    env = gym.make("LatticeWeld/CornerTurn-v2", start_rotation=theta)
    obs, _ = env.reset(seed=1)
    heading = obs[3] * np.pi / 2  # scale pi/2 (spec.OBS_CHANNELS)
    assert heading == pytest.approx(-theta, abs=np.radians(0.6))
    _, _, terminated, _, info = env.step(np.zeros(3, np.float32))
    assert not terminated
    assert abs(info["seam_error_mm"]) < 3.0  # the 1 mm start spread on P0 and the slider
    # The bead starts where the tip is: past the first seam's share of the turn.
    assert info["progress_m"] > 0.25 * np.tan(min(theta, np.pi / 4)) - 0.005


def test_start_rotation_draws_per_episode_and_is_refused_where_there_is_no_single_turn():
    assert "start_rotation" in EPISODE_OPTIONS and "start_rotation_range" in EPISODE_OPTIONS
    env = gym.make("LatticeWeld/CornerTurn-v2", start_rotation_range=(0.0, 1.4))
    headings = {round(float(env.reset(seed=s)[0][3]), 4) for s in range(6)}
    assert len(headings) == 6
    for env_id in ("LatticeWeld/StraightSeam-v0", "LatticeWeld/LatticeCell-v0"):
        with pytest.raises(ValueError, match=r"start_rotation .*only applies to CornerTurn"):
            gym.make(env_id, start_rotation=0.5)
        with pytest.raises(ValueError, match="start_rotation"):
            gym.make(env_id, start_rotation_range=(0.0, 0.5))
    with pytest.raises(ValueError, match=r"start_rotation = 1.6: valid range is \[0, 1.5\] rad"):
        gym.make("LatticeWeld/CornerTurn-v2", start_rotation=1.6)


def test_the_trainer_refuses_an_interface_option_as_training_only(tmp_path):
    import yaml

    from agents.common import CONFIGS
    from agents.train import train

    cfg = yaml.safe_load((CONFIGS / "ppo.yml").read_text())
    cfg["latticeweld"]["LatticeWeld/CornerTurn-v2"]["train_only_env_kwargs"] = {"residual": "paper"}
    path = tmp_path / "bad.yml"
    path.write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match=r"train_only_env_kwargs = \['residual'\]"):
        train("ppo", seed=0, timesteps=10, out=tmp_path / "run", config=path, progress_bar=False)


def test_the_trainer_builds_only_the_training_envs_with_a_training_setting(tmp_path):
    import json

    import yaml

    from agents import policies
    from agents.common import CONFIGS
    from agents.train import train

    cfg = yaml.safe_load((CONFIGS / "ppo.yml").read_text())
    own = cfg["latticeweld"]["LatticeWeld/CornerTurn-v2"]
    own["train_only_env_kwargs"] = {**own["train_only_env_kwargs"], "sampling": "control_step"}
    own["eval_freq"], own["eval_episodes"] = 256, 2
    path = tmp_path / "control_step.yml"
    path.write_text(yaml.safe_dump(cfg))
    run = train("ppo", seed=0, timesteps=512, out=tmp_path / "run", config=path, progress_bar=False)
    meta = json.loads(next(run.rglob("meta.json")).read_text())
    assert meta["config"]["train_only_env_kwargs"]["sampling"] == "control_step"
    # The policy's interface, which evaluation builds its envs with, has no sampling in it.
    assert "sampling" not in policies.load_policy(str(run)).env_kwargs


def test_a_rolling_start_is_the_same_draw_with_both_wheels_at_the_weld_speed():
    rest = gym.make("LatticeWeld/CornerTurn-v3", init_spread=1.0)
    zero = gym.make("LatticeWeld/CornerTurn-v3", init_spread=1.0, start_speed=0.0)
    rolling = gym.make("LatticeWeld/CornerTurn-v3", init_spread=1.0, start_speed=1.0)
    o_rest, o_zero, o_roll = (e.reset(seed=5)[0] for e in (rest, zero, rolling))
    np.testing.assert_array_equal(o_rest, o_zero)
    wheels = [lw.spec.OBS_CHANNEL_INDEX["dtheta_r"], lw.spec.OBS_CHANNEL_INDEX["dtheta_l"]]
    v_weld = lw.spec.V_WELD_CHANNEL
    others = [i for i in range(len(o_rest)) if i not in (*wheels, v_weld)]
    np.testing.assert_array_equal(o_roll[others], o_rest[others])
    r_w = rolling.unwrapped.plant_params.r_w
    v_ref = rolling.unwrapped.options["v_ref"]
    np.testing.assert_allclose(o_roll[wheels] - o_rest[wheels], v_ref / r_w, rtol=1e-5)  # scale 1 rad/s
    # The weld speed / v_ref: 1, but for the small start spread (0.01 rad/s on each wheel).
    small = gym.make("LatticeWeld/CornerTurn-v3", start_speed=1.0).reset(seed=5)[0]
    assert small[v_weld] == pytest.approx(1.0, abs=0.05)
    # Given per episode, it is the same start.
    np.testing.assert_array_equal(rest.reset(seed=5, options={"start_speed": 1.0})[0], o_roll)


def test_counting_encoders_read_a_rolling_starts_speed_at_its_first_observation():
    # The encoders counted the period before the handover: the first reading is the rolling
    # speed to one count per period, not 0; from rest it stays exactly the uncounted 0.
    wheels = [lw.spec.OBS_CHANNEL_INDEX["dtheta_r"], lw.spec.OBS_CHANNEL_INDEX["dtheta_l"]]
    counts, period = 20000, 0.1
    one_count = 2 * np.pi / counts / period  # rad/s; the channel's scale is 1 rad/s
    rolling = gym.make("LatticeWeld/CornerTurn-v3", start_speed=1.0, encoder_counts=counts)
    exact = gym.make("LatticeWeld/CornerTurn-v3", start_speed=1.0)
    for seed in range(4):
        counted, true = rolling.reset(seed=seed)[0][wheels], exact.reset(seed=seed)[0][wheels]
        assert np.all(np.abs(counted - true) <= one_count + 0.02), (counted, true)  # + the spread's
        assert np.all(counted > 0.25)
    rest = gym.make("LatticeWeld/CornerTurn-v3", encoder_counts=counts).reset(seed=0)[0]
    assert np.all(rest[wheels] == 0.0)


def test_a_rolling_start_holds_the_weld_speed_band_from_the_first_step():
    brake = np.array([-1.0, -1.0, 0.0], np.float32)  # both wheels at -u_p_max: 20 mm/s off in 0.1 s
    reasons = {}
    for speed in (0.0, 0.5, 1.0):
        env = gym.make("LatticeWeld/CornerTurn-v3", action_mode="computed_torque", start_speed=speed)
        env.reset(seed=2)
        _, _, terminated, _, info = env.step(brake)
        reasons[speed] = info["termination_reason"] if terminated else "running"
    # At rest, and half-way to the weld speed, the start-up window excuses the first step.
    assert reasons == {0.0: "running", 0.5: "running", 1.0: "speed_out_of_band"}


def test_start_speed_draws_per_episode_and_is_refused_where_there_is_no_single_turn():
    assert "start_speed" in EPISODE_OPTIONS and "start_speed_range" in EPISODE_OPTIONS
    env = gym.make("LatticeWeld/CornerTurn-v3", start_speed_range=(0.0, 1.0))
    wheel = lw.spec.OBS_CHANNEL_INDEX["dtheta_r"]
    assert len({round(float(env.reset(seed=s)[0][wheel]), 4) for s in range(6)}) == 6
    for env_id in ("LatticeWeld/StraightSeam-v0", "LatticeWeld/LatticeCell-v0"):
        with pytest.raises(
            ValueError, match=r"start_speed = 1: valid range is 0 \(the option only applies to CornerTurn\)"
        ):
            gym.make(env_id, start_speed=1.0)
        with pytest.raises(ValueError, match="start_speed"):
            gym.make(env_id, start_speed_range=(0.0, 1.0))
    with pytest.raises(ValueError, match=r"start_speed = 1.6: valid range is \[0, 1.5\]"):
        gym.make("LatticeWeld/CornerTurn-v3", start_speed=1.6)
