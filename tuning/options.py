"""The options of a study, each defined once (:mod:`hauq_env.options`): :class:`StudySettings`
(what the study is) and :class:`TuneArgs` (``tune.py``'s command line: the study and what to
run next)."""

from __future__ import annotations

from dataclasses import MISSING, dataclass
from pathlib import Path
from typing import ClassVar

from hauq_env.options import Options, folder_argument, option
from hauq_env.scenarios import SCENARIOS
from tuning.space import SPACES

__all__ = ["StudySettings", "TuneArgs"]


@dataclass
class StudySettings(Options):
    """One study.

    Raises:
        hauq_env.options.OptionError: a number outside its range, or ``every_s`` longer
            than ``budget_s``.
    """

    prog: ClassVar[str] = "tune.py"

    algo: str = option("the learner to tune", default=MISSING, required=True,
                       choices=sorted(SPACES))
    out: Path = option("the study folder (resumed if it is a study's)", default=MISSING,
                       required=True, type=folder_argument)
    trials: int = option("finished trials (complete or pruned) to reach (default 30)",
                         default=30, low=1)
    budget_s: float = option("CPU seconds of training per trial (default 480)",
                             default=480.0, low=0.0, low_open=True)
    every_s: float = option("CPU seconds between held-out evaluations, at most --budget-s "
                            "(default 60)", default=60.0, low=0.0, low_open=True)
    episodes: int = option("held-out episodes per evaluation (default 20)", default=20, low=1)
    scenario: str = option("the training scenario (default randomized)",
                           default="randomized", choices=sorted(SCENARIOS))
    seed: int = option("the sampler's seed (default 0); every trial trains seed 0",
                       default=0, low=0)
    startup_trials: int = option("random trials before TPE, and before the pruner prunes "
                                 "(default 8)", default=8, low=0)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.every_s > self.budget_s:
            raise self.fail("every_s", "must be at most {budget_s} "
                            f"({self.budget_s:g})", value=self.every_s, assign=True)

    @property
    def folder(self) -> Path:
        """The study folder."""
        return Path(self.out)


@dataclass
class TuneArgs(StudySettings):
    """``tune.py``: a study, and what to run next or to report."""

    enqueue_best_of: Path | None = option(
        "run next the best trial of the study in FOLDER (another algorithm's: its parameters "
        "that this space has; the others are sampled)", type=Path, metavar="FOLDER")
    enqueue: list[str] = option(
        "run next this point of the space (values in YAML; with --enqueue-best-of they "
        "replace that trial's; the others are sampled), e.g. critic_width=256 policy_delay=1",
        default=[], nargs="+", metavar="NAME=VALUE")
    report: bool = option("train nothing: write the study's trials.csv and figure from its "
                          "journal and print its best trials", default=False)
    workers: int = option("trials run at once, each a Ray task of one CPU (default 1: in "
                          "this process, without Ray)", default=1, low=1)
    address: str | None = option("Ray cluster to join ('auto' or host:port) instead of a "
                                 "local instance; the study folder must be on a file system "
                                 "its nodes share")

    def settings(self) -> StudySettings:
        """The study these arguments name."""
        from dataclasses import fields

        return StudySettings(**{f.name: getattr(self, f.name) for f in fields(StudySettings)})
