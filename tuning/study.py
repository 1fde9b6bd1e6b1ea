"""A study folder: the Optuna study in its journal file, the sampler and pruner, the
lock that keeps one process on it, resuming after a kill (see :mod:`tuning`)."""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from hauq_env import ENV_ID
from hauq_env.fileio import FolderLock, LockedError, atomic_write_json, atomic_write_text
from hauq_env.options import OptionError
from hauq_env.provenance import StaleResultError, check_fresh_record, config_hash
from tuning.layout import BEST, JOURNAL, LOCK, STUDY, TRIALS_CSV
from tuning.options import StudySettings
from tuning.records import write_trials_csv
from tuning.space import SPACES, shipped_params, trial_hyperparams
from tuning.trial import PRECISION_SCALE_M, PRECISION_WEIGHT, PRUNE_AFTER, objective

__all__ = ["StudySettings", "run_study", "load_study", "best_hyperparams", "best_point_of"]



def best_hyperparams(study: Any, algo: str) -> dict[str, Any]:
    """The best complete trial's hyperparameters (:func:`trial_hyperparams`)."""
    return trial_hyperparams(algo, study.best_trial.params)


def open_study(settings: StudySettings, offset: int | None = None) -> Any:
    """The Optuna study of ``settings`` in its folder's journal (created or resumed), with
    the sampler and pruner of the module docstring, the sampler seeded ``settings.seed +
    offset`` (default: the number of trials the journal holds)."""
    import optuna

    storage = _journal(settings.folder / JOURNAL)
    pruner = optuna.pruners.MedianPruner(n_startup_trials=settings.startup_trials,
                                         n_warmup_steps=PRUNE_AFTER)
    study = optuna.create_study(study_name=settings.algo, storage=storage,
                                sampler=_sampler(settings, 0), pruner=pruner,
                                direction="maximize", load_if_exists=True)
    offset = len(study.trials) if offset is None else offset
    if offset:  # a resume: seeded as at the first start, the sampler would draw that start's
        # random points again, one per trial (the startup phase's); offset by the journal's
        study.sampler = _sampler(settings, offset)
    return study


def _sampler(settings: StudySettings, offset: int) -> Any:
    """TPE with the study's settings, seeded ``settings.seed + offset``."""
    import optuna

    return optuna.samplers.TPESampler(seed=settings.seed + offset,
                                      n_startup_trials=settings.startup_trials,
                                      multivariate=True)


def load_study(folder: Path | str, algo: str) -> Any:
    """The study of a folder, read from its journal (no lock: for reading).

    Raises:
        ValueError: the folder holds no journal.
    """
    import optuna

    path = Path(folder) / JOURNAL
    if not path.is_file():
        raise ValueError(f"{folder} holds no study ({JOURNAL} is missing)")
    check_journal(path)
    try:
        return optuna.load_study(study_name=algo, storage=_journal(path))
    except KeyError:
        raise ValueError(f"{path} holds no study of {algo}") from None


def check_journal(path: Path) -> int:
    """Check that ``path`` is an Optuna journal: every line a JSON record with an
    ``op_code``, but maybe the last, which a kill can cut short (it has no line end: that
    record was never written whole).

    Returns:
        The bytes of a torn last record (0: none).

    Raises:
        ValueError: a line that is not a journal record, naming it.
    """
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    for number, line in enumerate(data[:end].splitlines(), start=1):
        try:
            record = json.loads(line)
        except ValueError:
            record = None
        if not isinstance(record, dict) or not isinstance(record.get("op_code"), int):
            raise ValueError(f"{path} is not an Optuna journal (line {number} is not a "
                             "record of one); restore it or give another folder")
    return len(data) - end


def repair_journal(path: Path) -> int:
    """Drop a torn last record of the journal ``path`` (a write a kill cut short), so that
    the next record starts a line of its own; returns the bytes dropped. Run only by the
    process that holds the study's lock.

    Raises:
        ValueError: as :func:`check_journal`.
    """
    torn = check_journal(path) if path.is_file() else 0
    if torn:
        with path.open("r+b") as fh:
            fh.truncate(path.stat().st_size - torn)
            fh.flush()
            os.fsync(fh.fileno())
    return torn


def _journal(path: Path) -> Any:
    """Optuna's storage on the journal file ``path``."""
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    return JournalStorage(JournalFileBackend(str(path)))


def finished(study: Any) -> int:
    """How many of the study's trials have finished (complete or pruned)."""
    import optuna

    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    return sum(t.state in states for t in study.trials)


def best_point_of(folder: Path | str, algo: str) -> tuple[dict[str, Any], str]:
    """The best complete trial of the study in ``folder`` (of any algorithm) as a point of
    ``algo``'s space: its parameters that the space has, with values the space allows (the
    sampler draws the others), and where it came from, for the record.

    Raises:
        ValueError: the folder holds no study, or none of its trials is complete.
    """
    folder = Path(folder)
    if not (folder / STUDY).is_file():
        raise OptionError("enqueue_best_of", f"holds no study ({STUDY} is missing)",
                          value=folder)
    other = read_study(folder)["algo"]
    study = load_study(folder, other)
    try:
        best = study.best_trial
    except ValueError:
        raise OptionError("enqueue_best_of", "no trial is complete", value=folder) from None
    space = SPACES[algo]
    point = {k: v for k, v in best.params.items() if k in space and (
        v in space[k][1] if space[k][0] == "categorical" else space[k][1] <= v <= space[k][2])}
    return point, f"{other} trial {best.number} ({best.value:.3f}, {folder})"


