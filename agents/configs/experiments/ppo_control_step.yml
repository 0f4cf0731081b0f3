# Does PPO learn the corner as well when its training envs sample the metrics, the reward's
# sums and the episode-end checks once per control step (sampling: control_step)?
# ppo.yml's CornerTurn-v2 config with that training-only setting; validation and every
# evaluation keep the default per-substep sampling (docs/envs.md, "Sampling"). The answer
# (docs/benchmark.md): completion and seam error alike, weld speed worse, no time saved.
#   .venv/bin/python -m agents.study --agent ppo --parallel 2 \
#       --config agents/configs/experiments/ppo_control_step.yml --out out/study-control-step
LatticeWeld/CornerTurn-v2:
  n_envs: 16
  n_timesteps: 1500000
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
  LatticeWeld/CornerTurn-v2:
    eval_freq: 100000
    eval_episodes: 100
    train_only_env_kwargs: {start_rotation_range: [0.0, 1.4], sampling: control_step}
