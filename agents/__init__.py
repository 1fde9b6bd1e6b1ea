"""stable-baselines3 agents (PPO, SAC): hyperparameters, env construction and run
folders. Planned in issue #4."""
