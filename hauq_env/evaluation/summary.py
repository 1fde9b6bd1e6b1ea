"""Summaries over episodes: mean, standard deviation and a percentile bootstrap interval."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["BOOTSTRAP_REPS", "bootstrap_ci", "summarize", "finite_mean", "grid_by_axis"]

#: Bootstrap replications of an interval, unless a caller asks for other (the summaries
#: of an evaluation, a sweep's statistics and its report).
BOOTSTRAP_REPS = 2000


def finite_mean(values: Any) -> float:
    """The mean of the values that are not NaN (NaN if there are none)."""
    v = np.asarray(values, dtype=float)
    return float(np.nanmean(v)) if np.isfinite(v).any() else math.nan


def bootstrap_ci(values: np.ndarray, n_resamples: int = BOOTSTRAP_REPS, seed: int = 0,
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


def grid_by_axis(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The wind-gust grid's rows of one policy (:func:`hauq_env.evaluation.protocol.
    evaluate_gust_grid`), per gust axis in the grid's order: the worst cell's mean peak
    deviation ``worst_peak_m`` [m], the mean recovery time ``mean_recovery_s`` [s] and the
    crashed share ``crashed`` of its cells."""
    out = []
    for axis in dict.fromkeys(r["axis"] for r in rows):
        cells = [r for r in rows if r["axis"] == axis]
        out.append({"axis": axis,
                    "worst_peak_m": max((r["gust_peak_deviation_m"] for r in cells),
                                        default=math.nan),
                    "mean_recovery_s": finite_mean([r["gust_recovery_time_s"] for r in cells]),
                    "crashed": sum(r["gust_crashed"] for r in cells) / len(cells)})
    return out
