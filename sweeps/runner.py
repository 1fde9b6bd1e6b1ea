"""Running a suite on Ray: trials and evaluations as Ray tasks of one CPU each, on the
instance :mod:`cluster.instance` starts (a local one bound to 127.0.0.1, or a cluster
joined by address; its names are re-exported here).

Each task sets torch and numba to one thread in the worker (workers are reused), builds its
envs there (nothing is pickled but the spec and a path), and writes its results under the
output folder (shared by every node: a local disk for one machine, a shared file system for
a cluster). A task whose worker dies is retried ``retries`` times and resumes from its
newest complete checkpoint; a task that raises is recorded as failed (``failures/<id>.txt``)
and the other tasks go on. The numba kernels are compiled once in the driver before any
task starts, so workers load them from the cache instead of compiling at once.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from cluster.instance import LOOPBACK, WORKER_ENV, one_line, remote, start_ray, stop_ray
from hauq_env.envs.warm import warm_kernels
from hauq_env.fileio import atomic_write_text
from sweeps.jobs import run_evaluation, run_trial
from sweeps.layout import (
    StaleResultError,
    done_record,
    failure_path,
    read_done,
    task_records,
)

__all__ = ["LOOPBACK", "WORKER_ENV", "start_ray", "stop_ray", "warm_kernels", "check_fresh",
           "run_suite"]

def check_fresh(resolved: dict[str, Any], out: Path) -> None:
    """Refuse (``StaleResultError``) any finished result the suite now means otherwise."""
    for _, spec, _, record in task_records(resolved, out):
        read_done(record, spec["hash"])


def run_suite(resolved: dict[str, Any], out: Path, retries: int,
              on_event: Callable[[str, str, dict[str, Any] | None], None] | None = None
              ) -> dict[str, str]:
    """Run every trial and evaluation not yet done (Ray must be started).

    Evaluations of a trial start when it ends; controllers' at once.

    Args:
        on_event: called with ``(kind, id, record)``: ``kind`` is ``"skip"`` (done
            already), ``"start"``, ``"done"`` or ``"failed"`` (record ``None``; the
            reason is in ``failures/<id>.txt``).

    Returns:
        id -> ``"done"`` or ``"failed"`` for every trial and evaluation.
    """
    import ray

    report = on_event or (lambda kind, task_id, record: None)
    trial_task, eval_task = remote(run_trial, retries), remote(run_evaluation, retries)
    out_s = str(out)
    pending: dict[Any, tuple[str, str]] = {}  # ref -> (kind, id)
    status: dict[str, str] = {}
    evals_of: dict[str, list[dict[str, Any]]] = {}
    for e in resolved["evaluations"].values():
        evals_of.setdefault(e["trial"] or "", []).append(e)

    def submit(kind: str, spec: dict[str, Any]) -> None:
        record = done_record(kind, spec, out)
        if record is not None:
            status[spec["id"]] = "done"
            report("skip", spec["id"], record)
            if kind == "trials":
                for e in evals_of.get(spec["id"], []):
                    submit("evaluations", e)
            return
        failure_path(out, spec["id"]).unlink(missing_ok=True)
        task = trial_task if kind == "trials" else eval_task
        pending[task.remote(spec, out_s)] = (kind, spec["id"])
        report("start", spec["id"], None)

    for e in evals_of.get("", []):
        submit("evaluations", e)
    for t in resolved["trials"].values():
        submit("trials", t)
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        ref = ready[0]
        kind, task_id = pending.pop(ref)
        try:
            record = ray.get(ref)
        except (ray.exceptions.RayError, StaleResultError) as exc:
            reason = one_line(exc)
            path = failure_path(out, task_id)
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(path, f"{time.strftime('%Y-%m-%dT%H:%M:%S')} {reason}\n")
            status[task_id] = "failed"
            report("failed", task_id, None)
            if kind == "trials":
                for e in evals_of.get(task_id, []):
                    status[e["id"]] = "failed"
                    atomic_write_text(failure_path(out, e["id"]),
                                      f"its trial {task_id} failed\n")
                    report("failed", e["id"], None)
            continue
        status[task_id] = "done"
        report("done", task_id, record)
        if kind == "trials":
            for e in evals_of.get(task_id, []):
                submit("evaluations", e)
    return status
