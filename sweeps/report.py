"""The report of a sweep folder, recomputed from its files alone (``sweep.py report``).

Writes, beside the trials and evaluations (each file atomically)::

    episodes.csv    every test episode of every evaluation (the evaluations' tables joined,
                    with a ``group`` column)
    runs.csv        group, policy, kind (learned | controller), scenario, metric, score:
                    one row per run (trained model or controller), test scenario and metric;
                    the score is the mean over the run's test episodes (NaN episodes out)
    results.json    the aggregates below, schema "hauq-sweep-results/1" (docs/scaling.md);
                    a value that does not exist (no finite episode, no interval) is null
    figures/        aggregate_success.png, improvement_<metric>.png, success_profile.png,
                    sample_efficiency.png (:mod:`sweeps.figures`, from results.json)
    report.md       the control comparison, success on every test scenario, control metrics
                    per test scenario, probability-of-improvement matrices, figures
                    (tables: :mod:`sweeps.tables`)
    report.html     the same, self-contained (figures embedded), with a table of contents,
                    cells coloured by value and links to the run folders
                    (:mod:`sweeps.html_report`)

A summary copy for elsewhere (``sweep.py report DIR --to DEST``) holds the same report
computed from ``DIR`` without its bulky parts: no ``episodes.csv`` and no links to run
folders, which stay in ``DIR``.

Statistics: :mod:`sweeps.statistics` (rliable).
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from agents.run_folder import EVALUATIONS
from hauq_env.evaluation.summary import BOOTSTRAP_REPS
from hauq_env.fileio import atomic_write_json, atomic_write_text
from sweeps.figures import styles, write_figures
from sweeps.flights import flight_figures, headline_evaluations
from sweeps.html_report import render
from sweeps.layout import (
    EPISODES,
    REPORT_FIGURES,
    REPORT_HTML,
    REPORT_MD,
    RESULTS_JSON,
    RUNS_CSV,
    SUITE,
    StaleResultError,
    done_record,
    evaluation_dir,
    read_resolved,
    task_records,
    trial_dir,
)
from sweeps.statistics import (
    HIGHER_IS_BETTER,
    aggregate,
    group_of,
    improvement,
    run_score,
    sample_efficiency,
    success_profiles,
    task_aggregates,
)
from sweeps.tables import figure_note, markdown

__all__ = ["SCHEMA", "REPORT_METRICS", "IMPROVEMENT_METRICS", "build_report", "pair_improvement"]

SCHEMA = "hauq-sweep-results/1"
#: Metrics aggregated in results.json (those an episode table has).
REPORT_METRICS = ("success", "crashed", "settle_time_s", "overshoot_pct",
                  "rms_position_error_m", "max_lateral_drift_m", "control_effort",
                  "gust_peak_deviation_m", "gust_recovery_time_s",
                  "disturbance_rejection_ratio")
#: Metrics of the probability-of-improvement matrices.
IMPROVEMENT_METRICS = ("success", "gust_peak_deviation_m")
_TAUS = np.linspace(0.0, 1.0, 21)


def _read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _evaluation_group(resolved: dict[str, Any], ev: dict[str, Any]) -> str:
    """The group an evaluation belongs to: its trial's, or the controller's name."""
    return group_of(resolved["trials"][ev["trial"]]) if ev["trial"] else ev["policy"]


def _load(out: Path) -> tuple[dict[str, Any], list[dict[str, Any]], dict[str, list[dict]],
                              dict[str, set[str]], dict[str, Any]]:
    """The resolved suite, the episodes of every finished evaluation, the held-out
    curves of every finished trial, the finished task ids by kind and the progress: only
    records made with the suite's hash count (a stale one, which ``run --force`` would
    discard, is counted apart and not reported)."""
    resolved = read_resolved(out)
    done: dict[str, set[str]] = {"trials": set(), "evaluations": set()}
    stale: dict[str, set[str]] = {"trials": set(), "evaluations": set()}
    for kind, spec, _, _ in task_records(resolved, out):
        try:
            if done_record(kind, spec, out) is not None:
                done[kind].add(spec["id"])
        except StaleResultError:
            stale[kind].add(spec["id"])
    episodes: list[dict[str, Any]] = []
    for ev_id, ev in resolved["evaluations"].items():
        if ev_id not in done["evaluations"]:
            continue
        group = _evaluation_group(resolved, ev)
        for row in _read_csv(evaluation_dir(out, ev_id) / EPISODES):
            episodes.append({"group": group, **row})
    curves: dict[str, list[dict]] = {}
    for trial_id, trial in resolved["trials"].items():
        path = trial_dir(out, trial_id) / EVALUATIONS
        if trial_id not in done["trials"] or not path.is_file():
            continue
        rows = _read_csv(path)
        curves.setdefault(group_of(trial), []).append({
            k: np.array([float(r[k]) for r in rows])
            for k in ("timesteps", "wall_time_s", "success_rate")})
    progress = {kind: {"done": len(done[kind]), "planned": len(resolved[kind]),
                       "stale": len(stale[kind])} for kind in done}
    progress["complete"] = all(v["done"] == v["planned"] for v in progress.values())
    return resolved, episodes, curves, done, progress


def _planned_runs(resolved: dict[str, Any]) -> dict[str, int]:
    """Runs each group has when the sweep is complete: its trials (a controller: 1)."""
    planned: dict[str, int] = {}
    for ev in resolved["evaluations"].values():
        if ev["trial"] is None:
            planned[ev["policy"]] = 1
    for trial in resolved["trials"].values():
        planned[group_of(trial)] = planned.get(group_of(trial), 0) + 1
    return planned


def _provenance_summary(out: Path, resolved: dict[str, Any], done: dict[str, set[str]]
                        ) -> dict[str, Any]:
    """Where, when and with which code the finished tasks (``done``) ran (from their
    records; a record without a field counts as ``"unrecorded"``)."""
    records = [json.loads(record.read_text()) for kind, spec, _, record
               in task_records(resolved, out) if spec["id"] in done[kind]]

    def count(key: str) -> dict[str, int]:
        counts: dict[str, int] = {}
        for r in records:
            value = str(r.get(key) or "unrecorded")
            counts[value] = counts.get(value, 0) + 1
        return dict(sorted(counts.items()))

    times = sorted(r["finished_utc"] for r in records if r.get("finished_utc"))
    return {"tasks": len(records), "hosts": count("host"), "processors": count("processor"),
            "cluster_cpus": count("cluster_cpus"), "git_commits": count("git_commit"),
            "finished_utc": [times[0], times[-1]] if times else None}


def build_report(out: Path | str, reps: int = BOOTSTRAP_REPS, seed: int = 0,
                 to: Path | str | None = None) -> dict[str, Any]:
    """Compute the statistics of a sweep folder and write every report file.

    Args:
        out: the sweep folder.
        reps: bootstrap replications.
        seed: seed of every bootstrap.
        to: write a summary copy there instead (no ``episodes.csv``, no run-folder links);
            default: the full report into ``out``.

    Returns:
        The content of ``results.json``.

    Raises:
        ValueError: the folder holds no finished evaluation.
    """
    out = Path(out)
    dest = out if to is None else Path(to)
    summary = dest.resolve() != out.resolve()
    resolved, episodes, curves, done, progress = _load(out)
    planned = _planned_runs(resolved)
    if not episodes:
        raise ValueError(f"{out} holds no finished evaluation to report on")
    metrics = [m for m in REPORT_METRICS if m in episodes[0]]
    groups = sorted({r["group"] for r in episodes}, key=lambda g: (g in _controllers(
        resolved), g))
    scenarios = sorted({r["scenario"] for r in episodes})
    controllers = _controllers(resolved)
    progress["absent_groups"] = sorted(set(planned) - set(groups))

    runs: list[dict[str, Any]] = []
    per_run: dict[tuple[str, str, str], dict[str, float]] = {}  # (group, scen, metric)
    per_episode: dict[tuple[str, str, str], np.ndarray] = {}
    for g in groups:
        for s in scenarios:
            rows = [r for r in episodes if r["group"] == g and r["scenario"] == s]
            for m in metrics:
                by_policy: dict[str, list[float]] = {}
                for r in rows:
                    by_policy.setdefault(r["policy"], []).append(float(r[m]))
                scores = {p: run_score(v) for p, v in by_policy.items()}
                per_run[g, s, m] = scores
                per_episode[g, s, m] = np.array([float(r[m]) for r in rows])
                for p, v in scores.items():
                    runs.append({"group": g, "policy": p, "kind": "controller" if g in
                                 controllers else "learned", "scenario": s, "metric": m,
                                 "score": v})

    aggregates: dict[str, Any] = {}
    for g in groups:
        kind = "episodes" if g in controllers else "runs"
        aggregates[g] = {
            "kind": "controller" if g in controllers else "learned",
            "runs": len(_policies(per_run, g, scenarios, metrics[0])),
            "runs_planned": planned.get(g, 0),
            "runs_per_scenario": {s: len(per_run[g, s, metrics[0]]) for s in scenarios},
            "scenarios": {}}
        for s in scenarios:
            aggregates[g]["scenarios"][s] = {
                m: aggregate(per_episode[g, s, m] if kind == "episodes"
                             else np.array(list(per_run[g, s, m].values())), kind, reps, seed)
                for m in metrics}

    pi: dict[str, Any] = {m: {s: _pairwise(groups, lambda x, y, s=s, m=m: pair_improvement(
        per_run, per_episode, controllers, x, y, [s], m, reps, seed)) for s in scenarios}
        for m in IMPROVEMENT_METRICS if m in metrics}
    pooled = {m: _pairwise(groups, lambda x, y, m=m: pair_improvement(
        per_run, per_episode, controllers, x, y, scenarios, m, reps, seed)) for m in pi}

    learned = [g for g in groups if g not in controllers]
    # A profile is over (run, scenario) scores: the runs evaluated on every scenario.
    complete_rows = {g: [[per_run[g, s, "success"][p] for s in scenarios]
                         for p in _policies(per_run, g, scenarios, "success")
                         if all(p in per_run[g, s, "success"] for s in scenarios)]
                     for g in groups} if "success" in metrics else {}
    profiles = success_profiles(
        {g: np.array(rows) for g, rows in complete_rows.items() if rows},
        _TAUS, reps, seed) if complete_rows else {}
    # rliable's aggregates over (run, scenario) success scores, as the profiles
    over_scenarios = {g: task_aggregates(np.array(rows), reps, seed)
                      for g, rows in complete_rows.items() if rows}
    efficiency = {g: sample_efficiency(curves[g], reps, seed) for g in learned if g in curves}
    efficiency = {g: v for g, v in efficiency.items() if v is not None}

    results = {
        "schema": SCHEMA,
        "suite": resolved["name"],
        "scenarios": scenarios,
        "metrics": {m: {"higher_is_better": m in HIGHER_IS_BETTER} for m in metrics},
        "groups": aggregates,
        "probability_of_improvement": pi,
        "probability_of_improvement_all_scenarios": pooled,
        "aggregate_success": over_scenarios,
        "success_profiles": {g: {"tau": _TAUS.tolist(), **{k: v.tolist() for k, v in p.items()}}
                             for g, p in profiles.items()},
        "sample_efficiency": {g: {k: np.asarray(v).tolist() for k, v in c.items()}
                              for g, c in efficiency.items()},
        "bootstrap": {"reps": reps, "seed": seed, "confidence": 0.95},
        "progress": progress,
        "provenance": _provenance_summary(out, resolved, done),
    }
    results = _rounded(results)
    dest.mkdir(parents=True, exist_ok=True)
    figures = write_figures(dest / REPORT_FIGURES, results, groups, controllers)
    figures += _flights(out, dest / REPORT_FIGURES, resolved, done["evaluations"], scenarios,
                        groups, controllers, figure_note(results["suite"], results["provenance"]))
    _write_table(dest / RUNS_CSV, runs)
    if summary:
        atomic_write_text(dest / SUITE, (out / SUITE).read_text())
    else:
        _write_table(dest / EPISODES, episodes)
    atomic_write_json(dest / RESULTS_JSON, results, allow_nan=False)
    atomic_write_text(dest / REPORT_MD, markdown(results, groups, summary) + "".join(
        f"\n![{p.stem}]({REPORT_FIGURES}/{p.name})\n" for p in figures))
    links = {} if summary else {
        g: [(f"s{spec['seed']}", f"trials/{t}/") for t, spec in resolved["trials"].items()
            if group_of(spec) == g and t in done["trials"]]
        for g in groups if g not in controllers}
    atomic_write_text(dest / REPORT_HTML, render(results, groups, links, figures, summary))
    return results


def _pairwise(groups: list[str], prob) -> dict[str, dict[str, dict[str, Any]]]:
    """``{x: {y: prob(x, y)}}`` for every ordered pair, computing each unordered pair once:
    ``P(Y > X) = 1 - P(X > Y)`` (ties count 1/2 both ways), and on the same bootstrap
    samples its interval is the mirror image ``[1 - hi, 1 - lo]``."""
    table: dict[str, dict[str, dict[str, Any]]] = {g: {} for g in groups}
    for i, x in enumerate(groups):
        for y in groups[i + 1:]:
            r = prob(x, y)
            table[x][y] = r
            table[y][x] = {**r, "p": 1.0 - r["p"], "ci": [1.0 - r["ci"][1], 1.0 - r["ci"][0]]}
    return {x: {y: table[x][y] for y in groups if y != x} for x in groups}


def pair_improvement(per_run: dict, per_episode: dict, controllers: set[str], x: str, y: str,
                     scenarios: list[str], metric: str, reps: int, seed: int
                     ) -> dict[str, Any]:
    """``P(x > y)`` on ``metric`` over ``scenarios`` (one: that scenario's; several:
    rliable's multi-task form, the mean over scenarios of the per-scenario probability).

    Runs against runs, a controller being one run (its test mean), but for two
    controllers: one run each, they are compared over their test episodes (interval over
    episodes), and over several scenarios by the mean of those probabilities (no interval).

    Args:
        per_run: ``{(group, scenario, metric): {policy: run score}}``.
        per_episode: ``{(group, scenario, metric): (episodes,) values}``.
        controllers: the groups that are controllers.
    """
    if x in controllers and y in controllers:
        each = [improvement(per_episode[x, s, metric][:, None],
                            per_episode[y, s, metric][:, None], metric,
                            reps if len(scenarios) == 1 else 0, seed, unit="episodes")
                for s in scenarios]
        if len(each) == 1:
            return each[0]
        ps = [r["p"] for r in each if r["tasks"]]
        return {"p": float(np.mean(ps)) if ps else math.nan, "ci": [math.nan, math.nan],
                "interval": "none", "tasks": len(ps)}
    return improvement(_run_table(per_run, x, scenarios, metric),
                       _run_table(per_run, y, scenarios, metric), metric, reps, seed)


def _policies(per_run: dict, group: str, scenarios: list[str], metric: str) -> list[str]:
    """The runs (policies) of one group evaluated on any of ``scenarios``, in the order
    they first appear."""
    return list(dict.fromkeys(p for s in scenarios for p in per_run[group, s, metric]))


def _run_table(per_run: dict, group: str, scenarios: list[str], metric: str) -> np.ndarray:
    """``(runs, scenarios)`` scores of one group (one row for a controller; NaN where a
    run has no evaluation of a scenario)."""
    return np.array([[per_run[group, s, metric].get(p, math.nan) for s in scenarios]
                     for p in _policies(per_run, group, scenarios, metric)],
                    dtype=float).reshape(-1, len(scenarios))


#: Significant digits of the numbers in results.json: numpy's sums may differ in the last
#: bits from one process to the next (SIMD paths depend on memory alignment), and a
#: report recomputed from the same files must give the same file.
DIGITS = 10


def _rounded(obj: Any) -> Any:
    """``obj`` with floats rounded to :data:`DIGITS` and NaN / inf as ``None`` (JSON has
    no NaN: what does not exist is null)."""
    if isinstance(obj, float):
        return float(f"{obj:.{DIGITS}g}") if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _rounded(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_rounded(v) for v in obj]
    return obj


def _controllers(resolved: dict[str, Any]) -> set[str]:
    return {e["policy"] for e in resolved["evaluations"].values() if e["trial"] is None}


def _write_table(path: Path, rows: list[dict[str, Any]]) -> None:
    """Every column any row has, in order of first appearance; a row without one leaves
    it empty (only the DOB policies have observer columns)."""
    columns = list(dict.fromkeys(k for row in rows for k in row))
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, restval="", lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(path, buf.getvalue())


def _flights(out: Path, folder: Path, resolved: dict[str, Any], done: set[str],
             scenarios: list[str], groups: list[str], controllers: set[str], note: str
             ) -> list[Path]:
    """The flight pictures (:mod:`sweeps.flights`) of the finished evaluations."""
    from hauq_env.evaluation.disturbances import GUST_PROTOCOLS

    evals = resolved["evaluations"]
    group = {e: _evaluation_group(resolved, ev) for e, ev in evals.items()}
    headline = headline_evaluations(out, resolved, done, group)
    if not headline:
        return []
    first = evals[next(iter(headline.values()))]
    return flight_figures(out, folder, headline, scenarios, groups,
                          styles(groups, controllers), GUST_PROTOCOLS[first["gust"]],
                          first["seed"], note)
