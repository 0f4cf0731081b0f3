# RL Zoo's format for the sections below; RL Zoo cannot run this agent (python -m agents.zoo
# train refuses it): it starts from a policy (latticeweld.init_policy) and reads its
# observations through that policy's observer.
# PPO fine-tuning of the shipped DAgger policy (dagger_mpc, agents/imitate.py): the actor starts
# as dagger_mpc's network, the observations are read through its observation predictor (the
# MPC's observer: filtered wheel speeds, the EKF pose, the delay predicted over) and normalised
# with its statistics, frozen; the actor is held for the first 200,000 steps while the critic
# learns the imitated policy's returns (critic_warmup_steps), so the first validations are
# dagger_mpc's own. Trained (and its checkpoints selected) on agents.imitate's
# as_built_disturbed (a test checks they agree), dagger_mpc's draws without its set of rolling
# starts: weld speeds of 4-12 mm/s, the
# whole feasible turning-offset range, noise up to 1.0, mismatch, start spread, actuator lag and
# counting encoders drawn per episode, and sets of envs with a one-period measurement delay (the
# robot knows its delay, the predictor predicts over it), the magnet, and friction below and
# above the benchmark's.
LatticeWeld/CornerTurn-v3:
  n_envs: 16
  n_timesteps: 1000000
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
  n_steps: 256
  batch_size: 1024
  n_epochs: 10
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: 0.000002
  clip_range: 0.1
  target_kl: 0.02
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -6.2
latticeweld:
  LatticeWeld/CornerTurn-v3:
    eval_freq: 100000
    eval_episodes: 100
    init_policy: dagger_mpc
    critic_warmup_steps: 200000
    train_env_sets:
      - {share: 0.3, env_kwargs: {measurement_delay: 1}}
      - {share: 0.2, env_kwargs: {magnet_hold: 5.0}}
      - {share: 0.1, env_kwargs: {wheel_friction: 0.0005, slider_friction: 1.0}}
      - {share: 0.1, env_kwargs: {wheel_friction: 0.0015, slider_friction: 3.0}}
