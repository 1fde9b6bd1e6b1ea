# SAC hyperparameters, rl-baselines3-zoo format (see ppo.yml).
HAUQTakeoff-v0:
  n_envs: 4
  n_timesteps: 600000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.ReLU)"
  learning_rate: 5.0e-4
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 512
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
