# PPO with domain randomisation: the ppo config, trained (and its checkpoint selected) on
# weld speeds of 6-9 mm/s and turning offsets of 225-260 mm drawn per episode. The benchmark's
# generalisation cases at 5 and 10 mm/s and x0 = 200 mm stay outside that distribution.
LatticeWeld/CornerTurn-v1:
  n_envs: 16
  n_timesteps: 2000000
  eval_freq: 100000
  eval_episodes: 100
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {action_mode: computed_torque}
  train_env_kwargs: {v_ref_range: [0.006, 0.009], turn_offset_range: [0.225, 0.26]}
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
