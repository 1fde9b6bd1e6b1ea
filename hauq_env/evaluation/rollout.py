"""Seeded rollouts of a policy, batched over episodes, recorded as trajectories.

Episode ``i`` of a rollout is ``make_env(i).reset(seed=seeds[i])``. The policy is called
once per step on the batch of all episodes (``predict(obs (n, 22), episode_start=...)``);
episodes that ended keep feeding their last observation so the batch keeps its size, and
their outputs are dropped.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from hauq_env.evaluation.metrics import Trajectory

__all__ = ["Policy", "run_episodes"]


class Policy(Protocol):
    """stable-baselines3's prediction protocol (``reset``/``diagnostics`` optional)."""

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


def run_episodes(
    policy: Policy,
    make_env: Callable[[int], gym.Env],
    seeds: Sequence[int],
    on_episode_end: Callable[[], None] | None = None,
) -> list[Trajectory]:
    """Run one episode per seed, the policy batched over all of them.

    Args:
        policy: anything with SB3's ``predict``; ``reset()`` and ``diagnostics()``
            are used when present.
        make_env: episode index -> env (its kwargs may depend on the episode).
        seeds: reset seed of each episode.
        on_episode_end: called once per finished episode (progress bars).

    Returns:
        One :class:`~hauq_env.evaluation.metrics.Trajectory` per seed, in order.
    """
    envs = [make_env(i) for i in range(len(seeds))]
    first = [env.reset(seed=int(s)) for env, s in zip(envs, seeds, strict=True)]
    if hasattr(policy, "reset"):
        policy.reset()
    records, flags = _fly(policy, envs, np.stack([o for o, _ in first]), on_episode_end)
    out = [_trajectory(env, rec, info0, flag)
           for env, rec, (_, info0), flag in zip(envs, records, first, flags, strict=True)]
    for env in envs:
        env.close()
    return out


#: ``info`` entries recorded per step.
_STEP_KEYS = ("time", "position", "velocity", "attitude", "body_rates", "rotor_forces",
              "water_mass", "disturbance")


def _fly(policy: Policy, envs: list[gym.Env], obs: np.ndarray,
         on_episode_end: Callable[[], None] | None
         ) -> tuple[list[dict[str, list]], list[tuple[bool, bool]]]:
    """Step every env until each has ended, the policy called once per step on the whole
    batch; returns the per-step records and the (terminated, truncated) flags."""
    n = len(envs)
    rec: list[dict[str, list]] = [{k: [] for k in (*_STEP_KEYS, "actions", "estimate",
                                                   "command")} for _ in range(n)]
    active = np.ones(n, dtype=bool)
    flags = [(False, False)] * n
    start = np.ones(n, dtype=bool)
    while active.any():
        actions, _ = policy.predict(obs, episode_start=start, deterministic=True)
        start = np.zeros(n, dtype=bool)
        actions = np.asarray(actions).reshape(n, -1)
        diag = policy.diagnostics() if hasattr(policy, "diagnostics") else {}
        for i in np.flatnonzero(active):
            o, _, term, trunc, info = envs[i].step(actions[i])
            obs[i] = o
            r = rec[i]
            for k in _STEP_KEYS:
                r[k].append(info[k])
            r["actions"].append(actions[i])
            if "disturbance_estimate" in diag:
                r["estimate"].append(diag["disturbance_estimate"][i])
            if "attitude_command" in diag:
                r["command"].append(diag["attitude_command"][i])
            if term or trunc:
                active[i] = False
                flags[i] = (bool(term), bool(trunc))
                if on_episode_end is not None:
                    on_episode_end()
    return rec, flags


def _trajectory(env: gym.Env, r: dict[str, list], info0: dict[str, Any],
                flags: tuple[bool, bool]) -> Trajectory:
    """The :class:`Trajectory` of one recorded episode."""
    p = info0["scenario_params"]
    return Trajectory(
        time=np.asarray(r["time"]),
        position=np.asarray(r["position"]),
        velocity=np.asarray(r["velocity"]),
        attitude=np.asarray(r["attitude"]),
        body_rates=np.asarray(r["body_rates"]),
        rotor_forces=np.asarray(r["rotor_forces"]),
        water_mass=np.asarray(r["water_mass"]),
        disturbance=np.asarray(r["disturbance"]),
        start=np.asarray(info0["position"], dtype=float),
        target=np.array([p["target_x"], p["target_y"], p["target_z"]]),
        terminated=flags[0],
        truncated=flags[1],
        dt=env.unwrapped.sim.sim.control_dt,
        max_rotor_force=env.unwrapped.sim.vehicle.max_rotor_force,
        disturbance_estimate=np.asarray(r["estimate"]) if r["estimate"] else None,
        attitude_command=np.asarray(r["command"]) if r["command"] else None,
        actions=np.asarray(r["actions"]),
        scenario_params=dict(p),
    )
