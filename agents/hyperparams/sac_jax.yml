# SAC on the JAX learner (sbx), rl-baselines3-zoo format (see ppo.yml): the best trial of its
# tuning study (benchmarks/studies/sac_jax: 30 trials of 480 CPU seconds on `randomized`,
# trial 31, score 0.576, 90 % held-out success after 300 CPU seconds; docs/training.md).
# train_freq and gradient_steps count vector steps: 16 envs x 4 gradient steps per vector
# step is one gradient step per 4 transitions (update-to-data ratio 0.25). gSDE with the
# zoo's log_std_init -3; 3-step returns; the entropy target is -2 (SB3's "auto" is -4).
HAUQTakeoff-v0:
  n_envs: 16
  n_timesteps: 1500000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-3)"
  learning_rate: 1.2809275131780424e-3
  buffer_size: 600000
  learning_starts: 1000
  batch_size: 128
  tau: 0.013969202863637798
  gamma: 0.98
  train_freq: 1
  gradient_steps: 4
  ent_coef: auto
  target_entropy: -2.0
  use_sde: true
  n_steps: 3
