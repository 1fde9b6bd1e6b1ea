"""Statistics of a sweep over training seeds, with ``rliable`` (Agarwal et al., 2021).

A *run* is one trained model (one trial); its *score* on a test scenario and metric is the
mean of that metric over the test episodes it flew (NaN episodes left out: a take-off that
never settles has no settle time). Trials of the same algorithm, variant and training
scenario form a *group* (``ppo-default-randomized``); their seeds are the runs.

- **Learned groups**: IQM, median and mean of the run scores with 95 % stratified
  bootstrap confidence intervals over runs (``rliable.library.get_interval_estimates``;
  interval kind ``"runs"``).
- **Controllers** have no training seeds: one deterministic controller is one run. Their
  IQM, median and mean are taken over test episodes, with a bootstrap over episodes
  (interval kind ``"episodes"``); the report's tables show the mean (the one run's score:
  the IQM of a binary outcome over episodes would trim its failures away). The two kinds
  are reported side by side with their kind named, never pooled.
- **Probability of improvement** ``P(X > Y)`` (``rliable.metrics.probability_of_improvement``,
  Mann-Whitney with ties counted 1/2) on run scores, oriented so that larger means better
  (every metric but ``success`` is better when smaller). A controller enters as one run
  (its test mean); the interval bootstraps the learned side's runs (``"runs"``). Two
  controllers, one run each, are compared on a scenario over their test episodes (the
  chance that an episode of one beats an episode of the other, bootstrapped over episodes:
  ``"episodes"``); over all scenarios, by the mean of those per-scenario probabilities
  (no interval, ``"none"``).
- **Performance profiles** of the success rate: the fraction of runs whose success rate
  on a test scenario exceeds tau, pooled over test scenarios, with bootstrap bands.
- **Sample-efficiency curves**: the IQM over a group's runs of the training-time held-out
  success rate at each evaluation, against timesteps and against wall-clock seconds (the
  runs' mean wall time at that evaluation), with stratified bootstrap bands.

Every bootstrap is seeded (``seed``; rliable resamples with numpy's global generator, which
is seeded for each call and restored after it), so a report is reproducible.
"""

from __future__ import annotations

import contextlib
import math
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from hauq_env.evaluation.summary import BOOTSTRAP_REPS

__all__ = ["HIGHER_IS_BETTER", "group_of", "run_score", "iqm", "improvement_probability",
           "aggregate", "improvement", "success_profiles", "sample_efficiency"]

#: Metrics where larger is better; every other metric is better when smaller.
HIGHER_IS_BETTER = frozenset({"success"})
_STATS = ("iqm", "median", "mean")


def group_of(trial: Mapping[str, Any]) -> str:
    """``<algo>-<variant>-<training scenario>``: the trials whose seeds are its runs."""
    return f"{trial['algo']}-{trial['variant']}-{trial['scenario']}"


def run_score(values: np.ndarray | list[float]) -> float:
    """A run's score: the mean of its episode values, NaN episodes left out (NaN if all
    are)."""
    values = np.asarray(values, dtype=float)
    finite = values[~np.isnan(values)]
    return float(finite.mean()) if finite.size else math.nan


def iqm(scores: np.ndarray) -> float:
    """The interquartile mean of every score (``rliable.metrics.aggregate_iqm``: scipy's
    25 % ``trim_mean`` over all entries, the same operations without scipy's per-call
    checks, which cost 50x the statistic inside a bootstrap of BOOTSTRAP_REPS samples)."""
    a = np.ravel(scores)
    cut = int(0.25 * a.size)
    return float(np.mean(np.partition(a, (cut, a.size - cut - 1))[cut:a.size - cut]))


def improvement_probability(x: np.ndarray, y: np.ndarray) -> float:
    """``P(X > Y)`` averaged over tasks (``rliable.metrics.probability_of_improvement``:
    the Mann-Whitney U of each task's runs over ``runs_x * runs_y``, ties counted 1/2),
    from every pair of runs at once.

    Args:
        x, y: ``(runs_x, tasks)`` and ``(runs_y, tasks)`` scores.
    """
    a, b = x[:, None, :], y[None, :, :]
    pairs = x.shape[0] * y.shape[0]
    u = np.sum(a > b, axis=(0, 1)) + 0.5 * np.sum(a == b, axis=(0, 1))
    return float(np.mean(u / pairs))


