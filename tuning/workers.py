"""A study's trials on Ray: several at once on a local instance, or on a cluster.

Optuna decides and records, Ray only places the work: each task opens the study from its
journal (Optuna's file journal takes a lock for every write, so several processes share it
as Optuna's own parallel optimisation does), asks it for one trial (a waiting one first:
the shipped file's settings, a queued point, a trial a kill left), trains and scores it
under its CPU-time budget, and tells the result into the journal. Each task's sampler is
seeded apart (the study's seed plus the trials the journal held when the task was
submitted, plus its place among them), so two tasks never draw the same random points.
The driver keeps ``workers`` tasks going until the study has its trials, and writes
``trials.csv`` and ``best.yml`` after each. On a cluster the study folder must be on a
file system every node shares, as a sweep's output folder must.

A task whose worker dies leaves its trial running in the journal; the next start marks it
failed and queues its parameters again, as after a kill of a study in one process.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from tuning.options import StudySettings

__all__ = ["run_trial_task", "run_on_ray"]


def run_trial_task(settings: StudySettings, offset: int) -> int:
    """In a worker: run one trial of the study (its sampler seeded ``settings.seed +
    offset``); returns the trial's number."""
    import numba
    import optuna

    from agents.algorithms import backend_of
    from tuning.study import open_study
    from tuning.trial import objective

    numba.set_num_threads(1)
    backend_of(settings.algo).set_threads(1)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = open_study(settings, offset)
    ran: list[int] = []
    study.optimize(objective(settings), n_trials=1, catch=(),
                   callbacks=[lambda _, trial: ran.append(trial.number)])
    return ran[0]


def run_on_ray(study: Any, settings: StudySettings, workers: int, address: str | None,
               record: Callable[[int, float], None]) -> None:
    """Run trials, ``workers`` at a time on Ray, until ``settings.trials`` have finished;
    ``record(number, started)`` after each (Ray is started here and stopped at the end).

    Raises:
        RuntimeError: a trial raised (the study is left as Optuna recorded it).
    """
    import ray

    from cluster.instance import one_line, remote, start_ray, stop_ray
    from hauq_env.envs.warm import warm_kernels
    from tuning.study import finished

    warm_kernels({settings.scenario})  # once here, not in every worker
    start_ray(address, None if address is not None else workers)
    try:
        task = remote(run_trial_task, retries=0)
        pending: dict[Any, float] = {}
        submitted = 0
        while True:
            base = len(study.trials)
            while len(pending) < workers and finished(study) + len(pending) < settings.trials:
                pending[task.remote(settings, base + submitted)] = time.time()
                submitted += 1
            if not pending:
                return
            (ready,), _ = ray.wait(list(pending), num_returns=1)
            started = pending.pop(ready)
            try:
                number = ray.get(ready)
            except ray.exceptions.RayError as exc:
                raise RuntimeError(f"a trial failed: {one_line(exc)}") from None
            record(number, started)
    finally:
        stop_ray()
