HAUQTakeoff-v0:
  n_envs: 8
  n_timesteps: 600000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs:
    net_arch:
      pi:
      - 64
      - 64
      qf:
      - 256
      - 256
    batch_norm_momentum: 0.99
    renorm_warmup_steps: 10000
  learning_rate: 0.0024825388718088424
  buffer_size: 600000
  learning_starts: 1000
  batch_size: 128
  gamma: 0.98
  train_freq: 1
  gradient_steps: 2
  policy_delay: 1
  ent_coef: auto
  target_entropy: -4.0
  n_steps: 1
