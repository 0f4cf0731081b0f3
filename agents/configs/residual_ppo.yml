# RL Zoo's format: python -m rl_zoo3.train --algo ppo --env <id> --gym-packages latticeweld -conf agents/configs/residual_ppo.yml
# agents.train reads the same sections (on the native batched VecEnv) plus its own keys under
# `latticeweld:` (checkpoint selection), which RL Zoo ignores. env_kwargs is the training env.
# PPO on a residual over the paper's controller: the env adds the paper's action (computed
# torque) to 0.1 x the policy's; the actor starts at zero, so training starts from the paper's
# controller. Trained (and its checkpoint selected) under the param_mismatch scenario, where
# the paper's controller alone fails.
LatticeWeld/CornerTurn-v1:
  n_envs: 16
  n_timesteps: 1000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {action_mode: computed_torque, residual: paper, residual_scale: 0.1, mismatch: 0.2, wheel_friction: 0.001,
    slider_friction: 2.0}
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
# v2: the same, on the v2 reward.
LatticeWeld/CornerTurn-v2:
  n_envs: 16
  n_timesteps: 1000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {action_mode: computed_torque, residual: paper, residual_scale: 0.1, mismatch: 0.2, wheel_friction: 0.001,
    slider_friction: 2.0}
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
  LatticeWeld/CornerTurn-v1: {eval_freq: 100000, eval_episodes: 100, zero_init_actor: true}
  LatticeWeld/CornerTurn-v2:
    eval_freq: 100000
    eval_episodes: 100
    zero_init_actor: true
