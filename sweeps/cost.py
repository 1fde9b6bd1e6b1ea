"""What a sweep costs, and how long what is left of it takes.

Per-task durations come from a sweep folder: measured where a task is done (its record
carries the suite's hash, as ``sweep.py status`` counts it: a trial's training wall time
from its ``evaluations.csv``, an evaluation's ``wall_time_s``), else
estimated from the finished tasks of their kind: a trial by the mean time of its group's
finished trials (same budget), else by its own timesteps at the mean timesteps per second
of its algorithm's finished trials (any variant or scenario: another budget, another
number of envs or another history change the rate, so this is the rougher estimate), else
by an assumed figure; evaluations by the mean of those of trained models or of
controllers. :func:`makespan` replays the runner's order on N one-CPU
workers (controllers' evaluations and every trial queued at the start in the suite's
order, a trial's evaluations queued when it ends; each task to the first free worker);
:func:`time_left` does the same for the tasks not done yet, a started trial counted for
the share of its timesteps it has still to train. Used by ``sweep.py status`` and
``benchmarks/sweep_cost.py``.
"""

from __future__ import annotations

import csv
import heapq
import json
import statistics
from collections import deque
from pathlib import Path
from typing import Any

from agents.run_folder import EVALUATIONS
from sweeps.layout import RESOLVED, StaleResultError, done_record, trial_dir
from sweeps.statistics import group_of

__all__ = ["training_time", "measure", "makespan", "time_left", "newest_cpus"]


def _newest_evaluation(folder: Path) -> dict[str, str] | None:
    """The last row of a trial's ``evaluations.csv`` (``None``: no file or no row)."""
    try:
        with (folder / EVALUATIONS).open(newline="") as fh:
            rows = list(csv.DictReader(fh))
    except OSError:
        return None
    return rows[-1] if rows else None


def _done(kind: str, spec: dict[str, Any], out: Path) -> dict[str, Any]:
    """The record of a task done (:func:`~sweeps.layout.done_record`), else ``{}`` (a
    stale record is redone, so it counts as not done)."""
    try:
        return done_record(kind, spec, out) or {}
    except StaleResultError:
        return {}


def training_time(folder: Path, record: dict[str, Any]) -> tuple[float, float] | None:
    """(wall seconds of training, timesteps) of a finished trial, from its curve (whose
    wall time goes on across resumes), or ``None`` if it is not finished (``record``, its
    :func:`_done` trial record, is empty) or has no curve."""
    row = _newest_evaluation(folder) if record else None
    if row is None:
        return None
    return float(row["wall_time_s"]), float(row["timesteps"])


def measure(out: Path, assume: dict[str, float] | None = None) -> dict[str, Any]:
    """Per-task durations of a sweep folder: measured where done, estimated otherwise
    (``None`` where nothing to estimate from)."""
    assume = assume or {}
    resolved = json.loads((out / RESOLVED).read_text())
    trials: dict[str, dict[str, Any]] = {}
    for tid, spec in resolved["trials"].items():
        record = _done("trials", spec, out)
        measured = training_time(trial_dir(out, tid), record)
        record = record if measured else {}
        trials[tid] = {"group": group_of(spec), "algo": spec["algo"], "done": bool(measured),
                       "seconds": measured and measured[0],
                       "timesteps": measured and measured[1],
                       "planned_timesteps": spec["timesteps"],
                       "cluster_cpus": record.get("cluster_cpus"),
                       "finished_utc": record.get("finished_utc")}
    evaluations: dict[str, dict[str, Any]] = {}
    for eid, spec in resolved["evaluations"].items():
        record = _done("evaluations", spec, out)
        evaluations[eid] = {"trial": spec["trial"], "seconds": record.get("wall_time_s"),
                            "kind": "controller" if spec["trial"] is None else "model",
                            "cluster_cpus": record.get("cluster_cpus"),
                            "finished_utc": record.get("finished_utc")}
    groups: dict[str, list[float]] = {}  # group -> seconds of its finished trials
    rates: dict[str, list[float]] = {}  # algorithm -> timesteps/s of its finished trials
    for t in trials.values():
        if t["seconds"] is not None:
            groups.setdefault(t["group"], []).append(t["seconds"])
            rates.setdefault(t["algo"], []).append(t["timesteps"] / t["seconds"])
    kinds: dict[str, list[float]] = {}
    for e in evaluations.values():
        if e["seconds"] is not None:
            kinds.setdefault(e["kind"], []).append(e["seconds"])
    for t in trials.values():
        t["estimated"] = None
        if t["seconds"] is not None:
            continue
        if t["group"] in groups:
            t["estimated"], t["seconds"] = t["group"], statistics.fmean(groups[t["group"]])
        elif t["algo"] in rates:
            t["estimated"] = f"{t['algo']}'s timesteps/s"
            t["seconds"] = t["planned_timesteps"] / statistics.fmean(rates[t["algo"]])
        elif t["algo"] in assume:
            t["estimated"], t["seconds"] = f"assumed {t['algo']}", assume[t["algo"]]
    for e in evaluations.values():
        e["estimated"] = e["seconds"] is None
        if e["estimated"]:
            e["seconds"] = statistics.fmean(kinds[e["kind"]]) if e["kind"] in kinds else None
    return {"suite": resolved["name"], "trials": trials, "evaluations": evaluations}


