"""Evaluation: seeded rollouts, the control metrics, the disturbance-rejection protocols,
summaries and figures.

- :mod:`~hauq_env.evaluation.metrics`: per-episode control metrics of a trajectory;
- :mod:`~hauq_env.evaluation.rollout`: seeded rollouts batched over episodes;
- :mod:`~hauq_env.evaluation.disturbances`: the gust protocols and the wind-gust grid;
- :mod:`~hauq_env.evaluation.protocol`: the evaluation protocol (base, gust and quiet runs;
  the wind-gust grid runs);
- :mod:`~hauq_env.evaluation.seeds`: the training, test and held-out seed ranges;
- :mod:`~hauq_env.evaluation.summary`: summaries with bootstrap intervals;
- :mod:`~hauq_env.evaluation.results`: flying a policy's episodes in batches and the
  files of an evaluation (``episodes.csv``, a results folder);
- :mod:`~hauq_env.evaluation.plots`, :mod:`~hauq_env.evaluation.video`: the figures and
  videos (matplotlib and imageio, imported on demand);
- :mod:`~hauq_env.evaluation.options`: ``evaluate.py``'s options.
"""

from hauq_env.evaluation.disturbances import (
    DISTURBANCES_OFF,
    GUST_GRID,
    GUST_PROTOCOLS,
    GustGrid,
    GustProtocol,
    WindGustProtocol,
)
from hauq_env.evaluation.protocol import ENGINES, evaluate_gust_grid, evaluate_policy
from hauq_env.evaluation.rollout import Policy, run_episodes, run_episodes_vector
from hauq_env.evaluation.summary import bootstrap_ci, summarize

__all__ = [
    "Policy",
    "GustProtocol",
    "WindGustProtocol",
    "GUST_PROTOCOLS",
    "GUST_GRID",
    "GustGrid",
    "DISTURBANCES_OFF",
    "run_episodes",
    "run_episodes_vector",
    "evaluate_policy",
    "ENGINES",
    "evaluate_gust_grid",
    "summarize",
    "bootstrap_ci",
]
