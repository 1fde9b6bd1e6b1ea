"""The learners of HAUQTakeoff-v0: stable-baselines3's API on two backends, PyTorch
(stable-baselines3, sb3-contrib) and JAX (sbx).

- :mod:`agents.algorithms`: the algorithms by name, each with its backend and twin;
- :mod:`agents.backends`: what differs between the backends, in one place;
- :mod:`agents.options`: the options of a training run (``TrainArgs``);
- :mod:`agents.vec_env`: ``SB3VecEnvAdapter``, an SB3 ``VecEnv`` over the native vector env;
- :mod:`agents.config`: rl-baselines3-zoo YAML hyperparameters (``hyperparams/``);
- :mod:`agents.training`: run folders, training and resume (``train.py``);
- :mod:`agents.callbacks`: take-off success rate on held-out seeds, best model, checkpoints;
- :mod:`agents.resume_state`, :mod:`agents.bundle`, :mod:`agents.run_folder`: what an
  exact resume needs, model folders, run folders' names;
- :mod:`agents.policy`: ``LearnedPolicy``, a trained model behind the ``predict`` protocol;
- :mod:`agents.registration`: one learned policy per algorithm in the policy registry
  (registered on ``import agents``, without importing torch);
- :mod:`agents.zoo`, :mod:`agents.zoo_export`, :mod:`agents.zoo_syntax`: the bridge to
  rl-baselines3-zoo.

The hyperparameter studies are a driver of their own above this package (:mod:`tuning`).
"""

from agents import registration  # noqa: F401  (registers the learned policies)
