# TQC on PyTorch (sb3-contrib), rl-baselines3-zoo format (see ppo.yml): the settings of
# tqc_jax.yml, the best trial of the TQC tuning study (benchmarks/studies/tqc_jax; trial 22;
# docs/training.md), in sb3-contrib's terms (tuning.torch_twin: the quantiles to drop
# are the algorithm's argument here, a policy option in sbx).
# train_freq and gradient_steps count vector steps: 4 envs x 1 gradient step per vector step
# is one gradient step per 4 transitions (update-to-data ratio 0.25). gSDE with the zoo's
# log_std_init -3; 3-step returns; the entropy target is -8 (SB3's "auto" is -4).
HAUQTakeoff-v0:
  n_envs: 4
  n_timesteps: 600000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=[128, 128], n_quantiles=25, log_std_init=-3)"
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
  top_quantiles_to_drop_per_net: 5
