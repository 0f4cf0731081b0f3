# RL Zoo-style hyperparameters (version 1).
LatticeWeld/CornerTurn-v0:
  n_envs: 4
  n_timesteps: 80000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs: {}
  action_noise: {type: normal, sigma: 0.05}
  hyperparams:
    learning_rate: 1.0e-3
    buffer_size: 300000
    learning_starts: 5000
    batch_size: 256
    gamma: 0.995
    tau: 0.005
    train_freq: 1
    gradient_steps: 4
    policy_kwargs: {net_arch: [128, 128]}
