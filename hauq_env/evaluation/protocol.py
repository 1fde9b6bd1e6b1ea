"""The evaluation protocol: score a policy on seeded episodes with
:mod:`hauq_env.evaluation.metrics`, including the disturbance-rejection runs.

Episode ``i`` of an evaluation with seed ``s`` is ``reset(seed=s + i)`` of its own
``HAUQTakeoff-v0`` env: the same draws for every policy. All episodes fly at once, env
``i`` of one native vector env each, the policy called once per step on the whole batch
(``engine="vector"``, the default); ``engine="single"`` flies the same episodes on
``gym.make`` envs, one per episode, with the same results bit for bit
(:mod:`hauq_env.evaluation.rollout`).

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

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from hauq_env import ENV_ID, MAX_EPISODE_STEPS
from hauq_env.evaluation import metrics
from hauq_env.evaluation.disturbances import (
    GUST_GRID,
    GUST_PROTOCOLS,
    GustGrid,
    GustProtocol,
    WindGustProtocol,
)
from hauq_env.evaluation.metrics import Trajectory
from hauq_env.evaluation.rollout import Policy, PolicyError, run_episodes, run_episodes_vector
from hauq_env.evaluation.summary import bootstrap_ci, finite_mean
from hauq_env.scenarios import DistributionConfig, make_scenario

__all__ = ["evaluate_policy", "evaluate_gust_grid", "ENGINES"]

#: The rollout engines (see the module docstring).
ENGINES = ("vector", "single")


def _runner(policy: Policy, scenario: DistributionConfig, seeds: list[int],
            kw: dict[str, Any], engine: str, on_episode_end: Callable[[], None] | None
            ) -> Callable[..., list[Trajectory]]:
    """``fly(extra, replay)``: the seeded episodes with the env overrides ``extra`` added
    to ``kw``, and with episode ``i`` given exactly the draw ``replay[i]`` (a record)."""
    if engine not in ENGINES:
        raise ValueError(f"engine={engine!r} is unknown; valid: {', '.join(ENGINES)}")
    steps = kw.get("max_episode_steps", MAX_EPISODE_STEPS)
    base = {k: v for k, v in kw.items() if k != "max_episode_steps"}
    config_cls = type(scenario)

    def fly(extra: dict[str, Any] | None = None,
            replay: list[dict[str, float]] | None = None,
            run: str = "base") -> list[Trajectory]:
        try:
            return _fly(extra, replay)
        except PolicyError as exc:
            exc.run = exc.run or run
            raise

    def _fly(extra: dict[str, Any] | None,
             replay: list[dict[str, float]] | None) -> list[Trajectory]:
        env_kw = {**base, **(extra or {})}
        if engine == "vector":
            if replay is not None:
                env_kw = {**config_cls.overrides_from_records(replay), **env_kw}
            return run_episodes_vector(policy, seeds, scenario, env_kw, steps, on_episode_end)
        per = ([config_cls.overrides_from_record(r) for r in replay] if replay is not None
               else [{} for _ in seeds])
        return run_episodes(policy, lambda i: gym.make(ENV_ID, scenario=scenario,
                                                       max_episode_steps=steps,
                                                       **{**per[i], **env_kw}),
                            seeds, on_episode_end)

    return fly


def evaluate_policy(
    policy: Policy,
    scenario: str | DistributionConfig,
    n_episodes: int,
    seed: int = 0,
    gust: GustProtocol | WindGustProtocol | None = GUST_PROTOCOLS["standard"],
    env_kwargs: dict[str, Any] | None = None,
    on_episode_end: Callable[[], None] | None = None,
    on_run: Callable[[str, list[Trajectory]], None] | None = None,
    engine: str = "vector",
    quiet: bool = True,
) -> tuple[list[dict[str, float]], list[Trajectory]]:
    """The full protocol (module docstring) for ``n_episodes`` seeded episodes.

    Args:
        scenario: a registered name or a config object (resolved once, here).
        gust: the gust run's protocol (``None``: no gust run).
        on_run: called with each run's name (``"base"``, ``"gust"``, ``"quiet"``) and its
            trajectories as soon as the run is flown (videos, custom figures).
        engine: ``"vector"`` (all episodes on one native vector env) or ``"single"``
            (one ``gym.make`` env per episode); the same results.
        quiet: fly the quiet run (``disturbance_rejection_ratio``).

    Returns:
        Per-episode metric dicts (with the episode's ``seed``) and the base
        trajectories.
    """
    config = make_scenario(scenario)
    seeds = [seed + i for i in range(n_episodes)]
    fly = _runner(policy, config, seeds, dict(env_kwargs or {}), engine, on_episode_end)
    report = on_run or (lambda name, trajectories: None)
    base = fly()
    report("base", base)
    rows = [{"seed": float(s), **metrics.episode_metrics(t)} for s, t in zip(seeds, base,
                                                                          strict=True)]
    if gust is not None:
        gusty = fly(gust.overrides(), run="gust")
        report("gust", gusty)
        for row, g, b in zip(rows, gusty, base, strict=True):
            row.update(metrics.gust_metrics(g, b, gust.start))
    if quiet:  # each episode's own draw, with the scenario's disturbances off
        calm = fly(config.DISTURBANCES_OFF, replay=[t.scenario_params for t in base],
                   run="quiet")
        report("quiet", calm)
        for row, b, q in zip(rows, base, calm, strict=True):
            row["disturbance_rejection_ratio"] = metrics.rejection_ratio(b, q)
    return rows, base


def evaluate_gust_grid(
    policy: Policy,
    scenario: str | DistributionConfig,
    n_episodes: int,
    seed: int = 0,
    grid: GustGrid = GUST_GRID,
    env_kwargs: dict[str, Any] | None = None,
    on_episode_end: Callable[[], None] | None = None,
    engine: str = "vector",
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
    fly = _runner(policy, make_scenario(scenario), seeds, kw, engine, on_episode_end)
    base = fly(run="gust-grid base")
    base_crashed = float(np.mean([t.terminated for t in base]))
    rows = []
    for axis, protocol in grid.cells():
        gusty = fly(protocol.overrides(), run="gust-grid")
        per = [metrics.gust_metrics(g, b, protocol.start)
               for g, b in zip(gusty, base, strict=True)]
        peak = np.array([m["gust_peak_deviation_m"] for m in per])
        rec = np.array([m["gust_recovery_time_s"] for m in per])
        lo, hi = bootstrap_ci(peak)
        rows.append({
            "axis": axis, "speed_m_s": protocol.speed, "duration_s": protocol.duration,
            "episodes": n_episodes,
            "gust_peak_deviation_m": finite_mean(peak),
            "gust_peak_deviation_m_lo": lo, "gust_peak_deviation_m_hi": hi,
            "gust_recovery_time_s": finite_mean(rec),
            "recovered": float(np.mean(np.isfinite(rec))),
            "gust_crashed": float(np.mean([m["gust_crashed"] for m in per])),
            "base_crashed": base_crashed,
        })
    return rows
