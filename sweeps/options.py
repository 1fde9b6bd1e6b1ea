"""The options of ``sweep.py``'s commands, each defined once (:mod:`hauq_env.options`):
:class:`RunArgs`, :class:`StatusArgs`, :class:`ReportArgs`."""

from __future__ import annotations

from dataclasses import MISSING, dataclass
from pathlib import Path
from typing import ClassVar

from hauq_env.evaluation.summary import BOOTSTRAP_REPS
from hauq_env.options import Options, folder_argument, option

__all__ = ["RunArgs", "StatusArgs", "ReportArgs", "MAX_REPS", "COMMANDS"]

#: Most bootstrap replications of a report (memory: reps x runs x scenarios numbers).
MAX_REPS = 100_000


@dataclass
class RunArgs(Options):
    """``sweep.py run``: run (or resume) a suite."""

    prog: ClassVar[str] = "sweep.py run"

    suite: Path = option("suite file (YAML), e.g. suites/smoke.yml", default=MISSING,
                         positional=True, type=Path)
    out: Path = option("output folder: new, empty, or a sweep's own (resumed)",
                       default=MISSING, required=True, type=folder_argument)
    address: str | None = option("Ray cluster to join ('auto' or host:port); default: a "
                                 "local instance on 127.0.0.1, shut down at the end")
    num_cpus: int | None = option("CPUs of the local instance (default: all)", low=1)
    force: bool = option("discard finished results the suite now means otherwise",
                         default=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.address is not None and self.num_cpus is not None:
            raise self.fail("num_cpus", "applies to the local instance; a cluster has its "
                            "own CPUs")


@dataclass
class StatusArgs(Options):
    """``sweep.py status``: trials and evaluations done / running / failed."""

    prog: ClassVar[str] = "sweep.py status"

    out: Path = option("output folder of a run", default=MISSING, positional=True, type=Path)
    json: bool = option("print the states as JSON", default=False)
    all: bool = option("also list the pending tasks (default: counted only)", default=False)
    cpus: int | None = option("CPUs to estimate the time left for (default: those of the Ray "
                              "instance the newest finished task ran on)", low=1)


@dataclass
class ReportArgs(Options):
    """``sweep.py report``: recompute the report from the folder's files."""

    prog: ClassVar[str] = "sweep.py report"

    out: Path = option("output folder of a run", default=MISSING, positional=True, type=Path)
    reps: int = option("bootstrap replications", default=BOOTSTRAP_REPS, low=100, high=MAX_REPS)
    to: Path | None = option("write a summary copy there instead (report.md, report.html, "
                             "results.json, runs.csv, figures/, suite.yml; no per-episode "
                             "table, no run folders): an empty folder or an earlier summary "
                             "of the same suite", type=Path, metavar="DEST")


#: Command -> (its options, its help line).
COMMANDS: dict[str, tuple[type[Options], str]] = {
    "run": (RunArgs, "run (or resume) a suite"),
    "status": (StatusArgs, "trials and evaluations done / running / failed"),
    "report": (ReportArgs, "recompute the report from the folder's files"),
}
