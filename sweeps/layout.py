"""The layout of a sweep folder, in one place: every file and folder name, and reading
a task's record.

::

    suite.yml                     the suite file as given
    suite.resolved.json           every trial and evaluation spec, with its hash
    manifest.json                 the runs of sweep.py run on the folder
    trials/<trial id>/            a train.py run folder, plus trial.json (written last)
    trials/.<trial id>.attempts   how many times the trial was started
    trials/.<trial id>.worker     host and process id of its latest attempt
    evaluations/<evaluation id>/  episodes.csv, flight.csv (its first test episode's
                                  positions, without and with the gust) and result.json
                                  (written as a whole)
    failures/<task id>.txt        why a task failed (removed when it is started again)
    report.md, report.html, results.json, runs.csv, episodes.csv, figures/   the report
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from agents.bundle import MANIFEST as BUNDLE_MANIFEST
from hauq_env.evaluation.results import EPISODES
from hauq_env.fileio import LOCK_NAME
from hauq_env.provenance import StaleResultError, check_fresh_record

#: An evaluation's recorded flight (``hauq_env.evaluation.results.flight_csv_text``).
FLIGHT = "flight.csv"

__all__ = ["SUITE", "RESOLVED", "MANIFEST", "RECORDS", "EPISODES", "FLIGHT", "REPORT_MD",
           "REPORT_HTML", "RESULTS_JSON", "RUNS_CSV", "REPORT_FIGURES", "LOCK",
           "StaleResultError",
           "task_dir", "trial_dir", "evaluation_dir", "worker_path", "attempts_path",
           "failure_path", "task_records", "read_done", "done_record", "read_resolved"]

#: The suite file as given, and resolved into specs.
SUITE, RESOLVED = "suite.yml", "suite.resolved.json"
#: The folder's provenance: the runs of ``sweep.py run`` on it.
MANIFEST = "manifest.json"
#: The report's files (sweeps.report), in a sweep folder and in a summary copy of it; the
#: per-episode table is EPISODES, as in an evaluation's folder.
REPORT_MD, REPORT_HTML, RESULTS_JSON, RUNS_CSV = ("report.md", "report.html", "results.json",
                                                  "runs.csv")
REPORT_FIGURES = "figures"
#: The lock file a run holds in its folder (hauq_env.fileio.FolderLock's default).
LOCK = LOCK_NAME


def read_resolved(out: Path) -> dict[str, Any]:
    """A sweep folder's resolved suite.

    Raises:
        ValueError: one line: the file is missing, unreadable or not a resolved suite.
    """
    path = Path(out) / RESOLVED
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ValueError(f"{out} holds no sweep ({RESOLVED} missing)") from None
    except (OSError, ValueError) as exc:
        raise ValueError(f"{out} holds no readable sweep ({RESOLVED}: "
                         f"{str(exc).splitlines()[0]})") from None
    if not (isinstance(data, dict) and isinstance(data.get("name"), str)
            and all(isinstance(data.get(k), dict) and all(isinstance(v, dict)
                                                          for v in data[k].values())
                    for k in ("trials", "evaluations"))):
        raise ValueError(f"{out} holds no readable sweep ({RESOLVED} is not a resolved "
                         "suite: a name and mappings of trials and evaluations)")
    return data


#: The record each kind of task writes last (its folder is ``<out>/<kind>/<id>``).
RECORDS = {"trials": "trial.json", "evaluations": "result.json"}


def task_dir(out: Path, kind: str, task_id: str) -> Path:
    """``<out>/<kind>/<id>``: the folder of a task (``kind`` a key of :data:`RECORDS`)."""
    return Path(out) / kind / task_id


def trial_dir(out: Path, trial_id: str) -> Path:
    return task_dir(out, "trials", trial_id)


def failure_path(out: Path, task_id: str) -> Path:
    """``failures/<id>.txt``: why the task failed."""
    return Path(out) / "failures" / f"{task_id}.txt"


def worker_path(out: Path, trial_id: str) -> Path:
    """``trials/.<id>.worker``: host and process id of the trial's latest attempt."""
    return Path(out) / "trials" / f".{trial_id}.worker"


def attempts_path(out: Path, trial_id: str) -> Path:
    """``trials/.<id>.attempts``: how many times the trial was started."""
    return Path(out) / "trials" / f".{trial_id}.attempts"


def evaluation_dir(out: Path, evaluation_id: str) -> Path:
    return task_dir(out, "evaluations", evaluation_id)


def task_records(resolved: dict[str, Any], out: Path
                 ) -> Iterator[tuple[str, dict[str, Any], Path, Path]]:
    """``(kind, spec, folder, record path)`` of every trial, then every evaluation."""
    for kind, name in RECORDS.items():
        for task_id, spec in resolved[kind].items():
            folder = task_dir(out, kind, task_id)
            yield kind, spec, folder, folder / name


def read_done(path: Path, expected_hash: str) -> dict[str, Any] | None:
    """The record ``path`` (trial.json / result.json) if it exists with this hash;
    ``None`` if it is missing or cannot be read as a record (truncated, not a JSON
    object): the task is to be done (again).

    Raises:
        StaleResultError: it exists with another hash.
    """
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict):
        return None
    check_fresh_record(path.parent, record.get("hash"), expected_hash,
                       "use another --out, or --force to discard it")
    return record




def done_record(kind: str, spec: dict[str, Any], out: Path) -> dict[str, Any] | None:
    """The record of a task that is done: its record made with the suite's hash (see
    :func:`read_done`) and the data it stands for complete: a trial's final model bundle,
    an evaluation's ``episodes.csv`` with one row per planned episode. ``None``: the task
    is to be done (again).

    Raises:
        StaleResultError: its record was made with another hash.
    """
    folder = task_dir(out, kind, spec["id"])
    record = read_done(folder / RECORDS[kind], spec["hash"])
    if record is None:
        return None
    if kind == "trials":
        final = record.get("final_model")
        ok = isinstance(final, str) and (folder / final / BUNDLE_MANIFEST).is_file()
    else:
        ok = _rows(folder / EPISODES) == spec["episodes"]
    return record if ok else None


def _rows(path: Path) -> int | None:
    """Data rows of a CSV file (its lines but the header; ``None``: unreadable)."""
    try:
        with path.open("rb") as fh:
            return max(0, sum(1 for line in fh if line.strip()) - 1)
    except OSError:
        return None
