# CrossQ (sb3-contrib) hyperparameters, rl-baselines3-zoo format (see ppo.yml). A starting
# point, not tuned on this task: CrossQ's own defaults (no target networks, batch
# renormalisation in the critics) with the actor and critics of sac.yml ([64, 64]) instead
# of its 1024-unit default. On two CPU cores [64, 64] runs at about 2.5x the timesteps/s of
# [256, 256]; neither learned within 300-400 k timesteps (held-out success 0-5 %, seed 0).
HAUQTakeoff-v0:
  n_envs: 4
  n_timesteps: 600000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=[64, 64], activation_fn=nn.ReLU)"
  learning_rate: 1.0e-3
  buffer_size: 300000
  learning_starts: 5000
  batch_size: 256
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  policy_delay: 3
  ent_coef: auto