def queued_point(algo: str, best_of: Path | str | None, given: dict[str, Any] | None
                 ) -> tuple[tuple[dict[str, Any], str] | None, str | None]:
    """What a start is asked to run next: ((the point, its ``enqueued_from`` record), the
    progress line's name for it), or ``(None, None)``. The point is the best trial of the
    study in ``best_of`` in ``algo``'s terms (:func:`best_point_of`) with ``given``'s values
    over it, or ``given`` alone.

    Raises:
        ValueError: ``best_of`` holds no study or no complete trial.
    """
    seeded = None if best_of is None else best_point_of(best_of, algo)
    label = None if seeded is None else f"the best of {seeded[1]}"
    if given:
        items = " ".join(f"{k}={v}" for k, v in given.items())
        seeded = ({**seeded[0], **given}, f"{seeded[1]} with {items}") if seeded else \
            (dict(given), f"the command line: {items}")
        label = f"{label} with {items}" if label else f"the point {items}"
    return seeded, label


def run_study(settings: StudySettings, argv: list[str],
              log: Callable[[str], None] = print,
              enqueue_best_of: Path | str | None = None,
              enqueue: dict[str, Any] | None = None, workers: int = 1,
              address: str | None = None) -> Any:
    """Run (or resume) a study until ``settings.trials`` trials have finished.

    Args:
        settings: the study.
        argv: the command, for the record.
        log: where progress lines go.
        enqueue_best_of: a study folder whose best trial runs next (:func:`best_point_of`;
            the trial's ``enqueued_from`` attribute says where it came from).
        enqueue: a (partial) point of the space that runs next (:func:`parse_point`; with
            ``enqueue_best_of``, its values replace that trial's); the sampler draws the
            parameters it lacks.
        workers: trials run at once, each a Ray task of one CPU (:mod:`tuning.workers`);
            1 without an ``address``: in this process, without Ray.
        address: a Ray cluster to join (``auto`` or ``host:port``); the folder must be on
            a file system its nodes share.

    Raises:
        ValueError: the folder holds a study of other settings, another process runs it,
            or ``enqueue_best_of`` has no complete trial.
    """
    import optuna

    from agents.training import TrainingInterrupted

    seeded, label = queued_point(settings.algo, enqueue_best_of, enqueue)
    folder = settings.folder
    refusal = folder_refusal(folder)
    if refusal:
        raise OptionError("out", refusal, value=folder)
    folder.mkdir(parents=True, exist_ok=True)
    described = describe(settings, argv)
    if (folder / STUDY).is_file():
        old = read_study(folder)
        differ = next((k for k in DEFINING if old.get(k) != described[k]), None)
        try:  # the sweep's rule: a record made by other settings is stale
            check_fresh_record(folder, config_hash({k: old.get(k) for k in DEFINING}),
                               described["hash"], "give another folder")
        except StaleResultError as exc:
            raise ValueError(f"{folder} holds a study with {differ}={old.get(differ)!r}, "
                             f"not {described[differ]!r}: {exc}") from None
    else:
        old = None
        atomic_write_json(folder / STUDY, described)
    try:
        lock = FolderLock(folder, name=LOCK).acquire()
    except LockedError as exc:
        raise ValueError(f"{folder}: {exc}") from None
    try:
        if old is not None and old.get("trials") != settings.trials:  # a resume moves it
            old["trials"] = settings.trials
            old.setdefault("retargeted", []).append(
                {"trials": settings.trials, "command": described["manifest"]["command"],
                 "created_utc": described["manifest"]["created_utc"]})
            atomic_write_json(folder / STUDY, old)
        torn = repair_journal(folder / JOURNAL)
        if torn:
            log(f"{JOURNAL} ended in a record a kill cut short ({torn} bytes): dropped")
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        study = open_study(settings)
        if not study.trials:  # the shipped file's own settings first, as a reference
            study.enqueue_trial(shipped_params(settings.algo), skip_if_exists=True)
        for t in study.trials:  # left running by a process that was killed
            if t.state == optuna.trial.TrialState.RUNNING:
                study.tell(t.number, state=optuna.trial.TrialState.FAIL)
                if requeue(study, t.params):
                    log(f"trial {t.number} was left running: failed, its parameters queued "
                        "again")
                else:
                    log(f"trial {t.number} was left running: failed, its parameters are "
                        "already queued")
        if seeded is not None:
            if any(t.user_attrs.get("enqueued_from") == seeded[1] for t in study.trials):
                log(f"{label} was queued before: not again")
            else:
                study.enqueue_trial(seeded[0], user_attrs={"enqueued_from": seeded[1]})
                log(f"queued next: {label}")

        def record(number: int, started: float) -> None:
            write_trials_csv(study, folder / TRIALS_CSV)
            last = study.trials[number]
            value = "pruned" if last.value is None else f"{last.value:.3f}"
            log(f"trial {last.number}: {last.state.name.lower()} {value} "
                f"({time.time() - started:.0f} s; {finished(study)}/{settings.trials})")
            if any(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials):
                atomic_write_text(folder / BEST, yaml.safe_dump(
                    {ENV_ID: best_hyperparams(study, settings.algo)}, sort_keys=False))

        if workers > 1 or address is not None:
            from tuning.workers import run_on_ray

            run_on_ray(study, settings, workers, address, record)
            return study
        while finished(study) < settings.trials:
            t0 = time.time()
            before = {t.number for t in study.trials
                      if t.state != optuna.trial.TrialState.WAITING}
            try:
                study.optimize(objective(settings), n_trials=1, catch=())
            except TrainingInterrupted:  # a signal: the trial runs again next time
                last = _ran(study, before)
                requeue(study, last.params)
                write_trials_csv(study, folder / TRIALS_CSV)
                log(f"trial {last.number} interrupted: its parameters are queued for the "
                    "next start")
                raise
            record(_ran(study, before).number, t0)
        return study
    finally:
        lock.release()


