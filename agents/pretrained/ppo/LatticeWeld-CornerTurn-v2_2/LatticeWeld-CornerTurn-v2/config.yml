batch_size: 1024
clip_range: 0.2
ent_coef: 0.0
env_kwargs:
  action_mode: computed_torque
  turn_offset_range:
  - 0.225
  - 0.26
  v_ref_range:
  - 0.006
  - 0.009
gae_lambda: 0.98
gamma: 0.999
learning_rate: 0.0003
n_envs: 16
n_epochs: 10
n_steps: 256
n_timesteps: 2000000
normalize:
  gamma: 0.999
  norm_obs: true
  norm_reward: true
policy: MlpPolicy
policy_kwargs:
  log_std_init: -2.0
  net_arch:
  - 64
  - 64
