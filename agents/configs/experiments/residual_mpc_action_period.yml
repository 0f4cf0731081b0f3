# Does the residual hold the band at the paper's 10 ms control period once it acts every 0.1 s
# at any control period and trains at both? residual_mpc.yml (PPO on the measured MPC's
# residual) with action_period = 0.1 s: each action is held over the control steps of 0.1 s
# and the MPC inside the env still acts at every one, so a step is 0.1 s long, with the same
# reward scale and step limit, at either period. A quarter of the training envs and of the
# validation episodes run at control_dt = 0.01 s. Trained at 0.1 s only, seeds 2, 3 and 4 of
# residual_mpc.yml weld 0%, 0% and 65% of the benchmark's paper_period episodes; trained at
# both periods without the action period (residual_mpc_two_periods.yml), seed 2 still 0%.
# The answer is in docs/benchmark.md.
#   for S in 0 1 2 3 4; do .venv/bin/python -m agents.train --agent residual_mpc --seed $S \
#       --config agents/configs/experiments/residual_mpc_action_period.yml --out runs/residual_mpc/action_period_seed$S; done
LatticeWeld/CornerTurn-v3:
  n_envs: 16
  n_timesteps: 1000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs:
    action_mode: computed_torque
    action_period: 0.1
    residual: mpc
    residual_scale: 0.1
    max_episode_steps: 1500
    v_ref_range: [0.004, 0.012]
    turn_offset_range: [0.165, 0.265]
    noise_range: [0.0, 1.0]
    mismatch_range: [0.0, 0.2]
    init_spread_range: [0.0, 1.0]
    measurement_delay_range: [0.0, 1.0]
    actuator_lag_range: [0.0, 0.01]
    encoder_counts_range: [15000.0, 40000.0]
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: 0.0001
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [64, 64]
# agents.train only: validation every eval_freq steps, the best checkpoint kept.
latticeweld:
  LatticeWeld/CornerTurn-v3:
    eval_freq: 100000
    eval_episodes: 100
    zero_init_actor: true
    critic_warmup_steps: 200000
    # A quarter of the training envs and of the validation episodes at the paper's 10 ms control
    # period; their steps are 0.1 s long too (action_period), so max_episode_steps is the same.
    train_env_sets:
      - share: 0.25
        env_kwargs: {control_dt: 0.01}
    validation_env_sets:
      - share: 0.25
        env_kwargs: {control_dt: 0.01}
