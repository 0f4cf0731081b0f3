algo: sac
env: LatticeWeld/CornerTurn-v2
env_kwargs:
  action_mode: computed_torque
eval_env_kwargs: null
gym_packages:
- latticeweld
n_timesteps: 1500000
seed: 0
trained_with: agents.train (native batched VecEnv)
