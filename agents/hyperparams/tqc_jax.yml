# TQC on the JAX learner (sbx), rl-baselines3-zoo format (see ppo.yml): the best trial of its
# tuning study (benchmarks/studies/tqc_jax: 30 trials of 480 CPU seconds on `randomized`,
# trial 22, score 0.485, 90 % held-out success after 360 CPU seconds; docs/training.md).
# train_freq and gradient_steps count vector steps: 4 envs x 1 gradient step per vector step
# is one gradient step per 4 transitions (update-to-data ratio 0.25). gSDE with the zoo's
# log_std_init -3; 3-step returns; 5 of each critic's 25 quantiles dropped; the entropy
# target is -8 (SB3's "auto" is -4).
HAUQTakeoff-v0:
  n_envs: 4
  n_timesteps: 600000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=[128, 128], n_quantiles=25, top_quantiles_to_drop_per_net=5, log_std_init=-3)"
  learning_rate: 2.1767077675891424e-3
  buffer_size: 600000
  learning_starts: 10000
  batch_size: 256
  tau: 0.011838084078873466
  gamma: 0.98
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  target_entropy: -8.0
  use_sde: true
  n_steps: 3