def folder_refusal(folder: Path) -> str | None:
    """Why a study cannot be run in ``folder`` (``None``: it can): a file, a folder with
    files of its own and no study (nothing of a user's is overwritten), or a place that
    cannot be written."""
    from hauq_env.fileio import unwritable_reason

    if folder.exists() and not folder.is_dir():
        return "is a file, not a folder"
    if folder.is_dir() and not (folder / STUDY).is_file() and not (folder / JOURNAL).is_file() \
            and any(p.name != LOCK for p in folder.iterdir()):
        return (f"is a folder with files of its own and no {STUDY}: not a study's; give a "
                "new or empty folder")
    reason = unwritable_reason(folder)
    return None if reason is None else f"is not writable: {reason}"


def read_study(folder: Path) -> dict[str, Any]:
    """A study folder's ``study.json``.

    Raises:
        ValueError: it cannot be read, or is not a study's record (one line).
    """
    try:
        data = json.loads((folder / STUDY).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"{folder / STUDY} cannot be read ({str(exc).splitlines()[0][:120]}); "
                         "restore it or give another folder") from None
    if not isinstance(data, dict) or not isinstance(data.get("algo"), str):
        raise ValueError(f"{folder / STUDY} is not a study's record (a mapping with its "
                         "algo); restore it or give another folder")
    return data


def requeue(study: Any, params: dict[str, Any]) -> bool:
    """Queue ``params`` to run again, unless a trial waiting to run has them already (a
    process stopped twice before it ran its queue must not run one point twice).

    Returns:
        Whether they were queued.
    """
    import optuna

    waiting = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.WAITING,))
    if any(t.system_attrs.get("fixed_params") == params for t in waiting):
        return False
    study.enqueue_trial(params, skip_if_exists=False)
    return True


def _ran(study: Any, before: set[int]) -> Any:
    """The trial ``optimize`` just ran: the one neither waiting nor among ``before`` (a
    queued trial may follow it in ``study.trials``)."""
    import optuna

    (trial,) = [t for t in study.trials if t.number not in before
                and t.state != optuna.trial.TrialState.WAITING]
    return trial


#: What makes a study what it is: a resume must have the same (the hash of these is
#: ``study.json``'s ``hash``).
DEFINING = ("algo", "budget_s", "every_s", "episodes", "scenario", "space", "objective",
            "precision_weight", "precision_scale_m", "sampler", "pruner")


def describe(settings: StudySettings, argv: list[str]) -> dict[str, Any]:
    """``study.json``: what the study is (a resume must match it) and its provenance."""
    from agents.algorithms import backend_of
    from hauq_env.provenance import manifest

    out = {"algo": settings.algo, "budget_s": settings.budget_s,
           "every_s": settings.every_s, "episodes": settings.episodes,
           "scenario": settings.scenario, "trials": settings.trials,
           "space": {k: list(v) for k, v in SPACES[settings.algo].items()},
           "sampler": {"name": "TPESampler", "seed": settings.seed, "multivariate": True,
                       "n_startup_trials": settings.startup_trials},
           "pruner": {"name": "MedianPruner", "n_startup_trials": settings.startup_trials,
                      "n_warmup_steps": PRUNE_AFTER},
           "objective": "mean over the evaluations every every_s CPU seconds of a budget_s "
                        "training of: held-out success + precision_weight * (1 - crash "
                        "rate) * exp(-steady-state error / precision_scale_m)",
           "precision_weight": PRECISION_WEIGHT, "precision_scale_m": PRECISION_SCALE_M,
           "manifest": manifest(argv, backend_of(settings.algo).versions(), algo=settings.algo,
                                scenario=settings.scenario)}
    return {**out, "hash": config_hash({k: out[k] for k in DEFINING})}
