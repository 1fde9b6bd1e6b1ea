# CrossQ on PyTorch (sb3-contrib), rl-baselines3-zoo format (see ppo.yml): the settings of
# crossq_jax.yml, the best trial of the CrossQ tuning study (benchmarks/studies/crossq_jax;
# trial 33; docs/training.md), in sb3-contrib's terms (tuning.torch_twin): the batch
# renormalisation's momentum is the new batch's weight here (PyTorch's rule; sbx weights the
# old running average, flax's rule), so sbx's 0.99 is 0.01.
# No target networks; [256, 256] critics beside a [64, 64] actor; Adam beta1 0.5
# (sb3-contrib's default too); the actor updated at every gradient step (policy delay 1).
# train_freq and gradient_steps count vector steps: 8 envs x 2 gradient steps per vector
# step is one gradient step per 4 transitions (update-to-data ratio 0.25). The entropy
# target is -4 (SB3's "auto").
HAUQTakeoff-v0:
  n_envs: 8
  n_timesteps: 600000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], qf=[256, 256]), batch_norm_momentum=0.01,
    renorm_warmup_steps=10000)"
  learning_rate: 2.4825388718088424e-3
  buffer_size: 600000
  learning_starts: 1000
  batch_size: 128
  gamma: 0.98
  train_freq: 1
  gradient_steps: 2
  policy_delay: 1
  ent_coef: auto
  target_entropy: -4.0
