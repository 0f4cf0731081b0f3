# RL Zoo-style hyperparameters (version 4: gamma 0.999). Keys: env id -> settings.
LatticeWeld/CornerTurn-v0:
  n_envs: 16
  n_timesteps: 3000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {}
  hyperparams:
    n_steps: 256
    batch_size: 1024
    n_epochs: 10
    gamma: 0.999
    gae_lambda: 0.98
    learning_rate: 3.0e-4
    clip_range: 0.2
    ent_coef: 0.0
    policy_kwargs: {log_std_init: -2.0, net_arch: [64, 64]}
# v1: computed-torque actions (eq 25); the turning point is a constraint of the env itself.
LatticeWeld/CornerTurn-v1:
  n_envs: 16
  n_timesteps: 2000000
  eval_freq: 100000
  eval_episodes: 100
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {action_mode: computed_torque}
  hyperparams:
    n_steps: 256
    batch_size: 1024
    n_epochs: 10
    gamma: 0.999
    gae_lambda: 0.98
    learning_rate: 3.0e-4
    clip_range: 0.2
    ent_coef: 0.0
    policy_kwargs: {log_std_init: -2.0, net_arch: [64, 64]}
