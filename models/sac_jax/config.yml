algo: sac_jax
env_id: HAUQTakeoff-v0
scenario: randomized
hyperparams:
  n_envs: 16
  n_timesteps: 1500000
  normalize:
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: dict(net_arch=[64, 64], log_std_init=-3)
  learning_rate: 0.0012809275131780424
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
