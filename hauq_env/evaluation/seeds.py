"""The seed ranges of the benchmark protocol, in one place.

Episode ``i`` of an evaluation with seed ``s`` is ``reset(seed=s + i)``; training env
``j`` of a run with seed ``s`` is seeded ``s + j``. The ranges keep the three uses apart:

- training seeds (run seed + env index) stay below :data:`TEST_SEED_MIN`;
- test episodes of a benchmark sweep start at or above :data:`TEST_SEED_MIN`;
- the held-out episodes of the training-time evaluation are
  ``EVAL_SEED_OFFSET + i``, ``i`` below :data:`MAX_EPISODES`.
"""

from __future__ import annotations

__all__ = ["TEST_SEED_MIN", "EVAL_SEED_OFFSET", "MAX_EPISODES", "EVAL_SEED_END"]

#: Test seeds of a sweep start at or above this: clear of every training seed.
TEST_SEED_MIN = 100_000
#: Held-out seeds of the training-time evaluation start here.
EVAL_SEED_OFFSET = 1_000_000
#: Most episodes one evaluation flies (every episode's metrics are kept for its summary),
#: and so the width of the held-out seed range.
MAX_EPISODES = 100_000
#: The held-out seeds are ``[EVAL_SEED_OFFSET, EVAL_SEED_END)``.
EVAL_SEED_END = EVAL_SEED_OFFSET + MAX_EPISODES
