# SAC on PyTorch (stable-baselines3), rl-baselines3-zoo format (see ppo.yml): the settings of
# sac_jax.yml, the best trial of the SAC tuning study (benchmarks/studies/sac_jax; trial 31;
# docs/training.md), in SB3's terms (they read the same: tuning.torch_twin); the
# study ran on the JAX learner (the two backends' speed: docs/performance.md).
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
