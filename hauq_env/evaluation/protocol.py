"""Seeded evaluation: roll a policy out on single envs, record the true state,
and score it with :mod:`hauq_env.evaluation.metrics`, including the disturbance-rejection
protocol.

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
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from hauq_env import ENV_ID
from hauq_env.evaluation import metrics
from hauq_env.evaluation.metrics import Trajectory
from hauq_env.params import check_range
from hauq_env.scenarios import ScenarioConfig, make_scenario

__all__ = [
    "Policy",
    "GustProtocol",
    "WindGustProtocol",
    "GUST_PROTOCOLS",
    "GUST_GRID",
    "GustGrid",
    "evaluate_gust_grid",
    "DISTURBANCES_OFF",
    "run_episodes",
    "evaluate_policy",
    "summarize",
    "bootstrap_ci",
]


class Policy(Protocol):
    """stable-baselines3's prediction protocol (``reset``/``diagnostics`` optional)."""

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


@dataclass(frozen=True)
class GustProtocol:
    """A 1-cosine gust pulse injected once the vehicle hovers.

    Attributes:
        amplitude: peak force [N]. direction: world frame unit vector.
        duration: [s]. start: [s] (after the climb has settled).
    """

    amplitude: float
    direction: tuple[float, float, float]
    duration: float
    start: float

    def overrides(self) -> dict[str, Any]:
        return {
            "gust_pulse_amplitude": self.amplitude,
            "gust_pulse_direction": self.direction,
            "gust_pulse_duration": self.duration,
            "gust_pulse_start": self.start,
        }


@dataclass(frozen=True)
class WindGustProtocol:
    """A 1-cosine *wind* gust (physical mode only: it acts through the air drag).

    Attributes:
        speed: peak wind speed V_m [m/s]. direction: world frame unit vector.
        duration: T_g [s]. start: [s].
        step: the step form (rises over T_g, then holds V_m) instead of the pulse.
    """

    speed: float
    direction: tuple[float, float, float]
    duration: float
    start: float
    step: bool = False

    def overrides(self) -> dict[str, Any]:
        return {
            "wind_gust_speed": self.speed,
            "wind_gust_direction": self.direction,
            "wind_gust_duration": self.duration,
            "wind_gust_start": self.start,
            "wind_gust_step": 1.0 if self.step else 0.0,
        }


#: Named gust protocols for ``evaluate.py --gust`` (``"none"`` skips the gust runs). The
#: force pulses work in every scenario; ``wind-*`` only in the physical ones (V_m and T_g
#: from the MIL-F-8785C test grid of physical-model.md section 6).
GUST_PROTOCOLS: dict[str, GustProtocol | WindGustProtocol | None] = {
    "standard": GustProtocol(30.0, (1.0, 0.0, 0.0), 0.5, 3.0),
    "lateral-y": GustProtocol(30.0, (0.0, 1.0, 0.0), 0.5, 3.0),
    "vertical": GustProtocol(30.0, (0.0, 0.0, -1.0), 0.5, 3.0),
    "strong": GustProtocol(60.0, (1.0, 0.0, 0.0), 0.5, 3.0),
    "wind-5ms": WindGustProtocol(5.0, (1.0, 0.0, 0.0), 1.0, 3.0),
    "wind-5ms-vertical": WindGustProtocol(5.0, (0.0, 0.0, -1.0), 0.5, 3.0),
    "none": None,
}


@dataclass(frozen=True)
class GustGrid:
    """The 1-cosine wind-gust test grid of physical-model.md section 6 (MIL-F-8785C
    discrete gust, step form): every peak speed x rise time x axis, one gust per run.

    Attributes:
        speeds: V_m [m/s]. durations: T_g [s].
        axes: label -> world unit vector (``z`` blows down, towards the water).
        start: gust start [s] (after the climb has settled).
        episode_steps: episode length [steps] (8 s: the slowest gust then holds its
            peak for 3 s).
    """

    speeds: tuple[float, ...] = (1.0, 3.0, 5.0)
    durations: tuple[float, ...] = (0.5, 1.0, 2.0)
    axes: tuple[tuple[str, tuple[float, float, float]], ...] = (
        ("x", (1.0, 0.0, 0.0)), ("y", (0.0, 1.0, 0.0)), ("z", (0.0, 0.0, -1.0)))
    start: float = 3.0
    episode_steps: int = 800

    def __post_init__(self) -> None:
        if not (self.speeds and self.durations and self.axes):
            raise ValueError("a GustGrid needs at least one speed, duration and axis")
        check_range("start", self.start, 0.0)
        if int(self.episode_steps) != self.episode_steps or self.episode_steps < 1:
            raise ValueError(f"episode_steps={self.episode_steps!r} is outside the allowed "
                             "range [1, inf) (an integer)")

    def cells(self) -> list[tuple[str, WindGustProtocol]]:
        """(axis label, protocol) of every cell, axis-major."""
        return [(label, WindGustProtocol(v, d, t, self.start, step=True))
                for label, d in self.axes for v in self.speeds for t in self.durations]


