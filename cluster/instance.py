"""The Ray instance an experiment's tasks run on, and its tasks.

Without an address, :func:`start_ray` starts a fresh local instance (``address="local"``:
never a cluster an earlier ``ray start`` left recorded in Ray's temp folder) with every
process bound to 127.0.0.1 and the dashboard off, and checks that every node reports the
loopback address; Ray has no authentication, so nothing of it listens on a network
interface. With an address (``auto`` or ``host:port``) it joins that cluster. Every worker
computes on one thread (:data:`WORKER_ENV`): a task is one CPU (:func:`remote`).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any

__all__ = ["LOOPBACK", "WORKER_ENV", "start_ray", "stop_ray", "remote", "one_line",
           "cluster_cpus"]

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


def remote(fn: Callable, retries: int) -> Any:
    """``fn`` as a Ray task of one CPU, run again up to ``retries`` times when its worker
    dies (not when it raises: that is the task's failure)."""
    import ray

    return ray.remote(num_cpus=1, max_retries=retries, retry_exceptions=False)(fn)


def one_line(exc: BaseException) -> str:
    """The last line of what a task raised (its exception), or the Ray error's name."""
    cause = getattr(exc, "cause", None)
    if isinstance(cause, BaseException):
        return f"{type(cause).__name__}: {cause}".splitlines()[0]
    lines = [ln for ln in str(exc).splitlines() if ln.strip()]
    return f"{type(exc).__name__}: {lines[-1] if lines else ''}"


def cluster_cpus() -> int | None:
    """CPUs of the Ray cluster this process runs in (how many one-CPU tasks run at once),
    or ``None`` outside Ray."""
    ray = sys.modules.get("ray")  # a task on Ray has imported it; nothing else needs to
    if ray is None or not ray.is_initialized():
        return None
    return int(ray.cluster_resources().get("CPU", 0))
