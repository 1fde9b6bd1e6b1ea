"""Sanity floors: policies any controller must beat."""

from __future__ import annotations

from typing import Any

import numpy as np

from baselines.common import NominalModel

__all__ = ["ZeroPolicy", "RandomPolicy"]


class ZeroPolicy:
    """All rotors off (action -1): the vehicle sinks."""

    def __init__(self, model: NominalModel) -> None:
        self.model = model

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation)
        shape = (4,) if obs.ndim == 1 else (obs.shape[0], 4)
        return np.full(shape, -1.0, dtype=np.float32), state


class RandomPolicy:
    """Uniform random actions in [-1, 1] from its own seeded generator."""

    def __init__(self, model: NominalModel, seed: int = 0) -> None:
        self.model = model
        self._seed = seed
        self.reset()

    def reset(self) -> None:
        self._rng = np.random.default_rng(self._seed)

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation)
        shape = (4,) if obs.ndim == 1 else (obs.shape[0], 4)
        return self._rng.uniform(-1.0, 1.0, size=shape).astype(np.float32), state
