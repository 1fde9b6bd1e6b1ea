"""The state of a sweep's output folder, read from its files alone (``sweep.py status``).

Every trial and evaluation of ``suite.resolved.json`` is one of: ``done`` (its record with
the suite's hash), ``failed`` (``failures/<id>.txt``), ``running``, ``interrupted``
(started, not running now: the next ``run`` resumes it, or the live one when a CPU is
free) or ``pending`` (not started). A started trial is running if a live ``sweep.py run``
holds the folder's lock and its worker process (``trials/.<id>.worker``) is alive and has
started no trial since; on another host, where the process cannot be looked up, the live
lock alone decides. A started evaluation is running if a live run holds the lock.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from hauq_env.fileio import TEMP_MARK, _alive, lock_holder
from sweeps.layout import (
    LOCK,
    RESOLVED,
    StaleResultError,
    attempts_path,
    done_record,
    failure_path,
    read_resolved,
    task_records,
    worker_path,
)

__all__ = ["RESOLVED", "STATES", "sweep_status", "driver_alive", "status_lines", "hours"]

#: The resolved suite in an output folder.
STATES = ("done", "running", "interrupted", "failed", "pending", "stale")


def driver_alive(out: Path) -> bool:
    """Whether a live process holds the output folder's lock."""
    return lock_holder(Path(out) / LOCK) is not None


def _started(out: Path, kind: str, folder: Path) -> bool:
    """A trial's run folder or attempt count, or an evaluation's staged folder, exists."""
    return (folder.exists()
            or (kind == "trials" and attempts_path(out, folder.name).exists())
            or any(folder.parent.glob(f".{folder.name}{TEMP_MARK}*")))


def _running_trials(out: Path, resolved: dict[str, Any]) -> set[str]:
    """Trials whose worker runs them now: per live process of this host, the trial it
    started last; every started trial of another host."""
    here = os.uname().nodename  # as the trial writes it
    newest: dict[int, tuple[float, str]] = {}  # pid -> (when noted, trial id)
    elsewhere: set[str] = set()
    for trial_id in resolved["trials"]:
        path = worker_path(out, trial_id)
        try:
            host, pid = path.read_text().split()
            when = path.stat().st_mtime
        except (OSError, ValueError):
            continue
        if host != here:
            elsewhere.add(trial_id)
        elif _alive(int(pid)) and when >= newest.get(int(pid), (-1.0, ""))[0]:
            newest[int(pid)] = (when, trial_id)
    return elsewhere | {trial_id for _, trial_id in newest.values()}


def sweep_status(out: Path | str) -> dict[str, Any]:
    """``{"trials": {id: state}, "evaluations": {id: state}, "reasons": {id: line}}``.

    Raises:
        ValueError: ``out`` holds no resolved suite.
    """
    out = Path(out)
    resolved = read_resolved(out)
    live = driver_alive(out)
    running = _running_trials(out, resolved) if live else set()
    result: dict[str, Any] = {"trials": {}, "evaluations": {}, "reasons": {}}
    for kind, spec, folder, _ in task_records(resolved, out):
        task_id = spec["id"]
        try:
            done = done_record(kind, spec, out) is not None
        except StaleResultError:
            result[kind][task_id] = "stale"
            continue
        failure = failure_path(out, task_id)
        if done:
            state = "done"
        elif failure.is_file():
            state = "failed"
            result["reasons"][task_id] = failure.read_text().strip()
        elif _started(out, kind, folder):
            running_now = task_id in running if kind == "trials" else live
            state = "running" if running_now else "interrupted"
        else:
            state = "pending"
        result[kind][task_id] = state
    return result


def hours(seconds: float) -> str:
    """A duration for people: ``1.5 h``, ``12 min`` or ``40 s``."""
    if seconds >= 3600:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 60:.0f} min" if seconds >= 60 else f"{seconds:.0f} s"


def status_lines(states: dict[str, Any], left: dict[str, Any], show_all: bool = False
                 ) -> list[str]:
    """``sweep.py status``'s text: per kind the counts by state, then every task not done
    (the pending ones with ``show_all``), with its reason; then the time left on
    ``left["cpus"]`` CPUs (:func:`sweeps.cost.time_left`)."""
    lines = []
    for kind in ("trials", "evaluations"):
        counts = {s: sum(1 for v in states[kind].values() if v == s) for s in STATES}
        line = ", ".join(f"{n} {s}" for s, n in counts.items() if n)
        lines.append(f"{kind}: {len(states[kind])} ({line or 'none'})")
        for task_id, state in states[kind].items():
            if state != "done" and (state != "pending" or show_all):
                reason = states["reasons"].get(task_id)
                lines.append(f"  {state:<11} {task_id}" + (f"  ({reason})" if reason else ""))
    unknown, cpus = left["unknown"], left["cpus"]
    if unknown and left["cpu_seconds"] == 0:
        lines.append("time left: unknown until a task of each kind has finished "
                     f"({', '.join(unknown)})")
    elif left["cpu_seconds"] > 0 or unknown:
        bound = "at least" if unknown else "about"
        lines.append(f"time left: {bound} {hours(left['wall_seconds'])} on {cpus} CPUs "
                     f"({hours(left['cpu_seconds'])} of CPU time, from the finished tasks' "
                     "durations" + (f"; without {', '.join(unknown)}: nothing of theirs "
                                    "finished to estimate by" if unknown else "") + ")")
    return lines
