"""Hyperparameter studies of the off-policy learners: Optuna over the settings that matter
here, each trial a real ``train.py`` run under a fixed compute budget, scored on held-out
take-off success.

    python tune.py --algo sac_jax --out results/tuning/sac_jax     # run or resume
    python tune.py --algo sac_jax --out results/tuning/sac_jax --report

An experiment driver beside :mod:`sweeps` (neither imports the other), over the learners
of :mod:`agents`. The modules: :mod:`~tuning.options` (what a study is, and ``tune.py``'s
command line), :mod:`~tuning.space` (what is searched and how a point becomes a
hyperparameter file), :mod:`~tuning.trial` (one trial: its budget, evaluations and
score), :mod:`~tuning.study` (the study folder, the sampler and pruner, the lock,
resuming), :mod:`~tuning.records` (``trials.csv``, the figure and the report),
:mod:`~tuning.layout` (the folder's file names). The program is ``tune.py``.

A *study folder* holds::

    study.json        what the study is: algorithm, scenario, budget, search space, sampler,
                      pruner, the command, machine and date (written when it starts)
    journal.log       Optuna's journal (JournalFileBackend): every trial's parameters,
                      reports and value; the study resumes from it
    trials.csv        one row a trial: number, state, value, time to 90 %, parameters
                      (rewritten atomically after every trial)
    best.yml          the best trial's hyperparameters in rl-baselines3-zoo format
    trials/trial-<n>/ the trial's run folder (its hyperparameter file, evaluations.csv,
                      best and final models)

A trial trains for ``budget_s`` seconds of the training process's CPU time (the clock is
``time.process_time``: what the learner computes, not what other processes on the machine
take from it; evaluations are not counted) and flies the 20 held-out episodes of
:func:`agents.callbacks.evaluate_success` every ``every_s`` seconds of it. Each evaluation
scores its success rate plus a tie-breaker worth at most two episodes' success,
``PRECISION_WEIGHT * (1 - crash rate) * exp(-steady-state error / PRECISION_SCALE_M)``, so
that among trials that do not succeed yet, those that fly and end closer to the target
rank higher (without it most early trials tie at 0 and the sampler learns nothing from
them). The trial's value is the mean score over its evaluations: the area under the curve
over the budget, so that a configuration that reaches 90 % sooner, or holds it, scores
higher. The running mean is reported at each evaluation, for the pruner. A study stopped
by a signal or a kill leaves the journal complete up to the last finished trial; the next
start marks a trial left running as failed and runs its parameters again first. The TPE
sampler is seeded ``seed`` at the first start and ``seed`` + the number of trials in the
journal at each later one, so that a resumed study draws new points rather than its first
start's random ones again.
"""

from typing import Any

from tuning.layout import BEST, FIGURE, JOURNAL, STUDY, TRIALS, TRIALS_CSV

#: Where each name the package exports lives; imported when first asked for (PEP 562), so
#: that ``tune.py --help`` needs none of the learners' libraries.
_HOMES = {
    "StudySettings": "options", "CSV_COLUMNS": "records", "plot_study": "records",
    "write_trials_csv": "records", "SPACES": "space", "parse_point": "space",
    "sample": "space", "shipped_params": "space", "torch_twin": "space",
    "trial_hyperparams": "space", "best_hyperparams": "study", "best_point_of": "study",
    "load_study": "study", "run_study": "study", "PRECISION_SCALE_M": "trial",
    "PRECISION_WEIGHT": "trial", "PRUNE_AFTER": "trial", "evaluation_score": "trial",
}

__all__ = [*_HOMES, "STUDY", "JOURNAL", "TRIALS_CSV", "BEST", "TRIALS", "FIGURE"]


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        raise AttributeError(f"module 'tuning' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(f"tuning.{_HOMES[name]}"), name)
