# CrossQ on the JAX learner (sbx), rl-baselines3-zoo format (see ppo.yml): no target
# networks, batch renormalisation in wide critics, Adam beta1 0.5 (sbx's default), policy
# delay 3, one gradient step per transition (8 envs x 8 gradient steps per vector step), as
# in CrossQ's paper.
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
  policy_kwargs: "dict(net_arch=dict(pi=[256, 256], qf=[1024, 1024]), batch_norm_momentum=0.99,
    renorm_warmup_steps=100000)"
  learning_rate: 1.0e-3
  buffer_size: 600000
  learning_starts: 5000
  batch_size: 256
  gamma: 0.98
  train_freq: 1
  gradient_steps: 8
  policy_delay: 3
  ent_coef: auto