def _three(x: np.ndarray) -> np.ndarray:
    """IQM (rliable's), median and mean of an ``(n, 1)`` array of one task's scores.

    (rliable's ``aggregate_median`` is the median over *tasks* of the per-task mean; over
    the runs of one task it is the median that is wanted.) One sort serves all three: the
    bootstrap calls this BOOTSTRAP_REPS times per interval."""
    a = np.ravel(x)
    n = a.size
    s = np.sort(a)
    cut = int(0.25 * n)
    mid = n // 2
    median = s[mid] if n % 2 else 0.5 * (s[mid - 1] + s[mid])
    return np.array([s[cut:n - cut].mean(), median, np.add.reduce(a) / n])


@contextlib.contextmanager
def _seeded(seed: int):
    """A reproducible rliable bootstrap: its ``StratifiedBootstrap`` draws the resampling
    indices from numpy's global generator (not from the ``random_state`` it is given), so
    that generator is seeded here and restored afterwards. Also silences arch's warning
    that ``random_state`` is deprecated."""
    state = np.random.get_state()  # noqa: NPY002 (the generator rliable uses)
    np.random.seed(seed)  # noqa: NPY002
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", category=FutureWarning, module="arch")
            yield
    finally:
        np.random.set_state(state)  # noqa: NPY002


def aggregate(values: np.ndarray, kind: str, reps: int = BOOTSTRAP_REPS, seed: int = 0
              ) -> dict[str, Any]:
    """IQM, median and mean of ``values`` with 95 % bootstrap intervals.

    Args:
        values: ``(n,)`` run scores (``kind="runs"``) or episode values
            (``kind="episodes"``); NaNs are left out and counted.
        kind: what is resampled.

    Returns:
        ``{"iqm", "median", "mean": value, "<stat>_ci": [lo, hi], "n", "n_nan",
        "interval"}`` (NaN estimates and intervals when no value is finite; NaN
        intervals and kind ``"none"`` for a single value).
    """
    from rliable import library

    values = np.asarray(values, dtype=float)
    finite = values[~np.isnan(values)]
    out: dict[str, Any] = {"n": int(finite.size), "n_nan": int(values.size - finite.size),
                           "interval": kind}
    if finite.size == 0:
        for s in _STATS:
            out[s], out[f"{s}_ci"] = math.nan, [math.nan, math.nan]
        return out
    with _seeded(seed):
        point, ci = library.get_interval_estimates(
            {"x": finite[:, None]}, _three, reps=reps,
            random_state=np.random.RandomState(seed))
    for i, s in enumerate(_STATS):
        out[s] = float(point["x"][i])
        lo, hi = ci["x"][:, i]
        out[f"{s}_ci"] = [float(lo), float(hi)]
    if finite.size == 1:  # one value has no sampling distribution to speak of
        out["interval"] = "none"
        for s in _STATS:
            out[f"{s}_ci"] = [math.nan, math.nan]
    return out


def improvement(x: np.ndarray, y: np.ndarray, metric: str, reps: int = BOOTSTRAP_REPS,
                seed: int = 0, unit: str = "runs") -> dict[str, Any]:
    """``P(X > Y)`` on ``metric`` from run scores ``x`` and ``y`` (``(runs, tasks)``; one
    row for a controller), oriented so that larger is better.

    The rows are the samples that are compared and bootstrapped: runs, or, for two
    controllers, their test episodes (``unit="episodes"``, one task: see
    :mod:`sweeps.statistics`). ``reps=0``: the probability alone, no interval.

    A task (test scenario) enters only if both sides have a value on it (some run not
    NaN: a metric such as the gust deviation has none for a policy that crashes every
    gust run); then runs without a value on an entering task are left out.

    Returns:
        ``{"p": value, "ci": [lo, hi], "interval": unit | "none", "tasks": the number
        of tasks that entered}``.
    """
    from rliable import library

    sign = 1.0 if metric in HIGHER_IS_BETTER else -1.0
    x, y = sign * np.asarray(x, dtype=float), sign * np.asarray(y, dtype=float)
    tasks = ~np.isnan(x).all(axis=0) & ~np.isnan(y).all(axis=0)
    x, y = x[:, tasks], y[:, tasks]
    x = x[~(np.isnan(x).any(axis=1))]
    y = y[~(np.isnan(y).any(axis=1))]
    none = {"p": math.nan, "ci": [math.nan, math.nan], "interval": "none",
            "tasks": int(tasks.sum())}
    if x.size == 0 or y.size == 0:
        return {**none, "tasks": 0}
    p = improvement_probability(x, y)
    if (x.shape[0] == 1 and y.shape[0] == 1) or reps == 0:
        return {**none, "p": p}
    with _seeded(seed):
        _, ci = library.get_interval_estimates(
            {"xy": [x, y]}, improvement_probability, reps=reps,
            random_state=np.random.RandomState(seed))
    lo, hi = np.ravel(ci["xy"])
    return {"p": p, "ci": [float(lo), float(hi)], "interval": unit, "tasks": none["tasks"]}


