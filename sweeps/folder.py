"""What ``sweep.py`` may write where: a sweep folder of its own, a summary folder, the
results a changed suite makes stale, and the folder's run history.

Each answer is a refusal in words (``None``: go ahead) or a ``ValueError`` naming the
folder and what to do, asked before any work, so the program only shows it.
"""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path
from typing import Any

from hauq_env.fileio import atomic_write_json, atomic_write_text
from hauq_env.options import OptionError
from sweeps.layout import (
    LOCK,
    MANIFEST,
    RESOLVED,
    RESULTS_JSON,
    SUITE,
    StaleResultError,
    attempts_path,
    read_done,
    read_resolved,
    task_records,
    worker_path,
)
from sweeps.options import RunArgs

__all__ = ["is_sweep_folder", "summary_refusal", "prepare_run", "discard_stale",
           "earlier_runs", "record_run"]

def is_sweep_folder(out: Path, suite_text: str | None = None) -> bool:
    """Whether ``sweep.py run`` may write into ``out``: absent, empty (but its lock), a
    sweep's own (its resolved suite), or one a run was killed in before it wrote its
    resolved suite: its suite file is the one being run (``suite_text``), byte for byte. A
    folder with some other ``suite.yml`` is a user's, not a sweep's."""
    if not out.is_dir():
        return True
    if (out / RESOLVED).is_file():
        return True
    if (out / SUITE).is_file():
        try:
            return suite_text is not None and (out / SUITE).read_text() == suite_text
        except (OSError, UnicodeDecodeError):
            return False
    return all(p.name == LOCK for p in out.iterdir())


def summary_refusal(dest: Path, out: Path) -> str | None:
    """Why ``--to dest`` cannot take a summary of the sweep in ``out`` (``None``: it can):
    it must be a new or empty folder, or a summary of the same suite (which a new summary
    replaces file by file); nothing else is overwritten."""
    from sweeps.report import SCHEMA

    if dest.exists() and not dest.is_dir():
        return "is a file; give a folder"
    if not dest.is_dir() or not any(dest.iterdir()) or dest.resolve() == out.resolve():
        return None
    name = read_resolved(out)["name"]
    try:
        previous = json.loads((dest / RESULTS_JSON).read_text())
    except (OSError, ValueError):
        return "is a non-empty folder without a sweep summary; give an empty folder"
    if not isinstance(previous, dict) or previous.get("schema") != SCHEMA \
            or previous.get("suite") != name:
        suite = previous.get("suite") if isinstance(previous, dict) else None
        return f"holds the summary of sweep {suite!r}, not {name!r}; give another folder"
    return None


def prepare_run(out: Path, suite_text: str, resolved: dict[str, Any], force: bool) -> None:
    """Make ``out`` the folder of the resolved suite: refuse another sweep's folder or
    results the suite now means otherwise (``force`` discards them, and writes a damaged
    resolved suite anew), then write the suite file and the resolved suite.

    Raises:
        ValueError: what stops the run, and the option that would let it go on.
    """
    from sweeps.runner import check_fresh

    if (out / RESOLVED).is_file():
        try:
            old = read_resolved(out)
        except ValueError as exc:
            if not force:
                raise OptionError("out", f"{exc}; {{force}} writes it anew from the suite",
                                  owner=RunArgs) from None
            old = resolved
        if old.get("name") != resolved["name"] and not force:
            raise OptionError("out", f"holds the sweep {old.get('name')!r}, not "
                              f"{resolved['name']!r}; use another {{out}} or {{force}}",
                              value=out, owner=RunArgs)
    try:
        check_fresh(resolved, out)
    except StaleResultError:
        if not force:
            raise
        discard_stale(resolved, out)
    atomic_write_text(out / SUITE, suite_text)
    atomic_write_json(out / RESOLVED, resolved)


def discard_stale(resolved: dict[str, Any], out: Path) -> None:
    """Remove the results whose hash is not the suite's, with a trial's attempt count and
    worker note (its next attempt is the first of a new trial)."""
    for kind, spec, folder, record in task_records(resolved, out):
        try:
            read_done(record, spec["hash"])
        except StaleResultError:
            shutil.rmtree(folder)
            if kind == "trials":
                attempts_path(out, spec["id"]).unlink(missing_ok=True)
                worker_path(out, spec["id"]).unlink(missing_ok=True)


def earlier_runs(out: Path) -> list[dict[str, Any]]:
    """The ``runs`` of the folder's manifest: one entry per ``run`` that finished (an
    interrupted one leaves no entry; its tasks' records keep their times)."""
    try:
        runs = json.loads((out / MANIFEST).read_text()).get("runs", [])
    except (OSError, ValueError, AttributeError):
        return []
    return list(runs) if isinstance(runs, list) else []


def record_run(out: Path, argv: list[str], suite: str, status: dict[str, str],
               ran: int, started: float, cpus: int, address: str | None) -> list[str]:
    """Write the folder's ``manifest.json`` after a ``run``: its provenance, the tasks done
    and failed, and the history of runs with this one last; returns the failed tasks."""
    from hauq_env.provenance import manifest

    wall = round(time.time() - started, 1)
    failed = sorted(k for k, v in status.items() if v == "failed")
    this_run = {"command": " ".join(["python", "sweep.py", *argv]),
                "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(started)),
                "address": address or "local", "cpus": cpus, "wall_time_s": wall,
                "ran": ran, "failed": len(failed)}
    atomic_write_json(out / MANIFEST, manifest(
        ["sweep.py", *argv], suite=suite, cpus=cpus, wall_time_s=wall,
        done=sum(v == "done" for v in status.values()), failed=failed,
        runs=[*earlier_runs(out), this_run]))
    return failed
