"""The state of a sweep's output folder, read from its files alone (``sweep.py status``).

Every trial and evaluation of ``suite.resolved.json`` is one of: ``done`` (its record with
the suite's hash), ``failed`` (``failures/<id>.txt``), ``running`` (started, and a live
``sweep.py run`` holds the folder's lock), ``interrupted`` (started, no live run: the next
``run`` resumes it) or ``pending`` (not started).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from agents.sweep.jobs import StaleResultError, read_done, task_records
from agents.sweep.runner import failure_path
from hauq_env.fileio import TEMP_MARK, _alive

__all__ = ["RESOLVED", "STATES", "sweep_status", "driver_alive"]

#: The resolved suite in an output folder.
RESOLVED = "suite.resolved.json"
STATES = ("done", "running", "interrupted", "failed", "pending", "stale")


def driver_alive(out: Path) -> bool:
    """Whether a live process holds the output folder's lock."""
    try:
        return _alive(int((Path(out) / ".lock").read_text().strip()))
    except (OSError, ValueError):
        return False


def _started(folder: Path) -> bool:
    """A trial's run folder or attempt count, or an evaluation's staged folder, exists."""
    return (folder.exists() or folder.with_name(f".{folder.name}.attempts").exists()
            or any(folder.parent.glob(f".{folder.name}{TEMP_MARK}*")))


def sweep_status(out: Path | str) -> dict[str, Any]:
    """``{"trials": {id: state}, "evaluations": {id: state}, "reasons": {id: line}}``.

    Raises:
        ValueError: ``out`` holds no resolved suite.
    """
    out = Path(out)
    try:
        resolved = json.loads((out / RESOLVED).read_text())
    except (OSError, ValueError):
        raise ValueError(f"{out} holds no sweep ({RESOLVED} missing or unreadable)") from None
    live = driver_alive(out)
    result: dict[str, Any] = {"trials": {}, "evaluations": {}, "reasons": {}}
    for kind, spec, folder, record in task_records(resolved, out):
        task_id = spec["id"]
        try:
            done = read_done(record, spec["hash"]) is not None
        except StaleResultError:
            result[kind][task_id] = "stale"
            continue
        failure = failure_path(out, task_id)
        if done:
            state = "done"
        elif failure.is_file():
            state = "failed"
            result["reasons"][task_id] = failure.read_text().strip()
        elif _started(folder):
            state = "running" if live else "interrupted"
        else:
            state = "pending"
        result[kind][task_id] = state
    return result
