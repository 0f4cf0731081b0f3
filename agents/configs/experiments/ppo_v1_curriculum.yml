# The experiment that showed v1's racing fault (docs/benchmark.md, "How we got there"):
# ppo.yml's CornerTurn-v1 config with the start-state curriculum and a 1M budget.
#   .venv/bin/python -m agents.study --agent ppo --env LatticeWeld/CornerTurn-v1 --parallel 2 \
#       --config agents/configs/experiments/ppo_v1_curriculum.yml --out out/study-v1-curriculum
LatticeWeld/CornerTurn-v1:
  n_envs: 16
  n_timesteps: 1000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs: {action_mode: computed_torque}
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [64, 64]
latticeweld:
  LatticeWeld/CornerTurn-v1:
    eval_freq: 100000
    eval_episodes: 100
    train_only_env_kwargs: {start_rotation_range: [0.0, 1.4]}
