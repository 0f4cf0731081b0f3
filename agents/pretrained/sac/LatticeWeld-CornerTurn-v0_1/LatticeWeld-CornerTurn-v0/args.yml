algo: sac
env: LatticeWeld/CornerTurn-v0
env_kwargs: {}
eval_env_kwargs: null
gym_packages:
- latticeweld
n_timesteps: 80000
seed: 0
trained_with: agents.train (native batched VecEnv)
