"""The names of a training run folder's files and slots, in one place (torch-free).

A run folder ``runs/<algo>/<env>__<algo>__<seed>__<time>/`` holds::

    config.yml        algorithm, env id, scenario, resolved hyperparameters
    args.yml          the run's settings (agents.options.TrainArgs; restored on resume)
    command.txt       the command that started it
    manifest.json     command, versions, git commit, machine, time
    evaluations.csv   held-out success rate and metrics at every evaluation
    wall_time_s.txt   the training's wall time, written at its end
    checkpoints/step-<timesteps>/   model + statistics (+ replay buffer) bundles
    best/step-<timesteps>/          the best model so far (held-out success)
    final/step-<timesteps>/         the model at the end of training
    tb/               TensorBoard logs
"""

from __future__ import annotations

__all__ = ["CONFIG", "ARGS", "COMMAND", "MANIFEST", "EVALUATIONS", "WALL_TIME",
           "CHECKPOINTS", "BEST", "FINAL", "TENSORBOARD", "ZOO_BEST_MODEL", "ZOO_STATS"]

CONFIG = "config.yml"
ARGS = "args.yml"
COMMAND = "command.txt"
MANIFEST = "manifest.json"
EVALUATIONS = "evaluations.csv"
WALL_TIME = "wall_time_s.txt"
#: The slots: folders of bundles (agents.bundle).
CHECKPOINTS, BEST, FINAL = "checkpoints", "best", "final"
TENSORBOARD = "tb"
#: rl-baselines3-zoo's names for the best model and its pickled statistics: the layout
#: agents.zoo_export writes, and the older layout of these run folders, which loading refuses.
ZOO_BEST_MODEL, ZOO_STATS = "best_model.zip", "vecnormalize.pkl"
