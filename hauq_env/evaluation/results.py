"""Fly a policy's evaluation episodes in batches, and write what an evaluation produces.

The one owner of "these episodes, these files" for every caller: ``evaluate.py`` (a
results folder, :func:`write_results_folder`), a benchmark sweep's evaluation (its
``episodes.csv``, :func:`write_episodes_csv`) and the training-time held-out evaluation
(:func:`fly_episodes` with the base run only, :func:`finite_mean`); a sweep's evaluation
also records one episode's flight (``flight.csv``, :func:`flight_csv_text`).

``episodes.csv`` has one row per policy and episode::

    policy, <key columns>, episode, seed, <metrics>, <scenario parameters>

the key columns given by the caller (none for ``evaluate.py``; trial, algorithm and
scenario for a sweep), the metrics in the order of
:data:`~hauq_env.evaluation.metrics.METRIC_UNITS`, the episode's drawn scenario
parameters (``info["scenario_params"]``) in name order; a cell a policy does not have
is NaN.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hauq_env.evaluation.disturbances import GustProtocol, WindGustProtocol
from hauq_env.evaluation.metrics import METRIC_UNITS, Trajectory
from hauq_env.evaluation.protocol import evaluate_gust_grid, evaluate_policy
from hauq_env.evaluation.rollout import Policy, PolicyError
from hauq_env.evaluation.summary import finite_mean, summarize
from hauq_env.fileio import atomic_write_json, sha256_file, staged_folder
from hauq_env.scenarios import DistributionConfig

__all__ = ["SUMMARY", "SUMMARY_MD", "EPISODES", "GUST_GRID_CSV", "MANIFEST", "FIGURES",
           "VIDEOS", "PolicyResults", "fly_episodes", "finite_mean", "write_episodes_csv",
           "episodes_csv_text", "format_stat", "summary_markdown", "write_results_folder",
           "FLIGHT_COLUMNS", "flight_csv_text", "read_flight_csv", "out_refusal",
           "model_records"]


#: The files and folders of a results folder (:func:`write_results_folder`).
SUMMARY, SUMMARY_MD, EPISODES = "summary.json", "summary.md", "episodes.csv"
GUST_GRID_CSV, MANIFEST, FIGURES, VIDEOS = "gust_grid.csv", "manifest.json", "figures", "videos"


@dataclass
class PolicyResults:
    """What one policy's evaluation flew.

    Attributes:
        rows: per-episode metric dicts, with the episode's ``seed``.
        params: per-episode drawn scenario parameters.
        first: episode 0's base trajectory (figures).
        runs: episode 0 of each run (``"base"``, ``"gust"``, ...) when kept (videos).
        grid: the wind-gust grid rows (:func:`evaluate_gust_grid`), or ``None``.
    """

    rows: list[dict[str, float]] = field(default_factory=list)
    params: list[dict[str, float]] = field(default_factory=list)
    first: Trajectory | None = None
    runs: dict[str, Trajectory] = field(default_factory=dict)
    grid: list[dict[str, Any]] | None = None


def fly_episodes(policy: Policy, scenario: DistributionConfig, episodes: int, seed: int,
                 gust: GustProtocol | WindGustProtocol | None, *, batch_size: int = 256,
                 engine: str = "vector", quiet: bool = True, gust_grid: bool = False,
                 keep_runs: bool = False,
                 on_episode_end: Callable[[], None] | None = None) -> PolicyResults:
    """The evaluation protocol (:func:`~hauq_env.evaluation.protocol.evaluate_policy`)
    on episodes ``seed .. seed + episodes - 1``, ``batch_size`` at a time (memory holds
    one batch of trajectories; a controller's results do not depend on it, a network's
    may in the last bits: its batched forward pass rounds differently with the batch
    size, and a flight can drift from there, e.g. a gust peak deviation in the 7th digit).

    Args:
        quiet: fly the quiet run (``disturbance_rejection_ratio``); off, the base run
            (and the gust run, if ``gust``) only.
        gust_grid: also fly the wind-gust test grid (physical scenarios).
        keep_runs: keep episode 0 of every run in :attr:`PolicyResults.runs`.

    Raises:
        PolicyError: the policy raised or returned no batch of actions (its ``episode``
            is the episode's index in this evaluation).
    """
    out = PolicyResults()
    for start in range(0, episodes, batch_size):
        n = min(batch_size, episodes - start)
        keep = (lambda run, trajs: out.runs.__setitem__(run, trajs[0])) if (
            keep_runs and start == 0) else None
        try:
            rows, base = evaluate_policy(policy, scenario, n, seed + start, gust,
                                         on_episode_end=on_episode_end, on_run=keep,
                                         engine=engine, quiet=quiet)
        except PolicyError as exc:
            if exc.row is not None:
                exc.episode = start + exc.row
            raise
        out.rows += rows
        out.params += [b.scenario_params for b in base]
        if out.first is None:
            out.first = base[0]
    if gust_grid:
        out.grid = evaluate_gust_grid(policy, scenario, episodes, seed,
                                      on_episode_end=on_episode_end, engine=engine)
    return out


def episodes_csv_text(results: Mapping[str, PolicyResults],
                      keys: Mapping[str, Mapping[str, Any]] | None = None) -> str:
    """``episodes.csv`` (module docstring) of every policy's episodes; ``keys[policy]``
    gives its key columns (the same names for every policy)."""
    keys = keys or {}
    key_cols = list(next(iter(keys.values()))) if keys else []
    metric_cols = [m for m in METRIC_UNITS
                   if any(m in r for res in results.values() for r in res.rows)]
    param_cols = sorted({k for res in results.values() for p in res.params for k in p})
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["policy", *key_cols, "episode", "seed", *metric_cols, *param_cols])
    for policy, res in results.items():
        own = [keys[policy][k] for k in key_cols] if keys else []
        for i, (r, p) in enumerate(zip(res.rows, res.params, strict=True)):
            w.writerow([policy, *own, i, int(r["seed"]),
                        *(r.get(m, math.nan) for m in metric_cols),
                        *(p.get(k, math.nan) for k in param_cols)])
    return buf.getvalue()


def write_episodes_csv(path: Path, results: Mapping[str, PolicyResults],
                       keys: Mapping[str, Mapping[str, Any]] | None = None) -> None:
    """Write :func:`episodes_csv_text` to ``path`` (inside a staged folder, or a file the
    caller renames into place)."""
    Path(path).write_text(episodes_csv_text(results, keys), newline="")


#: Columns of ``flight.csv``: one recorded episode of each run, one row per control step.
FLIGHT_COLUMNS = ("run", "time_s", "x_m", "y_m", "z_m", "target_x_m", "target_y_m",
                  "target_z_m")


def flight_csv_text(runs: Mapping[str, Trajectory]) -> str:
    """``flight.csv``: the positions of one episode in each of ``runs`` (run name ->
    trajectory: the same seeded episode flown in the base run, the gust run, ...), with
    the target, one row per control step (:data:`FLIGHT_COLUMNS`; positions [m] in the
    world frame, z up, ``time_s`` after each step)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(FLIGHT_COLUMNS)
    for name, t in runs.items():
        for time, p in zip(t.time, t.position, strict=True):
            w.writerow([name, repr(float(time)), *(repr(float(v)) for v in p),
                        *(repr(float(v)) for v in t.target)])
    return buf.getvalue()


def read_flight_csv(path: Path) -> dict[str, dict[str, np.ndarray]]:
    """``flight.csv`` back: run name -> column name -> ``(T,)`` values."""
    out: dict[str, dict[str, list[float]]] = {}
    with Path(path).open(newline="") as fh:
        for row in csv.DictReader(fh):
            cols = out.setdefault(row["run"], {c: [] for c in FLIGHT_COLUMNS[1:]})
            for c in FLIGHT_COLUMNS[1:]:
                cols[c].append(float(row[c]))
    return {r: {c: np.asarray(v) for c, v in cols.items()} for r, cols in out.items()}


def format_stat(stats: Mapping[str, Any], sep: str = "\n") -> str:
    """``mean ± std``, the 95 % CI and the NaN count of one summarised metric."""
    if stats["n"] == 0:
        return f"nan ({stats['n_nan']} NaN)"
    lo, hi = stats["ci95"]
    txt = f"{stats['mean']:.3g} ± {stats['std']:.2g}{sep}[{lo:.3g}, {hi:.3g}]"
    return txt + (f" ({stats['n_nan']} NaN)" if stats["n_nan"] else "")


def summary_markdown(summary: Mapping[str, Mapping[str, Any]], title: str) -> str:
    """The summary as a Markdown table (metrics x policies)."""
    policies = list(summary)
    metrics = [m for m in METRIC_UNITS if any(m in summary[p] for p in policies)]
    lines = [f"{title}\n", "| metric | unit | " + " | ".join(policies) + " |",
             "|---|---|" + "---|" * len(policies)]
    for m in metrics:
        cells = [format_stat(summary[p][m], " ") if m in summary[p] else "—" for p in policies]
        lines.append(f"| {m} | {METRIC_UNITS[m]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _grid_csv(grid: Mapping[str, Sequence[Mapping[str, Any]]]) -> str:
    cols = list(next(iter(grid.values()))[0])
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["policy", *cols])
    for name, rows in grid.items():
        for r in rows:
            w.writerow([name, *(r[c] for c in cols)])
    return buf.getvalue()


def _write_videos(folder: Path, results: Mapping[str, PolicyResults],
                  scenario: DistributionConfig) -> list[str]:
    """``episode0.mp4`` and ``episode0_gust.mp4``: episode 0 of every policy side by
    side; returns one line per video written."""
    from hauq_env.evaluation.video import side_by_side, trajectory_frames, write_mp4

    vehicle = scenario.default_vehicle()
    lines = []
    for run, file in (("base", "episode0.mp4"), ("gust", "episode0_gust.mp4")):
        episodes = {name: res.runs[run] for name, res in results.items() if run in res.runs}
        if not episodes:
            continue  # no gust run
        dt = next(iter(episodes.values())).dt
        frames = {name: trajectory_frames(t, vehicle.arm_length, vehicle.max_water_mass)
                  for name, t in episodes.items()}
        n = write_mp4(folder / file, side_by_side(frames), fps=1.0 / dt)
        lines.append(f"video: videos/{file}, {len(frames)} policies, {n} frames at "
                     f"{1.0 / dt:g} fps")
    return lines


def out_refusal(out: Path, force: bool) -> str | None:
    """Why ``out`` cannot take a results folder (``None``: it can): a file, a folder with
    files but no results of an evaluation (never replaced), results without ``force``, or
    a place that cannot be written; asked before any work."""
    from hauq_env.fileio import unwritable_reason

    if out.exists() and not out.is_dir():
        return "is a file, not a folder"
    if out.is_dir() and any(out.iterdir()):
        if not force:
            return "exists and is not empty; pass --force to replace it"
        if not ((out / MANIFEST).is_file() or (out / SUMMARY).is_file()):
            return (f"is not a results folder of evaluate.py (no {MANIFEST} or {SUMMARY}); "
                    "--force replaces only results folders")
    reason = unwritable_reason(out)
    return None if reason is None else f"is not writable: {reason}"


def model_records(policies: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The trained models among ``policies`` (those with ``files``,
    :class:`agents.policy.ModelFiles`): file, SHA-256, algorithm, training scenario,
    timesteps and statistics file, for a results folder's summary."""
    out = {}
    for name, policy in policies.items():
        files = getattr(policy, "files", None)
        if files is not None:
            out[name] = {"model": str(files.model), "sha256": sha256_file(files.model),
                         "algo": files.algo, "trained_on": files.scenario,
                         "timesteps": files.manifest.get("timesteps"),
                         "normalization": None if files.stats is None else str(files.stats)}
    return out


def write_results_folder(out: Path, results: Mapping[str, PolicyResults],
                         scenario: DistributionConfig, meta: Mapping[str, Any],
                         title: str, manifest: Callable[[dict[str, str]], dict[str, Any]],
                         *, plots: bool = True, videos: bool = False) -> list[str]:
    """An evaluation's results folder, written as a whole (staged, then renamed over any
    folder there): ``summary.json`` (``meta`` and policy -> metric -> {mean, std, ci95,
    n, n_nan}), ``summary.md``, ``episodes.csv``, ``gust_grid.csv`` (with a grid),
    ``figures/`` (``plots``), ``videos/`` (``videos``; the runs kept by
    :func:`fly_episodes`) and last ``manifest.json``.

    Args:
        manifest: the provenance manifest, given the SHA-256 of every other file.

    Returns:
        Lines for the user (the videos written).
    """
    summary = {name: summarize(res.rows) for name, res in results.items()}
    grid = {name: res.grid for name, res in results.items() if res.grid is not None}
    lines: list[str] = []
    with staged_folder(out, replace=True) as stage:
        if grid:
            (stage / GUST_GRID_CSV).write_text(_grid_csv(grid), newline="")
        (stage / SUMMARY).write_text(json.dumps(
            {"meta": dict(meta), "policies": summary}, indent=2, allow_nan=True))
        write_episodes_csv(stage / EPISODES, results)
        (stage / SUMMARY_MD).write_text(summary_markdown(summary, title))
        if plots:
            from hauq_env.evaluation.plots import (
                episode_figures,
                gust_grid_heatmaps,
                metric_boxplots,
            )

            for name, res in results.items():
                episode_figures(res.first, name, stage / FIGURES)
            metric_boxplots({name: res.rows for name, res in results.items()},
                            stage / FIGURES / "metrics_boxplot.png")
            if grid:
                gust_grid_heatmaps(grid, stage / FIGURES / "gust_grid.png")
        if videos:
            lines += _write_videos(stage / VIDEOS, results, scenario)
        files = sorted(str(p.relative_to(stage)) for p in stage.rglob("*") if p.is_file())
        atomic_write_json(stage / MANIFEST,
                          manifest({f: sha256_file(stage / f) for f in files}))
    return lines
