# RL Zoo's format for the sections below; RL Zoo cannot run this agent (python -m agents.zoo
# train refuses it): it starts from a policy (latticeweld.init_policy) and reads its
# observations through that policy's observer.
# SAC fine-tuning of the shipped DAgger policy (dagger_mpc, agents/imitate.py), on
# ppo_from_dagger's distribution and observations (agents/configs/ppo_from_dagger.yml): the
# actor's layers are dagger_mpc's, then fitted so that its squashed mean reproduces
# dagger_mpc's actions on the states dagger_mpc visits (agents.warm_start.fit_squashed_actor;
# the fit's error is in the run's meta), and held for the first 100,000 steps while the twin
# critics learn its returns. Exploration is a deviation of 0.002 (log-std -6.2), which
# dagger_mpc's welds survive (docs/benchmark.md, "Exploration the speed band survives"). The
# soft objective is measured against a prior at the initial actor's action, of that same
# width (action_prior_std), at a fixed entropy coefficient: the actor pays
# ent_coef x KL(pi || prior) for leaving the policy the critics learned from.
LatticeWeld/CornerTurn-v3:
  n_envs: 16
  n_timesteps: 500000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.999}
  env_kwargs:
    action_mode: computed_torque
    max_episode_steps: 1500
    v_ref_range: [0.004, 0.012]
    turn_offset_range: [0.165, 0.265]
    mismatch_range: [0.0, 0.2]
    init_spread_range: [0.0, 1.0]
    noise_range: [0.0, 1.0]
    actuator_lag_range: [0.0, 0.01]
    encoder_counts_range: [15000.0, 40000.0]
  learning_rate: 0.00003
  buffer_size: 500000
  learning_starts: 0
  batch_size: 256
  gamma: 0.999
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: 0.01
  policy_kwargs:
    log_std_init: -6.2
    net_arch: {pi: [256, 256], qf: [256, 256]}
latticeweld:
  LatticeWeld/CornerTurn-v3:
    eval_freq: 50000
    eval_episodes: 100
    init_policy: dagger_mpc
    critic_warmup_steps: 100000
    action_prior_std: 0.002
    train_env_sets:
      - {share: 0.3, env_kwargs: {measurement_delay: 1}}
      - {share: 0.2, env_kwargs: {magnet_hold: 5.0}}
      - {share: 0.1, env_kwargs: {wheel_friction: 0.0005, slider_friction: 1.0}}
      - {share: 0.1, env_kwargs: {wheel_friction: 0.0015, slider_friction: 3.0}}
