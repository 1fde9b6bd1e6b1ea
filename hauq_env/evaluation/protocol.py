"""The evaluation protocol: score a policy on seeded episodes with
:mod:`hauq_env.evaluation.metrics`, including the disturbance-rejection runs.

Episode ``i`` of an evaluation with seed ``s`` is ``env.reset(seed=s + i)`` of a
fresh ``gym.make("HAUQTakeoff-v0", scenario=...)``: the same draws for every
policy. The policy is called once per step on the batch of all episodes
(``predict(obs (n, 22), episode_start=...)``); episodes that ended keep feeding
their last observation so the batch keeps its size, and their outputs are dropped.

Protocol, per episode and policy (three runs of the same seed):

1. *base*: the scenario as drawn -> all per-episode metrics;
2. *gust*: the same, plus a 1-cosine force pulse (:data:`GUST_PROTOCOLS`) ->
   ``gust_peak_deviation_m`` (largest |p_gust - p_base| after the pulse starts)
   and ``gust_recovery_time_s`` (pulse start to settling back into the band);
   only the pulse differs, the draws and noise are the same;
3. *quiet*: the same draw with the scenario's disturbances off (velocity and
   rate coupling, waves, gusts, noise; water and drainage kept) ->
   ``disturbance_rejection_ratio`` = hover RMS error (t in [2, 5] s) of base
   over that of quiet.

Physical mode only, :func:`evaluate_gust_grid`: the wind-gust test grid
(:data:`GUST_GRID`, step-form 1-cosine gusts over peak speed x rise time x axis),
each cell against the same episodes without the gust, on 8 s episodes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from hauq_env import ENV_ID
from hauq_env.evaluation import metrics
from hauq_env.evaluation.disturbances import (
    GUST_GRID,
    GUST_PROTOCOLS,
    GustGrid,
    GustProtocol,
    WindGustProtocol,
)
from hauq_env.evaluation.metrics import Trajectory
from hauq_env.evaluation.rollout import Policy, run_episodes
from hauq_env.evaluation.summary import bootstrap_ci
from hauq_env.scenarios import make_scenario

__all__ = ["evaluate_policy", "evaluate_gust_grid"]


def evaluate_policy(
    policy: Policy,
    scenario: str,
    n_episodes: int,
    seed: int = 0,
    gust: GustProtocol | WindGustProtocol | None = GUST_PROTOCOLS["standard"],
    env_kwargs: dict[str, Any] | None = None,
    on_episode_end: Callable[[], None] | None = None,
    on_run: Callable[[str, list[Trajectory]], None] | None = None,
) -> tuple[list[dict[str, float]], list[Trajectory]]:
    """The full protocol (module docstring) for ``n_episodes`` seeded episodes.

    Args:
        on_run: called with each run's name (``"base"``, ``"gust"``, ``"quiet"``) and its
            trajectories as soon as the run is flown (videos, custom figures).

    Returns:
        Per-episode metric dicts (with the episode's ``seed``) and the base
        trajectories.
    """
    kw = dict(env_kwargs or {})
    seeds = [seed + i for i in range(n_episodes)]

    def make(**extra: Any) -> Callable[[int], gym.Env]:
        return lambda i: gym.make(ENV_ID, scenario=scenario, **{**kw, **extra})

    report = on_run or (lambda name, trajectories: None)
    base = run_episodes(policy, make(), seeds, on_episode_end)
    report("base", base)
    rows = [{"seed": float(s), **metrics.episode_metrics(t)} for s, t in zip(seeds, base,
                                                                          strict=True)]
    if gust is not None:
        gusty = run_episodes(policy, make(**gust.overrides()), seeds, on_episode_end)
        report("gust", gusty)
        for row, g, b in zip(rows, gusty, base, strict=True):
            row.update(metrics.gust_metrics(g, b, gust.start))
    config_cls = type(make_scenario(scenario))
    quiet_kwargs = [{**config_cls.overrides_from_record(t.scenario_params),
                     **config_cls.DISTURBANCES_OFF} for t in base]
    quiet = run_episodes(
        policy, lambda i: gym.make(ENV_ID, scenario=scenario, **{**kw, **quiet_kwargs[i]}),
        seeds, on_episode_end)
    report("quiet", quiet)
    for row, b, q in zip(rows, base, quiet, strict=True):
        row["disturbance_rejection_ratio"] = metrics.rejection_ratio(b, q)
    return rows, base


def evaluate_gust_grid(
    policy: Policy,
    scenario: str,
    n_episodes: int,
    seed: int = 0,
    grid: GustGrid = GUST_GRID,
    env_kwargs: dict[str, Any] | None = None,
    on_episode_end: Callable[[], None] | None = None,
) -> list[dict[str, Any]]:
    """Every cell of ``grid`` on the same seeded episodes, each against the same
    episodes without the gust (:func:`hauq_env.evaluation.metrics.gust_metrics`).

    Returns:
        One row per cell: ``axis``, ``speed_m_s``, ``duration_s``, ``episodes``, the
        mean ``gust_peak_deviation_m`` and its 95 % CI (``_lo``, ``_hi``), the mean
        ``gust_recovery_time_s`` over the episodes that recovered, ``recovered`` (the
        share back in the band to the end) and ``gust_crashed`` (share); ``base_crashed``
        is the share of the gust-free runs that crashed.
    """
    kw = {**(env_kwargs or {}), "max_episode_steps": grid.episode_steps}
    seeds = [seed + i for i in range(n_episodes)]

    def make(**extra: Any) -> Callable[[int], gym.Env]:
        return lambda i: gym.make(ENV_ID, scenario=scenario, **{**kw, **extra})

    base = run_episodes(policy, make(), seeds, on_episode_end)
    base_crashed = float(np.mean([t.terminated for t in base]))
    rows = []
    for axis, protocol in grid.cells():
        gusty = run_episodes(policy, make(**protocol.overrides()), seeds, on_episode_end)
        per = [metrics.gust_metrics(g, b, protocol.start)
               for g, b in zip(gusty, base, strict=True)]
        peak = np.array([m["gust_peak_deviation_m"] for m in per])
        rec = np.array([m["gust_recovery_time_s"] for m in per])
        lo, hi = bootstrap_ci(peak)
        rows.append({
            "axis": axis, "speed_m_s": protocol.speed, "duration_s": protocol.duration,
            "episodes": n_episodes,
            "gust_peak_deviation_m": float(np.nanmean(peak)) if np.isfinite(peak).any()
            else math.nan,
            "gust_peak_deviation_m_lo": lo, "gust_peak_deviation_m_hi": hi,
            "gust_recovery_time_s": float(np.nanmean(rec)) if np.isfinite(rec).any()
            else math.nan,
            "recovered": float(np.mean(np.isfinite(rec))),
            "gust_crashed": float(np.mean([m["gust_crashed"] for m in per])),
            "base_crashed": base_crashed,
        })
    return rows
