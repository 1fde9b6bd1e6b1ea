# TQC (sb3-contrib) hyperparameters, rl-baselines3-zoo format (see ppo.yml). A starting
# point, not tuned on this task: SAC's settings (sac.yml) with TQC's quantile critics.
HAUQTakeoff-v0:
  n_envs: 4
  n_timesteps: 600000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.ReLU, n_critics=2, n_quantiles=25)"
  learning_rate: 5.0e-4
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 512
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  top_quantiles_to_drop_per_net: 2
