"""One picture of flight per test scenario, from the flights the evaluations recorded
(``flight.csv``: their first test episode, without and with the gust; no second flight).

``figures/flight_<scenario>.png`` has three panels, one line per group on the same seeded
episode: the altitude ``z(t)`` with the target (the take-off: its settle time and
overshoot), the horizontal distance from the target (lateral drift), and the distance from
the gust-free flight in the gust run, with the gust's window shaded (the gust peak
deviation is that curve's maximum after the gust starts). A group's picture is its
*headline policy*: a controller's one evaluation; for a learned group, the run of its
lowest training seed that recorded the scenario's flight.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from sweeps.layout import FLIGHT, evaluation_dir

__all__ = ["headline_evaluations", "flight_figures"]


def headline_evaluations(out: Path, resolved: dict[str, Any], done: set[str],
                         group_of_eval: dict[str, str]) -> dict[tuple[str, str], str]:
    """``(group, scenario) -> evaluation id`` of each group's headline policy among the
    finished evaluations ``done`` that recorded a flight."""
    best: dict[tuple[str, str], tuple[int, str]] = {}
    for ev_id, ev in resolved["evaluations"].items():
        if ev_id not in done or not (evaluation_dir(out, ev_id) / FLIGHT).is_file():
            continue
        seed = resolved["trials"][ev["trial"]]["seed"] if ev["trial"] else -1
        key = (group_of_eval[ev_id], ev["scenario"])
        if key not in best or (seed, ev_id) < best[key]:
            best[key] = (seed, ev_id)
    return {k: v[1] for k, v in best.items()}


def flight_figures(out: Path, folder: Path, headline: dict[tuple[str, str], str],
                   scenarios: list[str], groups: list[str], style: dict[str, dict],
                   gust: Any, seed: int, note: str | None = None) -> list[Path]:
    """Draw ``flight_<scenario>.png`` into ``folder`` for each scenario with a recorded
    flight; returns their paths.

    Args:
        out: the sweep folder.
        headline: from :func:`headline_evaluations`.
        style: group -> matplotlib line style.
        gust: the test gust protocol (``start`` and ``duration`` [s]), or None.
        seed: the test episodes' first seed (the episode drawn).
        note: the line at each figure's foot (:func:`~sweeps.tables.figure_note`).
    """
    import matplotlib.pyplot as plt

    from hauq_env.evaluation.plots import save_figure
    from hauq_env.evaluation.results import read_flight_csv

    paths = []
    for s in scenarios:
        shown = [g for g in groups if (g, s) in headline]
        if not shown:
            continue
        fig, axes = plt.subplots(1, 3, figsize=(15, 3.6))
        target_z = None
        for g in shown:
            runs = read_flight_csv(evaluation_dir(out, headline[g, s]) / FLIGHT)
            base = runs["base"]
            target_z = base["target_z_m"][0] if target_z is None else target_z
            axes[0].plot(base["time_s"], base["z_m"], label=g, **style[g])
            drift = np.hypot(base["x_m"] - base["target_x_m"], base["y_m"] - base["target_y_m"])
            axes[1].plot(base["time_s"], drift, label=g, **style[g])
            if "gust" in runs:
                g_run = runs["gust"]
                n = min(len(g_run["time_s"]), len(base["time_s"]))
                dev = np.sqrt(sum((g_run[c][:n] - base[c][:n]) ** 2
                                  for c in ("x_m", "y_m", "z_m")))
                axes[2].plot(g_run["time_s"][:n], dev, label=g, **style[g])
        axes[0].axhline(target_z, color="grey", linewidth=0.8, linestyle=":")
        if gust is not None:
            axes[2].axvspan(gust.start, gust.start + gust.duration, color="grey", alpha=0.15)
        axes[0].set_ylabel("z [m]")
        axes[1].set_ylabel("horizontal distance from target [m]")
        axes[2].set_ylabel("distance from gust-free flight [m]")
        for ax, title in zip(axes, ("altitude (dotted: target)", "lateral drift",
                                    "gust run (shaded: the gust)"), strict=True):
            ax.set_xlabel("time [s]")
            ax.set_title(title, fontsize=10)
        axes[2].legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=8,
                       frameon=False)
        fig.suptitle(f"{s}: test episode seed {seed}, each group's headline policy",
                     fontsize=10)
        paths.append(save_figure(fig, folder / f"flight_{s}.png", dpi=90, note=note))
    return paths