def makespan(cost: dict[str, Any], cpus: int) -> float:
    """Wall seconds of the whole sweep on ``cpus`` one-CPU workers, replaying the runner's
    order with the tasks' durations (see the module docstring)."""
    evals_of: dict[str | None, list[float]] = {}
    for e in cost["evaluations"].values():
        evals_of.setdefault(e["trial"], []).append(e["seconds"])
    queue: deque[tuple[str | None, float]] = deque(
        [(None, s) for s in evals_of.get(None, [])]
        + [(tid, t["seconds"]) for tid, t in cost["trials"].items()])
    free = [0.0] * cpus  # when each worker is next free
    running: list[tuple[float, str]] = []  # (end, trial id) of trials not yet ended
    now = end = 0.0
    while queue or running:
        while queue:
            tid, seconds = queue.popleft()
            start = max(heapq.heappop(free), now)
            heapq.heappush(free, start + seconds)
            end = max(end, start + seconds)
            if tid is not None:
                heapq.heappush(running, (start + seconds, tid))
        if running:  # the next trial to end queues its evaluations
            now, tid = heapq.heappop(running)
            queue.extend((None, s) for s in evals_of.get(tid, []))
    return end


def _trained_share(folder: Path, timesteps: int) -> float:
    """Share of its timesteps an unfinished trial has trained (its newest held-out
    evaluation; 0 when it has none yet)."""
    row = _newest_evaluation(folder)
    try:
        return min(float(row["timesteps"]) / timesteps, 1.0) if row else 0.0
    except (KeyError, ValueError):
        return 0.0


def time_left(out: Path, cost: dict[str, Any], cpus: int) -> dict[str, Any]:
    """What the tasks not done yet cost: ``{"cpu_seconds", "wall_seconds", "unknown"}``.

    Args:
        out: the sweep folder of ``cost`` (for the progress of started trials).
        cost: :func:`measure` of ``out``.
        cpus: one-CPU workers to spread the work over.

    Returns:
        CPU and wall seconds; a task without an estimate counts 0 and ``unknown`` names
        its algorithm (or kind of evaluation): the figures are then lower bounds.
    """
    resolved = json.loads((out / RESOLVED).read_text())
    trials = {}
    for tid, t in cost["trials"].items():
        if t["done"]:
            continue
        share = _trained_share(trial_dir(out, tid), resolved["trials"][tid]["timesteps"])
        trials[tid] = {"seconds": None if t["seconds"] is None
                       else t["seconds"] * (1.0 - share), "algo": t["algo"]}
    evaluations = {eid: {"trial": e["trial"] if e["trial"] in trials else None,
                         "seconds": e["seconds"], "kind": e["kind"]}
                   for eid, e in cost["evaluations"].items() if e["estimated"]}
    unknown = sorted({t["algo"] for t in trials.values() if t["seconds"] is None}
                     | {f"evaluations of {e['kind']}s" for e in evaluations.values()
                        if e["seconds"] is None})
    for task in [*trials.values(), *evaluations.values()]:
        task["seconds"] = task["seconds"] or 0.0
    left = {"trials": trials, "evaluations": evaluations}
    cpu = sum(t["seconds"] for t in trials.values()) + sum(
        e["seconds"] for e in evaluations.values())
    return {"cpu_seconds": cpu, "wall_seconds": makespan(left, cpus), "unknown": unknown}


def newest_cpus(cost: dict[str, Any]) -> int | None:
    """CPUs of the Ray instance the task that finished last ran on (among the tasks that
    recorded both; ``None`` if none did)."""
    found = [(t["finished_utc"], t["cluster_cpus"])
             for t in [*cost["trials"].values(), *cost["evaluations"].values()]
             if t.get("cluster_cpus") and t.get("finished_utc")]
    return int(max(found)[1]) if found else None
