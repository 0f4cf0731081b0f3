"""The benchmark's scenarios and the seed blocks: what every policy is evaluated on."""

from __future__ import annotations

from typing import Any

#: Benchmark scenarios: name -> env options (on top of the env defaults). `model_mismatch`
#: perturbs the plant's inertial and geometric parameters (±20%) against the controllers'
#: nominal model; `friction` adds axle and rack friction that slows a robot whose controller
#: does not integrate its speed error; `realistic` adds a measurement delay, actuator lag and
#: counting encoders (docs/benchmark.md says why each controller fails where).
SCENARIOS: dict[str, dict[str, Any]] = {
    "nominal": {},
    "sensor_noise": {"noise": 1.0},
    "model_mismatch": {"mismatch": 0.2},
    "friction": {"wheel_friction": 0.001, "slider_friction": 2.0},
    "init_spread": {"init_spread": 1.0},
    "paper_period": {"control_dt": 0.01},
    "magnet": {"magnet_hold": 5.0},
    # A robot as built (docs/benchmark.md): the seam sensor's reading one control period
    # late, 10 ms actuator lag, 20000-count wheel encoders (500 lines, x4, 10:1 gear).
    "realistic": {"measurement_delay": 1, "actuator_lag": 0.01, "encoder_counts": 20000},
}
#: Generalisation: weld speeds and turning offsets outside the training distribution, and the
#: start a LatticeCell supervisor hands its corner skill: rolling at the weld speed, the speed
#: band held from the first step (CornerTurn only, so not a cell scenario).
GENERALISATION: dict[str, dict[str, Any]] = {
    "v_ref_5mm_s": {"v_ref": 0.005},
    "v_ref_10mm_s": {"v_ref": 0.010},
    "x0_200mm": {"turn_offset": 0.200},
    "x0_235mm": {"turn_offset": 0.235},
    "rolling_start": {"start_speed": 1.0},
}
#: Seeds of the evaluation episodes: the same for every policy, disjoint from the seeds
#: training and checkpoint selection use.
SEED_BASE = 10_000
#: Seeds of checkpoint selection (validation), disjoint from SEED_BASE's block.
VALIDATION_SEED_BASE = 20_000

#: What every CornerTurn-v3 training distribution draws per episode: weld speeds of 4-12 mm/s,
#: the whole feasible turning-offset range, mismatch and start spread up to the benchmark's,
#: and a limit long enough for 510 mm of seam at 4 mm/s (128 s).
TRAINING_COMMON: dict[str, Any] = {
    "max_episode_steps": 1500,
    "v_ref_range": (0.004, 0.012),
    "turn_offset_range": (0.165, 0.265),
    "mismatch_range": (0.0, 0.2),
    "init_spread_range": (0.0, 1.0),
}
#: The robot as built, drawn per episode: a measurement delay of 0 or 1 control period, up to
#: 10 ms of actuator lag, 15000-40000-count wheel encoders.
AS_BUILT_RANGES: dict[str, Any] = {
    "measurement_delay_range": (0.0, 1.0),
    "actuator_lag_range": (0.0, 0.01),
    "encoder_counts_range": (15000.0, 40000.0),
}
#: The CornerTurn-v3 RL recipes' training distribution: TRAINING_COMMON, sensor noise up to
#: the benchmark's and the robot as built. Their RL Zoo configs (residual_mpc.yml,
#: residual_tuned.yml, ppo_dr_v3.yml, sac_residual_mpc.yml) spell it out, since RL Zoo reads
#: them as they are; a test checks that each agrees with it.
V3_TRAINING_DISTRIBUTION: dict[str, Any] = {**TRAINING_COMMON, "noise_range": (0.0, 1.0), **AS_BUILT_RANGES}