#: rliable's aggregate metrics over (runs, tasks) scores, in this order.
AGGREGATE_METRICS = ("iqm", "median", "mean", "optimality_gap")


def _four(scores: np.ndarray) -> np.ndarray:
    """rliable's IQM (of every score), median and mean (over tasks of the per-task mean)
    and optimality gap (at 1) of ``(runs, tasks)`` scores."""
    from rliable import metrics

    return np.array([metrics.aggregate_iqm(scores), metrics.aggregate_median(scores),
                     metrics.aggregate_mean(scores), metrics.aggregate_optimality_gap(scores)])


def task_aggregates(scores: np.ndarray, reps: int = BOOTSTRAP_REPS, seed: int = 0
                    ) -> dict[str, Any]:
    """rliable's aggregate metrics of ``(runs, tasks)`` scores (a success rate per run and
    test scenario) with 95 % stratified bootstrap intervals over runs.

    Returns:
        ``{stat: value, "<stat>_ci": [lo, hi], "runs", "tasks": int, "interval": "runs" |
        "none"}`` for each of :data:`AGGREGATE_METRICS`; one run (a controller) has no
        interval.
    """
    from rliable import library

    scores = np.asarray(scores, dtype=float)
    with _seeded(seed):
        point, ci = library.get_interval_estimates(
            {"x": scores}, _four, reps=reps, random_state=np.random.RandomState(seed))
    one = scores.shape[0] == 1
    out: dict[str, Any] = {"runs": int(scores.shape[0]), "tasks": int(scores.shape[1]),
                           "interval": "none" if one else "runs"}
    for i, s in enumerate(AGGREGATE_METRICS):
        out[s] = float(point["x"][i])
        out[f"{s}_ci"] = [math.nan, math.nan] if one else [float(v) for v in ci["x"][:, i]]
    return out


def success_profiles(scores: Mapping[str, np.ndarray], taus: np.ndarray, reps: int = BOOTSTRAP_REPS,
                     seed: int = 0) -> dict[str, dict[str, np.ndarray]]:
    """Performance profiles of run success rates ``{group: (runs, tasks)}``: for each tau,
    the fraction of (run, task) scores above it, with bootstrap bands.

    Returns:
        ``{group: {"profile": (len(taus),), "lo": ..., "hi": ...}}``.
    """
    from rliable import library

    # What library.create_performance_profile does, with a seeded generator (it has none).
    with _seeded(seed):
        profiles, cis = library.get_interval_estimates(
            {g: np.asarray(v, dtype=float) for g, v in scores.items()},
            lambda x: library.score_distributions(x, taus), reps=reps,
            random_state=np.random.RandomState(seed))
    return {g: {"profile": profiles[g], "lo": cis[g][0], "hi": cis[g][1]} for g in scores}


def sample_efficiency(curves: list[dict[str, np.ndarray]], reps: int = BOOTSTRAP_REPS, seed: int = 0
                      ) -> dict[str, np.ndarray] | None:
    """IQM over runs of the held-out success rate at each evaluation.

    Args:
        curves: one per run: ``{"timesteps", "wall_time_s", "success_rate"}`` arrays (a
            run's ``evaluations.csv``); only the evaluations every run reached are used.

    Returns:
        ``{"timesteps", "wall_time_s" (mean over runs), "iqm", "lo", "hi"}`` or ``None``
        (no evaluation common to all runs).
    """
    from rliable import library

    common = set(curves[0]["timesteps"].tolist())
    for c in curves[1:]:
        common &= set(c["timesteps"].tolist())
    steps = np.array(sorted(common))
    if steps.size == 0:
        return None
    succ = np.empty((len(curves), steps.size))
    wall = np.empty_like(succ)
    for i, c in enumerate(curves):
        idx = [int(np.flatnonzero(c["timesteps"] == s)[0]) for s in steps]
        succ[i] = c["success_rate"][idx]
        wall[i] = c["wall_time_s"][idx]

    curve, lo, hi = (np.empty(steps.size) for _ in range(3))
    for j in range(steps.size):  # one interval per evaluation, over the runs
        with _seeded(seed + j):
            point, ci = library.get_interval_estimates(
                {"x": succ[:, [j]]}, iqm, reps=reps,
                random_state=np.random.RandomState(seed + j))
        curve[j] = float(point["x"])
        lo[j], hi[j] = np.ravel(ci["x"]) if len(curves) > 1 else (math.nan, math.nan)
    return {"timesteps": steps, "wall_time_s": wall.mean(axis=0), "iqm": curve, "lo": lo,
            "hi": hi}
