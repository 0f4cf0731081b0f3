# A tuning config for RL Zoo's optimiser (-optimize): one env, so that a trial's rollout is
# Zoo's sampled n_steps (up to 2048) and not 16 times that. The recipe (README, "Agents"):
#   python -m rl_zoo3.train --algo ppo --env LatticeWeld/CornerTurn-v3 --gym-packages latticeweld \
#     -conf agents/configs/ppo_tune.yml -optimize --n-trials 20 --n-jobs 1 --sampler tpe \
#     --pruner median -n 200000 --n-evaluations 4 --eval-episodes 4 --vec-env dummy
# Zoo samples the PPO hyperparameters; the env, its options and the normalisation are fixed here.
LatticeWeld/CornerTurn-v2:
  n_envs: 1
  n_timesteps: 200000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {action_mode: computed_torque}
LatticeWeld/CornerTurn-v3:
  n_envs: 1
  n_timesteps: 200000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {action_mode: computed_torque}
