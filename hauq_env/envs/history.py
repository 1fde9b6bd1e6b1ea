"""Observation history: the last ``k`` observations of each env, stacked.

The stacked observation of ``k`` frames is ``k`` observations side by side, oldest
first: frame ``j`` (``j = 0`` the oldest, ``j = k - 1`` the newest) occupies columns
``[j * OBS_DIM, (j + 1) * OBS_DIM)``, each laid out as
:data:`hauq_env.envs.task.OBSERVATION` (which already holds the previous action, so the
frames carry the last ``k`` actions as well). Frames from before the episode's first
observation are zeros. This is stable-baselines3's ``VecFrameStack`` layout over the
one-frame env (channels last), so a model trained on either reads the other (tested).

One helper, :class:`FrameHistory`, keeps the frames of a batch: the simulation uses it
for the env option ``history=k``, and a learned policy trained with history uses it to
stack the frames of a one-frame env (:class:`agents.policy.LearnedPolicy`).
"""

from __future__ import annotations

import numpy as np

__all__ = ["FrameHistory", "check_history", "stacked_high"]


def check_history(history: object) -> int:
    """``history`` as an int, or a one-line ``ValueError``/``TypeError``.

    Raises:
        TypeError: not an integer.
        ValueError: below 1.
    """
    if isinstance(history, (bool, np.bool_)) or not isinstance(history, (int, np.integer)):
        raise TypeError(f"history={history!r} must be a whole number of frames >= 1")
    if history < 1:
        raise ValueError(f"history={history!r} is outside the allowed range [1, inf) "
                         "(frames; 1 is the plain observation)")
    return int(history)


def stacked_high(high: np.ndarray, history: int) -> np.ndarray:
    """The bounds of ``history`` stacked frames: ``high`` repeated, ``(history * d,)``."""
    return np.tile(np.asarray(high), history)


class FrameHistory:
    """The last ``history`` frames of ``n`` envs.

    Args:
        n: batch size.
        history: frames kept (>= 1).
        dim: size of one frame.
    """

    def __init__(self, n: int, history: int, dim: int) -> None:
        self.history = check_history(history)
        self.dim = int(dim)
        self.frames = np.zeros((int(n), self.history * self.dim), dtype=np.float32)

    def reset(self, obs: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
        """Start the envs of ``mask`` (all if ``None``) anew with ``obs`` as their
        newest frame (their older frames become zeros).

        Args:
            obs: ``(n, dim)`` frames (only the rows of ``mask`` are read).
            mask: ``(n,)`` bool, or ``None``.

        Returns:
            ``(n, history * dim)`` float32, a copy of every env's stack.
        """
        rows = slice(None) if mask is None else np.asarray(mask, dtype=bool)
        self.frames[rows] = 0.0
        self.frames[rows, -self.dim:] = obs[rows]
        return self.frames.copy()

    def push(self, obs: np.ndarray) -> np.ndarray:
        """Append every env's newest frame ``obs`` ``(n, dim)``, dropping its oldest.

        Returns:
            ``(n, history * dim)`` float32, a copy of every env's stack.
        """
        if self.history > 1:
            self.frames[:, :-self.dim] = self.frames[:, self.dim:]
        self.frames[:, -self.dim:] = obs
        return self.frames.copy()
