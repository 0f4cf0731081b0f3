algo: ppo
env: LatticeWeld/CornerTurn-v3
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
eval_env_kwargs: null
gym_packages:
- latticeweld
n_timesteps: 1000000
seed: 1
trained_with: agents.train (native batched VecEnv)