#: The grid ``evaluate.py --gust-grid`` runs.
GUST_GRID = GustGrid()


#: Overrides that switch the paper scenarios' disturbances off (water and drainage
#: stay); each scenario class has its own (``ScenarioConfig.DISTURBANCES_OFF``,
#: ``PhysicalScenarioConfig.DISTURBANCES_OFF``).
DISTURBANCES_OFF = ScenarioConfig.DISTURBANCES_OFF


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
    n = len(envs)
    first = [env.reset(seed=int(s)) for env, s in zip(envs, seeds, strict=True)]
    obs = np.stack([o for o, _ in first])
    if hasattr(policy, "reset"):
        policy.reset()
    keys = ("time", "position", "velocity", "attitude", "body_rates", "rotor_forces",
            "water_mass", "disturbance")
    rec: list[dict[str, list]] = [{k: [] for k in (*keys, "actions", "estimate", "command")}
                                  for _ in range(n)]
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
            for k in keys:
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
    out = []
    for i, env in enumerate(envs):
        r, (_, info0) = rec[i], first[i]
        p = info0["scenario_params"]
        out.append(Trajectory(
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
            terminated=flags[i][0],
            truncated=flags[i][1],
            dt=env.unwrapped.sim.sim.control_dt,
            max_rotor_force=env.unwrapped.sim.vehicle.max_rotor_force,
            disturbance_estimate=np.asarray(r["estimate"]) if r["estimate"] else None,
            attitude_command=np.asarray(r["command"]) if r["command"] else None,
            actions=np.asarray(r["actions"]),
            scenario_params=dict(p),
        ))
        env.close()
    return out


def evaluate_policy(
    policy: Policy,
    scenario: str,
    n_episodes: int,
    seed: int = 0,
    gust: GustProtocol | WindGustProtocol | None = GUST_PROTOCOLS["standard"],
    env_kwargs: dict[str, Any] | None = None,
    on_episode_end: Callable[[], None] | None = None,
) -> tuple[list[dict[str, float]], list[Trajectory]]:
    """The full protocol (module docstring) for ``n_episodes`` seeded episodes.

    Returns:
        Per-episode metric dicts (with the episode's ``seed``) and the base
        trajectories.
    """
    kw = dict(env_kwargs or {})
    seeds = [seed + i for i in range(n_episodes)]

    def make(**extra: Any) -> Callable[[int], gym.Env]:
        return lambda i: gym.make(ENV_ID, scenario=scenario, **{**kw, **extra})

    base = run_episodes(policy, make(), seeds, on_episode_end)
    rows = [{"seed": float(s), **metrics.episode_metrics(t)} for s, t in zip(seeds, base,
                                                                          strict=True)]
    if gust is not None:
        gusty = run_episodes(policy, make(**gust.overrides()), seeds, on_episode_end)
        for row, g, b in zip(rows, gusty, base, strict=True):
            row.update(metrics.gust_metrics(g, b, gust.start))
    config_cls = type(make_scenario(scenario))
    quiet_kwargs = [{**config_cls.overrides_from_record(t.scenario_params),
                     **config_cls.DISTURBANCES_OFF} for t in base]
    quiet = run_episodes(
        policy, lambda i: gym.make(ENV_ID, scenario=scenario, **{**kw, **quiet_kwargs[i]}),
        seeds, on_episode_end)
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


def bootstrap_ci(values: np.ndarray, n_resamples: int = 2000, seed: int = 0,
                 level: float = 0.95) -> tuple[float, float]:
    """Percentile bootstrap confidence interval of the mean (NaNs dropped)."""
    v = np.asarray(values, dtype=float)
    v = v[~np.isnan(v)]
    if v.size == 0:
        return math.nan, math.nan
    if v.size == 1:
        return float(v[0]), float(v[0])
    rng = np.random.default_rng(seed)
    means = rng.choice(v, size=(n_resamples, v.size), replace=True).mean(axis=1)
    lo, hi = np.quantile(means, [(1 - level) / 2, (1 + level) / 2])
    return float(lo), float(hi)


def summarize(rows: list[dict[str, float]]) -> dict[str, dict[str, Any]]:
    """metric -> {mean, std, ci95: [lo, hi], n, n_nan} over episodes (NaNs excluded)."""
    names = [k for k in rows[0] if k != "seed"] if rows else []
    for r in rows:
        names += [k for k in r if k not in names and k != "seed"]
    out: dict[str, dict[str, Any]] = {}
    for k in names:
        v = np.array([r.get(k, math.nan) for r in rows], dtype=float)
        ok = v[~np.isnan(v)]
        out[k] = {
            "mean": float(ok.mean()) if ok.size else math.nan,
            "std": float(ok.std(ddof=1)) if ok.size > 1 else (0.0 if ok.size else math.nan),
            "ci95": list(bootstrap_ci(v)),
            "n": int(ok.size),
            "n_nan": int(v.size - ok.size),
        }
    return out
