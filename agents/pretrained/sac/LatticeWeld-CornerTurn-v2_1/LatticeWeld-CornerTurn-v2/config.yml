batch_size: 256
buffer_size: 300000
ent_coef: auto
env_kwargs:
  action_mode: computed_torque
gamma: 0.995
gradient_steps: 2
learning_rate: 0.0003
learning_starts: 5000
n_envs: 8
n_timesteps: 1500000
normalize:
  norm_obs: true
  norm_reward: true
policy: MlpPolicy
policy_kwargs:
  log_std_init: -2.0
  net_arch:
  - 128
  - 128
  use_sde: false
tau: 0.005
train_freq: 1
