algo: ppo
env: LatticeWeld/CornerTurn-v2
env_kwargs:
  action_mode: computed_torque
  turn_offset_range:
  - 0.225
  - 0.26
  v_ref_range:
  - 0.006
  - 0.009
eval_env_kwargs: null
gym_packages:
- latticeweld
n_timesteps: 2000000
seed: 0
trained_with: agents.train (native batched VecEnv)
