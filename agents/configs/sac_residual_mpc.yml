# RL Zoo's format: python -m rl_zoo3.train --algo sac --env LatticeWeld/CornerTurn-v3 --gym-packages latticeweld -conf agents/configs/sac_residual_mpc.yml
# agents.train reads the same sections (on the native batched VecEnv) plus its own keys under
# `latticeweld:` (checkpoint selection), which RL Zoo ignores. env_kwargs is the training env.
# SAC on residual_mpc's residual and training distribution (residual_mpc.yml): the env adds
# the measured MPC's action to 0.1 x the policy's. What is to keep it stable: the actor
# starts as the base (zero mean, log-std -2 in every state: zero_init_actor), no random
# warm-up actions (learning_starts 0), and the actor is held there for the first 100,000
# steps while the twin critics learn the base's returns (critic_warmup_steps). The entropy
# coefficient starts at 0.001 (SB3's "auto_<init>"; from SB3's 1.0 it was still 0.29 when
# the warm-up ended). Neither start keeps SAC at its base once the actor moves
# (docs/benchmark.md): not yet a stable recipe.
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
  ent_coef: auto_0.001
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
