"""Evaluation: seeded rollouts, the control metrics, the disturbance-rejection protocols,
summaries and figures.

- :mod:`~hauq_env.evaluation.metrics`: per-episode control metrics of a trajectory;
- :mod:`~hauq_env.evaluation.protocol`: rollouts and the evaluation protocol (base, gust and
  quiet runs; the wind-gust grid), summaries with bootstrap intervals;
- :mod:`~hauq_env.evaluation.plots`: the figures (matplotlib, imported on demand).
"""

from hauq_env.evaluation.protocol import (
    DISTURBANCES_OFF,
    GUST_GRID,
    GUST_PROTOCOLS,
    GustGrid,
    GustProtocol,
    Policy,
    WindGustProtocol,
    bootstrap_ci,
    evaluate_gust_grid,
    evaluate_policy,
    run_episodes,
    summarize,
)

__all__ = [
    "Policy",
    "GustProtocol",
    "WindGustProtocol",
    "GUST_PROTOCOLS",
    "GUST_GRID",
    "GustGrid",
    "DISTURBANCES_OFF",
    "run_episodes",
    "evaluate_policy",
    "evaluate_gust_grid",
    "summarize",
    "bootstrap_ci",
]
