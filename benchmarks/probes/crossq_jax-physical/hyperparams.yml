# trial 11 of the crossq_jax study: sac_jax.yml's settings with CrossQ's critic (batch renormalisation, no target networks)
HAUQTakeoff-v0:
  n_envs: 16
  n_timesteps: 600000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 256]), log_std_init=-3, batch_norm_momentum=0.99, renorm_warmup_steps=10000)"
  learning_rate: 1.2809275131780424e-3
  buffer_size: 600000
  learning_starts: 1000
  batch_size: 128
  gamma: 0.98
  train_freq: 1
  gradient_steps: 4
  policy_delay: 1
  ent_coef: auto
  target_entropy: -2.0
  use_sde: true
  n_steps: 3
