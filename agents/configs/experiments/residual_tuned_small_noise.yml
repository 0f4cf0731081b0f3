# residual_tuned with residual_mpc_small_noise.yml's exploration: log-std -3.9 (0.02 in the
# residual, 0.002 applied) instead of -2, a learning rate of 3e-5 and a KL stop. The tuned
# base overshoots the band after the apex, so its training episodes now end there, not at
# the start-up window. docs/benchmark.md, "Exploration the speed band survives".
#   .venv/bin/python -m agents.train --agent residual_tuned --seed S \
#       --config agents/configs/experiments/residual_tuned_small_noise.yml --out runs/residual_tuned/small_noise_seedS
LatticeWeld/CornerTurn-v3:
  n_envs: 16
  n_timesteps: 1000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs:
    action_mode: computed_torque
    residual: tuned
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
  learning_rate: 0.00003
  target_kl: 0.02
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -3.9
    net_arch: [64, 64]
# agents.train only: validation every eval_freq steps, the best checkpoint kept.
latticeweld:
  LatticeWeld/CornerTurn-v3:
    eval_freq: 100000
    eval_episodes: 100
    zero_init_actor: true
    critic_warmup_steps: 200000
