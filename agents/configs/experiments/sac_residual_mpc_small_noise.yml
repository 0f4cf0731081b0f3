# sac_residual_mpc at an exploration the welds survive: the actor's log-std starts at -3.9
# (0.02 in the residual, 0.002 applied; at -2 every training episode ends at the start-up
# window) and the entropy target is that Gaussian's, -7.5 for the three actions
# (3 x (0.5 ln(2 pi e) - 3.9)), so the automatic entropy coefficient keeps it there instead
# of widening it to SB3's default target of -3 (a deviation of about 0.09).
# docs/benchmark.md, "Exploration the speed band survives".
#   .venv/bin/python -m agents.train --agent sac_residual_mpc --seed 0 \
#       --config agents/configs/experiments/sac_residual_mpc_small_noise.yml --out runs/sac_residual_mpc/small_noise_seed0
LatticeWeld/CornerTurn-v3:
  n_envs: 16
  n_timesteps: 300000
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
  learning_rate: 0.0001
  buffer_size: 500000
  learning_starts: 0
  batch_size: 256
  gamma: 0.999
  tau: 0.005
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto_0.001
  target_entropy: -7.5
  policy_kwargs:
    log_std_init: -3.9
    net_arch: [128, 128]
# agents.train only: validation every eval_freq steps, the best checkpoint kept.
latticeweld:
  LatticeWeld/CornerTurn-v3:
    eval_freq: 50000
    eval_episodes: 100
    zero_init_actor: true
    critic_warmup_steps: 100000
