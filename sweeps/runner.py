"""Running a suite on Ray: trials and evaluations as Ray tasks of one CPU each.

Without an address, :func:`start_ray` starts a fresh local instance (``address="local"``:
never a cluster an earlier ``ray start`` left recorded in Ray's temp folder) with every
process bound to 127.0.0.1 and the dashboard off, and checks that every node reports the
loopback address; Ray has no authentication, so nothing of it listens on a network
interface. With an address (``auto`` or ``host:port``) it joins that cluster.

Each task sets torch and numba to one thread in the worker (workers are reused), builds its
envs there (nothing is pickled but the spec and a path), and writes its results under the
output folder (shared by every node: a local disk for one machine, a shared file system for
a cluster). A task whose worker dies is retried ``retries`` times and resumes from its
newest complete checkpoint; a task that raises is recorded as failed (``failures/<id>.txt``)
and the other tasks go on. The numba kernels are compiled once in the driver before any
task starts, so workers load them from the cache instead of compiling at once.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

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

LOOPBACK = "127.0.0.1"
#: Environment of every worker: one thread each for numba, OpenMP and MKL.
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
# Ray binds to the network interface unless this is 0 before it starts (then it uses
# 127.0.0.1 for every node of a local instance).
_LOOPBACK_SETTING = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"


def start_ray(address: str | None = None, num_cpus: int | None = None) -> None:
    """Start a local Ray instance on the loopback address, or join ``address``.

    Raises:
        RuntimeError: a local node reports an address other than 127.0.0.1.
    """
    if address is None:
        _loopback_only()
    import ray

    runtime_env = {"env_vars": dict(WORKER_ENV)}
    if address is None:
        ray.init(address="local", num_cpus=num_cpus, include_dashboard=False,
                 runtime_env=runtime_env, log_to_driver=False, configure_logging=False)
        bad = [n["NodeManagerAddress"] for n in ray.nodes()
               if n["NodeManagerAddress"] != LOOPBACK]
        if bad:
            ray.shutdown()
            raise RuntimeError(f"the local Ray instance bound to {bad[0]}, not {LOOPBACK}")
    else:
        ray.init(address=address, runtime_env=runtime_env, log_to_driver=False,
                 configure_logging=False)


def _loopback_only() -> None:
    """Make Ray use 127.0.0.1 for the nodes it starts: its setting is read when ``ray`` is
    imported (and inherited by the processes it starts), so it is set in the environment
    and, if ``ray`` is imported already, in its constants too. Ray's usage statistics,
    which it would otherwise send to its developers, are switched off."""
    os.environ[_LOOPBACK_SETTING] = "0"
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    constants = sys.modules.get("ray._private.ray_constants")
    if constants is not None:
        constants.ENABLE_RAY_CLUSTER = False


def stop_ray() -> None:
    """Shut Ray down, also when its start was interrupted (its processes are stopped)."""
    import ray

    ray.shutdown()


def check_fresh(resolved: dict[str, Any], out: Path) -> None:
    """Refuse (``StaleResultError``) any finished result the suite now means otherwise."""
    for _, spec, _, record in task_records(resolved, out):
        read_done(record, spec["hash"])


def _remote(fn: Callable, retries: int) -> Any:
    import ray

    return ray.remote(num_cpus=1, max_retries=retries, retry_exceptions=False)(fn)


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
    trial_task, eval_task = _remote(run_trial, retries), _remote(run_evaluation, retries)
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
            reason = _one_line(exc)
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


def _one_line(exc: BaseException) -> str:
    """The last line of what a task raised (its exception), or the Ray error's name."""
    cause = getattr(exc, "cause", None)
    if isinstance(cause, BaseException):
        return f"{type(cause).__name__}: {cause}".splitlines()[0]
    lines = [ln for ln in str(exc).splitlines() if ln.strip()]
    return f"{type(exc).__name__}: {lines[-1] if lines else ''}"
