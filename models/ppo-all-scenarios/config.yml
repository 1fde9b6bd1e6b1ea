algo: ppo
env_id: HAUQTakeoff-v0
scenario: all-scenarios
hyperparams:
  n_envs: 40
  n_timesteps: 8000000
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh,
    log_std_init=-0.5)
  n_steps: 256
  batch_size: 2048
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.005
  vf_coef: 0.5
  max_grad_norm: 0.5
  frame_stack: 4
