# Does a prior at the base keep SAC on its residual once the actor moves? sac_residual_mpc.yml
# (SAC on the measured MPC's residual, zero-initialised actor held for the critic's
# 100,000-step warm-up) with SAC's soft objective taken relative to a Gaussian prior of
# standard deviation 0.02 at the zero action (action_prior_std: the actor and the critic's
# target pay ent_coef x KL(pi || prior)), at a fixed ent_coef of 0.002. The answer is in
# docs/benchmark.md.
#   .venv/bin/python -m agents.train --agent sac_residual_mpc --seed 0 \
#       --config agents/configs/experiments/sac_residual_mpc_prior.yml --out runs/sac_residual_mpc/prior_seed0
LatticeWeld/CornerTurn-v3:
  n_envs: 16
  n_timesteps: 300000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs:
    action_mode: computed_torque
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
  learning_rate: 0.0001
  buffer_size: 500000
  learning_starts: 0
  batch_size: 256
  gamma: 0.999
  tau: 0.005
  train_freq: 1
  gradient_steps: 2
  ent_coef: 0.002
  policy_kwargs:
    log_std_init: -2.0
    net_arch: [128, 128]
# agents.train only: validation every eval_freq steps, the best checkpoint kept.
latticeweld:
  LatticeWeld/CornerTurn-v3:
    eval_freq: 50000
    eval_episodes: 100
    zero_init_actor: true
    critic_warmup_steps: 100000
    action_prior_std: 0.02
