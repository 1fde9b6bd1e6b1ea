"""stable-baselines3 agents for HAUQTakeoff-v0.

- :mod:`agents.vec_env`: ``SB3VecEnvAdapter``, an SB3 ``VecEnv`` over the native vector env;
- :mod:`agents.config`: rl-baselines3-zoo YAML hyperparameters (``hyperparams/``);
- :mod:`agents.training`: run folders, training and resume (``train.py``);
- :mod:`agents.callbacks`: take-off success rate on held-out seeds, best model;
- :mod:`agents.policy`: ``LearnedPolicy``, a trained model behind the ``predict`` protocol;
- :mod:`agents.registration`: one learned policy per algorithm in the policy registry
  (registered on ``import agents``, without importing torch).
"""

from agents import registration  # noqa: F401  (registers the learned policies)
