# RL Zoo's format: python -m rl_zoo3.train --algo ppo --env LatticeWeld/CornerTurn-v3 --gym-packages latticeweld -conf agents/configs/residual_mpc.yml
# agents.train reads the same sections (on the native batched VecEnv) plus its own keys under
# `latticeweld:` (checkpoint selection), which RL Zoo ignores. env_kwargs is the training env.
# PPO on a residual over the measured MPC (the env's residual="mpc" option): the env adds the
# MPC's action (computed torque, on the robot's observations) to 0.1 x the policy's, and the
# MPC's observer records the sum applied; the actor starts at zero and is held there for the
# first 200,000 steps while the critic learns the MPC's returns (critic_warmup_steps), so
# training starts from the MPC. Trained (and its checkpoints selected) on weld speeds of
# 4-12 mm/s, the whole feasible turning-offset range, noise, mismatch, start spread and the
# robot as built (delay of 0 or 1 control period, actuator lag, counting encoders), drawn per
# episode: agents.scenarios.V3_TRAINING_DISTRIBUTION, which every v3 recipe's config spells out
# (a test checks they agree). No rolling starts: with the start spread they are mostly unweldable
# (benchmarks/rolling_start_feasibility.py), and the recipe with them degraded its base.
LatticeWeld/CornerTurn-v3:
  n_envs: 16
  n_timesteps: 1000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs:
    action_mode: computed_torque
    residual: mpc
    residual_scale: 0.1
    max_episode_steps: 1500
    v_ref_range: [0.004, 0.012]
    turn_offset_range: [0.165, 0.265]
    noise_range: [0.0, 1.0]
    mismatch_range: [0.0, 0.2]
    init_spread_range: [0.0, 1.0]
    measurement_delay_range: [0.0, 1.0]
    actuator_lag_range: [0.0, 0.01]
    encoder_counts_range: [15000.0, 40000.0]
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: 0.0001
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [64, 64]
# agents.train only: validation every eval_freq steps, the best checkpoint kept.
latticeweld:
  LatticeWeld/CornerTurn-v3:
    eval_freq: 100000
    eval_episodes: 100
    zero_init_actor: true
    critic_warmup_steps: 200000
