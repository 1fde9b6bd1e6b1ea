# TQC on the JAX learner (sbx), rl-baselines3-zoo format (see ppo.yml). train_freq and
# gradient_steps count vector steps: 8 envs x 8 gradient steps per vector step is one
# gradient step per transition (update-to-data ratio 1).
# A starting point, not yet tuned: trial 0 of its study (python -m agents.tuning, see
# docs/training.md), which will replace these settings with the study's best.
HAUQTakeoff-v0:
  n_envs: 8
  n_timesteps: 600000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=[64, 64], n_quantiles=25, top_quantiles_to_drop_per_net=2)"
  learning_rate: 1.0e-3
  buffer_size: 600000
  learning_starts: 5000
  batch_size: 256
  tau: 0.01
  gamma: 0.98
  train_freq: 1
  gradient_steps: 8
  ent_coef: auto
