batch_size: 1024
clip_range: 0.2
ent_coef: 0.0
env_kwargs:
  action_mode: computed_torque
  mismatch: 0.2
  residual: paper
  residual_scale: 0.1
  slider_friction: 2.0
  wheel_friction: 0.001
gae_lambda: 0.98
gamma: 0.999
learning_rate: 0.0003
n_envs: 16
n_epochs: 10
n_steps: 256
n_timesteps: 1000000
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
