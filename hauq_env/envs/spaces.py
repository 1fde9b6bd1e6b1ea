"""The env's action and observation spaces."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from hauq_env.envs import task
from hauq_env.envs.history import stacked_high
from hauq_env.params import TerminationParams

__all__ = ["env_spaces"]


def env_spaces(term: TerminationParams, history: int = 1) -> tuple[spaces.Box, spaces.Box]:
    """Action and observation spaces (bounds: :func:`hauq_env.envs.task.observation_high`,
    once per frame of ``history``: :mod:`hauq_env.envs.history`)."""
    act = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
    high = stacked_high(task.observation_high(term), history)
    return act, spaces.Box(-high, high, dtype=np.float32)
