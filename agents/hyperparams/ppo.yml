# PPO hyperparameters, rl-baselines3-zoo format: keyed by env id; zoo keys (n_envs,
# n_timesteps, normalize, policy) mixed with stable-baselines3 PPO arguments. The zoo
# trains from this file unchanged (python -m rl_zoo3.train --conf-file ...); train.py
# reads policy_kwargs with a restricted parser (literals and nn.<activation>, no eval).
HAUQTakeoff-v0:
  n_envs: 32
  n_timesteps: 3000000
  normalize:
    norm_obs: true
    norm_reward: true
    clip_obs: 10.0
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh,
    log_std_init=-0.5)"
  n_steps: 256
  batch_size: 2048
  n_epochs: 10
  learning_rate: 3.0e-4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  # An entropy bonus: without it seed 1 stayed in a hover 0.3 m off target for 6 M steps;
  # with it seeds 0, 1, 2 (and 3) pass 90 % held-out success by 2 M (README).
  ent_coef: 0.005
  vf_coef: 0.5
  max_grad_norm: 0.5
