# RL Zoo's format: python -m rl_zoo3.train --algo ppo --env <id> --gym-packages latticeweld -conf agents/configs/ppo_dr.yml
# agents.train reads the same sections (on the native batched VecEnv) plus its own keys under
# `latticeweld:` (checkpoint selection), which RL Zoo ignores. env_kwargs is the training env.
# PPO with domain randomisation: the ppo config, trained (and its checkpoint selected) on
# weld speeds of 6-9 mm/s and turning offsets of 225-260 mm drawn per episode. The benchmark's
# generalisation cases at 5 and 10 mm/s and x0 = 200 mm stay outside that distribution.
LatticeWeld/CornerTurn-v1:
  n_envs: 16
  n_timesteps: 2000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs:
    action_mode: computed_torque
    v_ref_range: [0.006, 0.009]
    turn_offset_range: [0.225, 0.26]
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
# v2: the same, on the v2 reward, with the start-state curriculum of ppo.yml.
LatticeWeld/CornerTurn-v2:
  n_envs: 16
  n_timesteps: 2000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs:
    action_mode: computed_torque
    v_ref_range: [0.006, 0.009]
    turn_offset_range: [0.225, 0.26]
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
