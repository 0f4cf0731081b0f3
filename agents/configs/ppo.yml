# RL Zoo's format: python -m rl_zoo3.train --algo ppo --env <id> --gym-packages latticeweld -conf agents/configs/ppo.yml
# agents.train reads the same sections (on the native batched VecEnv) plus its own keys under
# `latticeweld:` (checkpoint selection), which RL Zoo ignores. env_kwargs is the training env.
LatticeWeld/CornerTurn-v0:
  n_envs: 16
  n_timesteps: 3000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {}
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [64, 64]
# v1: computed-torque actions (eq 25); the turning point is a constraint of the env itself.
LatticeWeld/CornerTurn-v1:
  n_envs: 16
  n_timesteps: 2000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {action_mode: computed_torque}
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [64, 64]
# v2 (the v1 config on the v2 reward); its training envs start up to 80 deg into the turn
# (train_only_env_kwargs below).
LatticeWeld/CornerTurn-v2:
  n_envs: 16
  n_timesteps: 1500000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {action_mode: computed_torque}
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [64, 64]
# agents.train only: validation every eval_freq steps, the best checkpoint kept.
latticeweld:
  LatticeWeld/CornerTurn-v1: {eval_freq: 100000, eval_episodes: 100}
  LatticeWeld/CornerTurn-v2:
    eval_freq: 100000
    eval_episodes: 100
    train_only_env_kwargs: {start_rotation_range: [0.0, 1.4]}
