# Does the residual learn at the paper's 10 ms control period when it acts every 0.1 s there?
# residual_mpc_action_period.yml with every training env and validation episode at
# control_dt = 0.01 s: the policy meets one period only, so whether it could tell the periods
# apart does not matter here. The answer is in docs/benchmark.md.
#   .venv/bin/python -m agents.train --agent residual_mpc --seed 2 \
#       --config agents/configs/experiments/residual_mpc_action_period_10ms.yml --out runs/residual_mpc/ap10_seed2
LatticeWeld/CornerTurn-v3:
  n_envs: 16
  n_timesteps: 1000000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs:
    action_mode: computed_torque
    action_period: 0.1
    control_dt: 0.01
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
