"""The report's figures, drawn from ``results.json`` alone (PNG, written atomically):

    aggregate_success.png       rliable's aggregate metrics of the success rate over every
                                test scenario (IQM, median, mean, optimality gap), with 95 %
                                stratified bootstrap intervals, one row per group
    improvement_<metric>.png    the probability of improvement of every group over each
                                controller (one panel per controller) on ``metric``, over
                                all test scenarios, with its interval
    success_profile.png         performance profiles of the success rate
    sample_efficiency.png       held-out success during training against timesteps and
                                wall-clock time

(and, from the recorded flights rather than results.json, ``flight_<scenario>.png``:
:mod:`sweeps.flights`)

The two first are rliable's own plots (``rliable.plot_utils``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["styles", "write_figures"]


def styles(groups: list[str], controllers: set[str]) -> dict[str, dict[str, Any]]:
    """One colour per learned group across every figure (tab10, tab20 beyond ten);
    controllers in greys, each with its own dash pattern."""
    import matplotlib

    learned = [g for g in groups if g not in controllers]
    cmap = matplotlib.colormaps["tab10" if len(learned) <= 10 else "tab20"]
    style = {g: {"color": cmap(i % cmap.N), "linestyle": "-"} for i, g in enumerate(learned)}
    dashes = ["--", ":", "-.", (0, (5, 1, 1, 1, 1, 1))]
    ctrl = [g for g in groups if g in controllers]
    greys = np.linspace(0.0, 0.55, max(len(ctrl), 1))
    style.update({g: {"color": (greys[i],) * 3, "linestyle": dashes[i % len(dashes)]}
                  for i, g in enumerate(ctrl)})
    return style


def _arr(values: list) -> np.ndarray:
    """A list of results.json numbers as floats (its nulls as NaN)."""
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _interval(stats: dict[str, Any], key: str) -> list[float]:
    lo, hi = stats[f"{key}_ci"]
    return [stats[key], stats[key]] if lo is None or hi is None else [lo, hi]


def _aggregate(results: dict, groups: list[str], style: dict, path: Path, note: str
               ) -> Path | None:
    from rliable import plot_utils

    from hauq_env.evaluation.plots import save_figure
    from sweeps.statistics import AGGREGATE_METRICS

    agg = results.get("aggregate_success", {})
    shown = [g for g in groups if g in agg]
    if not shown:
        return None
    names = ["IQM", "Median", "Mean", "Optimality gap"]
    point = {g: np.array([agg[g][k] for k in AGGREGATE_METRICS]) for g in shown}
    interval = {g: np.array([_interval(agg[g], k) for k in AGGREGATE_METRICS]).T
                for g in shown}
    fig, axes = plot_utils.plot_interval_estimates(
        point, interval, metric_names=names, algorithms=shown,
        colors={g: style[g]["color"] for g in shown}, xlabel="",
        subfigure_width=3.2, row_height=max(0.45, 2.0 / len(shown)))
    for ax in np.atleast_1d(axes):  # rliable's sizes are for a slide
        ax.tick_params(labelsize=9)
        ax.title.set_fontsize(10)
    fig.suptitle("Success rate over every test scenario: rliable's aggregates with 95 % "
                 "intervals over runs (a controller is one run: no interval)", fontsize=10)
    return save_figure(fig, path, dpi=100, note=note)


def _improvement(results: dict, groups: list[str], controllers: set[str], metric: str,
                 path: Path, note: str) -> Path | None:
    import matplotlib.pyplot as plt
    from rliable import plot_utils

    from hauq_env.evaluation.plots import save_figure

    table = results["probability_of_improvement_all_scenarios"][metric]
    columns = [c for c in groups if c in controllers]
    panels = []
    for c in columns:
        pairs = {f"{x},{c}": table[x][c] for x in groups if x != c
                 and table[x][c]["p"] is not None}
        if pairs:
            panels.append((c, pairs))
    if not panels:
        return None
    ncols = min(3, len(panels))
    nrows = -(-len(panels) // ncols)
    height = 0.38 * max(len(p) for _, p in panels) + 1.2
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols, height * nrows),
                             squeeze=False)
    for ax, (c, pairs) in zip(axes.flat, panels, strict=False):
        plot_utils.plot_probability_of_improvement(
            {k: r["p"] for k, r in pairs.items()},
            {k: np.array([r["p"], r["p"]] if None in r["ci"] else r["ci"])
             for k, r in pairs.items()},
            ax=ax, xticks=[0.0, 0.25, 0.5, 0.75, 1.0], left_ylabel="", right_ylabel="",
            ticklabelsize="small", labelsize="small", xlabel=f"P(X > {c})",
            colors=["tab:blue"] * len(pairs))
        ax.axvline(0.5, color="grey", linewidth=0.8, linestyle=":")
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    fig.suptitle(f"Probability of improvement over each controller on {metric}, over all "
                 "test scenarios (larger: X better)", fontsize=10)
    return save_figure(fig, path, dpi=100, note=note)


def _profiles(results: dict, style: dict, legend: dict, path: Path, note: str
              ) -> Path | None:
    import matplotlib.pyplot as plt

    from hauq_env.evaluation.plots import save_figure

    profiles = results["success_profiles"]
    if not profiles:
        return None
    fig, ax = plt.subplots(figsize=(8, 3.8))
    for g, p in profiles.items():
        ax.plot(p["tau"], _arr(p["profile"]), label=g, **style[g])
        ax.fill_between(p["tau"], _arr(p["lo"]), _arr(p["hi"]), alpha=0.2,
                        color=style[g]["color"])
    ax.set_xlabel("success rate tau")
    ax.set_ylabel("fraction of runs x scenarios > tau")
    ax.legend(**legend)
    return save_figure(fig, path, dpi=100, note=note)


def _efficiency(results: dict, style: dict, legend: dict, path: Path, note: str
                ) -> Path | None:
    import matplotlib.pyplot as plt

    from hauq_env.evaluation.plots import save_figure

    efficiency = results["sample_efficiency"]
    if not efficiency:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.8), sharey=True)
    for g, c in efficiency.items():
        for ax, x in zip(axes, (c["timesteps"], c["wall_time_s"]), strict=True):
            ax.plot(_arr(x), _arr(c["iqm"]), label=g, **style[g])
            ax.fill_between(_arr(x), _arr(c["lo"]), _arr(c["hi"]), alpha=0.2,
                            color=style[g]["color"])
    axes[0].set_xlabel("timesteps")
    axes[1].set_xscale("log")  # minutes for PPO beside hours for the off-policy learners
    axes[1].set_xlabel("wall-clock time of training [s] (log scale)")
    axes[0].set_ylabel("held-out success (IQM over seeds)")
    axes[1].legend(**legend)
    return save_figure(fig, path, dpi=100, note=note)


def write_figures(folder: Path, results: dict, groups: list[str], controllers: set[str]
                  ) -> list[Path]:
    """Draw every figure ``results`` has data for into ``folder``, each with the sweep's
    :func:`~sweeps.tables.figure_note` at its foot; returns their paths in the report's
    order."""
    import hauq_env.evaluation.plots  # noqa: F401 (selects the Agg backend)
    from sweeps.tables import figure_note

    folder.mkdir(parents=True, exist_ok=True)
    style = styles(groups, controllers)
    legend = {"loc": "center left", "bbox_to_anchor": (1.02, 0.5), "fontsize": 8,
              "frameon": False}  # beside the axes: no line hidden under it
    note = figure_note(results["suite"], results["provenance"])
    made = [_aggregate(results, groups, style, folder / "aggregate_success.png", note)]
    made += [_improvement(results, groups, controllers, m, folder / f"improvement_{m}.png",
                          note)
             for m in results["probability_of_improvement_all_scenarios"]]
    made += [_profiles(results, style, legend, folder / "success_profile.png", note),
             _efficiency(results, style, legend, folder / "sample_efficiency.png", note)]
    return [p for p in made if p is not None]
