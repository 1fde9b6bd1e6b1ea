"""Where a result came from: the command, the package versions, the git commit, the
machine and the time, for the manifest every results folder and run folder carries; and
whether a finished result still means what its settings say (the one staleness rule of
the sweep's tasks and the tuning studies: a record keeps the hash of the settings that
made it, and a record of another hash is stale)."""

from __future__ import annotations

import datetime as _dt
import hashlib
import importlib.metadata
import json
import os
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

__all__ = ["manifest", "git_commit", "versions", "machine", "config_hash", "StaleResultError",
           "check_fresh_record"]

_PACKAGES = ("hauq", "numpy", "numba", "gymnasium", "scipy", "stable_baselines3", "torch")


def versions() -> dict[str, str | None]:
    """Installed versions of Python and the packages results depend on (``None``: absent)."""
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            out[name] = importlib.metadata.version(name.replace("_", "-"))
        except importlib.metadata.PackageNotFoundError:
            out[name] = None
    return out


def git_commit(path: Path | str | None = None) -> str | None:
    """The checked-out commit of the repository holding ``path`` (default: this
    package), with ``+dirty`` if tracked files differ from it; ``None`` outside git."""
    where = Path(path) if path is not None else Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                              text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=where, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def manifest(command: list[str], more_versions: dict[str, str | None] | None = None,
             **fields: Any) -> dict[str, Any]:
    """A manifest: ``command`` (argv as run), ``created_utc``, ``versions`` (the core's,
    with ``more_versions`` added: e.g. a learning backend's libraries), ``git_commit``,
    ``machine`` (platform, processor, CPU count), then ``fields``."""
    return {
        "command": " ".join(["python", *command]),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "versions": {**versions(), **(more_versions or {})},
        "git_commit": git_commit(),
        "machine": machine(),
        **fields,
    }


def machine() -> dict[str, Any]:
    """The machine: host name, platform, processor (its model name where the OS gives
    one), CPU count, the Python executable."""
    return {"host": platform.node(), "platform": platform.platform(),
            "processor": _cpu_model() or platform.processor() or platform.machine(),
            "cpus": os.cpu_count(), "python_executable": sys.executable}


def _cpu_model() -> str | None:
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.partition(":")[2].strip()
    except OSError:
        pass
    return None



class StaleResultError(RuntimeError):
    """A finished result whose settings' hash is not the one it is asked to have."""


def config_hash(obj: Any) -> str:
    """SHA-256 of ``obj`` as canonical JSON (sorted keys): the hash of a result's
    settings."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=list)
    return hashlib.sha256(text.encode()).hexdigest()


def check_fresh_record(where: Path | str, found: Any, expected: str, remedy: str) -> None:
    """Refuse a result at ``where`` whose recorded hash ``found`` is not ``expected``.

    Raises:
        StaleResultError: naming both hashes and ``remedy`` (what the user can do).
    """
    if found != expected:
        raise StaleResultError(f"{where} was made by a different configuration (hash "
                               f"{str(found)[:12]}, the settings' is {expected[:12]}); "
                               f"{remedy}")
