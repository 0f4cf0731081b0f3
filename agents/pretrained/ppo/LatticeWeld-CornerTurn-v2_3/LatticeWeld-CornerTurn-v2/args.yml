algo: ppo
env: LatticeWeld/CornerTurn-v2
env_kwargs:
  action_mode: computed_torque
  mismatch: 0.2
  residual: paper
  residual_scale: 0.1
  slider_friction: 2.0
  wheel_friction: 0.001
eval_env_kwargs: null
gym_packages:
- latticeweld
n_timesteps: 1000000
seed: 0
trained_with: agents.train (native batched VecEnv)
