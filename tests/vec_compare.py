"""Two stable-baselines3 ``VecEnv`` stepped side by side must agree step for step."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["assert_same_vec_envs"]


def assert_same_vec_envs(ours, theirs, actions: Callable[[int], np.ndarray], steps: int,
                         seed: int) -> int:
    """Seed both with ``seed``, reset, and step both with ``actions(k)``: observations,
    rewards (and their dtype), dones, terminal observations and ``TimeLimit.truncated``
    must be equal. Returns how many episode ends were compared."""
    ours.seed(seed)
    theirs.seed(seed)
    np.testing.assert_array_equal(ours.reset(), theirs.reset())
    ends = 0
    for k in range(steps):
        a = actions(k)
        o1, r1, d1, i1 = ours.step(a)
        o2, r2, d2, i2 = theirs.step(a)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
        assert r1.dtype == r2.dtype
        np.testing.assert_array_equal(d1, d2)
        for x, y in zip(i1, i2, strict=True):
            assert ("terminal_observation" in x) == ("terminal_observation" in y)
            if "terminal_observation" in x:
                ends += 1
                np.testing.assert_array_equal(x["terminal_observation"],
                                              y["terminal_observation"])
                assert x["TimeLimit.truncated"] == y["TimeLimit.truncated"]
    return ends
