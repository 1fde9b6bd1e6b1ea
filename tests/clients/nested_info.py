"""Pendulum with one nested ``info`` entry from ``step``, registered for the worker
processes of TorchRL's batched ``GymEnv`` (``tests.clients.nested_info:NestedPendulum-v0``)."""

from __future__ import annotations

import gymnasium as gym


class NestedStepInfo(gym.Wrapper):
    """Adds ``info["terms"] = {"a": 1.0}`` to every step, as the take-off env's
    ``reward_terms``."""

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, {**info, "terms": {"a": 1.0}}


if "NestedPendulum-v0" not in gym.registry:
    gym.register("NestedPendulum-v0",
                 entry_point=lambda **kwargs: NestedStepInfo(gym.make("Pendulum-v1", **kwargs)))
