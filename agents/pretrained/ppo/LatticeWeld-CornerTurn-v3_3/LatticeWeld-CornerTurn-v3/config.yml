batch_size: 1024
clip_range: 0.2
ent_coef: 0.0
env_kwargs:
  action_mode: computed_torque
  actuator_lag_range:
  - 0.0
  - 0.01
  encoder_counts_range:
  - 15000.0
  - 40000.0
  init_spread_range:
  - 0.0
  - 1.0
  max_episode_steps: 1500
  measurement_delay_range:
  - 0.0
  - 1.0
  mismatch_range:
  - 0.0
  - 0.2
  noise_range:
  - 0.0
  - 1.0
  residual: mpc
  residual_scale: 0.1
  turn_offset_range:
  - 0.165
  - 0.265
  v_ref_range:
  - 0.004
  - 0.012
gae_lambda: 0.98
gamma: 0.999
learning_rate: 0.0001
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
