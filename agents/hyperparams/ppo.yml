# PPO hyperparameters, rl-baselines3-zoo format: keyed by env id; zoo keys (n_envs,
# n_timesteps, normalize, policy) mixed with stable-baselines3 PPO arguments.
# Loaded with yaml.safe_load; activation_fn is a name from agents.config.ACTIVATIONS.
HAUQTakeoff-v0:
  n_envs: 32
  n_timesteps: 5000000
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs:
    net_arch:
      pi: [64, 64]
      vf: [64, 64]
    activation_fn: tanh
    log_std_init: -0.5
  n_steps: 256
  batch_size: 2048
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
