# ppo_from_dagger (log-std -6.2, a standard deviation of 0.002) at a learning rate of 3e-5.
# The answer (docs/benchmark.md, "PPO fine-tuning of dagger_mpc"): an approximate KL of
# 0.02-0.06 per update, a third of the samples clipped; validation falls from 36% to 19-32%.
#   .venv/bin/python -m agents.train --agent ppo_from_dagger --seed S \
#       --config agents/configs/experiments/ppo_from_dagger_lr3e5.yml --out runs/ppo_from_dagger/lr3e5_std002_seedS
LatticeWeld/CornerTurn-v3:
  n_envs: 16
  n_timesteps: 1000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs:
    action_mode: computed_torque
    max_episode_steps: 1500
    v_ref_range: [0.004, 0.012]
    turn_offset_range: [0.165, 0.265]
    mismatch_range: [0.0, 0.2]
    init_spread_range: [0.0, 1.0]
    noise_range: [0.0, 1.0]
    actuator_lag_range: [0.0, 0.01]
    encoder_counts_range: [15000.0, 40000.0]
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: 0.00003
  clip_range: 0.1
  target_kl: 0.02
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -6.2
latticeweld:
  LatticeWeld/CornerTurn-v3:
    eval_freq: 100000
    eval_episodes: 100
    init_policy: dagger_mpc
    critic_warmup_steps: 200000
    train_env_sets:
      - {share: 0.3, env_kwargs: {measurement_delay: 1}}
      - {share: 0.2, env_kwargs: {magnet_hold: 5.0}}
      - {share: 0.1, env_kwargs: {wheel_friction: 0.0005, slider_friction: 1.0}}
      - {share: 0.1, env_kwargs: {wheel_friction: 0.0015, slider_friction: 3.0}}
