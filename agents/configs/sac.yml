# RL Zoo's format: python -m rl_zoo3.train --algo sac --env <id> --gym-packages latticeweld -conf agents/configs/sac.yml
# agents.train reads the same sections (on the native batched VecEnv) plus its own keys under
# `latticeweld:` (checkpoint selection), which RL Zoo ignores. env_kwargs is the training env.
LatticeWeld/CornerTurn-v0:
  n_envs: 4
  n_timesteps: 80000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs: {}
  learning_rate: 0.0003
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 256
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 4
  ent_coef: auto
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [128, 128]
# v1: computed-torque actions; budget set by wall time on the 2 cores (see docs/benchmark.md).
LatticeWeld/CornerTurn-v1:
  n_envs: 8
  n_timesteps: 300000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs: {action_mode: computed_torque}
  learning_rate: 0.0003
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 256
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [128, 128]
# v2: on the v2 reward, with the start-state curriculum of ppo.yml, rewards normalised (a
# failure costs up to 1250 in one step) and about an hour's budget on this machine (3850 s for 1.5M
# steps, the machine shared for most of it; 100% validation completion first at 1.0M, 2879 s).
LatticeWeld/CornerTurn-v2:
  n_envs: 8
  n_timesteps: 1500000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true}
  env_kwargs: {action_mode: computed_torque}
  learning_rate: 0.0003
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 256
  gamma: 0.995
  tau: 0.005
  train_freq: 1
  gradient_steps: 2
  ent_coef: auto
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [128, 128]
# agents.train only: validation every eval_freq steps, the best checkpoint kept.
latticeweld:
  LatticeWeld/CornerTurn-v1: {eval_freq: 25000, eval_episodes: 100}
  LatticeWeld/CornerTurn-v2:
    eval_freq: 50000
    eval_episodes: 100
    train_only_env_kwargs: {start_rotation_range: [0.0, 1.4]}
