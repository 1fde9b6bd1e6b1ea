"""A seeded single-env rollout under small random actions, for the env and scenario tests."""

from __future__ import annotations

import numpy as np

__all__ = ["_rollout"]


def _rollout(env, seed: int, n: int = 150, action_seed: int = 0):
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(action_seed)
    traj = [obs]
    rewards, infos = [], [info]
    for _ in range(n):
        a = rng.uniform(-0.3, 0.3, size=4).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        traj.append(obs)
        rewards.append(r)
        infos.append(info)
        if term or trunc:
            break
    return np.array(traj), np.array(rewards), infos
