"""Hyperparameter studies of the off-policy learners: Optuna over the settings that matter
here, each trial a real ``train.py`` run under a fixed compute budget, scored on held-out
take-off success.

    python -m agents.tuning --algo sac_jax --out results/tuning/sac_jax     # run or resume
    python -m agents.tuning --algo sac_jax --out results/tuning/sac_jax --report

The modules: :mod:`~agents.tuning.space` (what is searched and how a point becomes a
hyperparameter file), :mod:`~agents.tuning.trial` (one trial: its budget, evaluations and
score), :mod:`~agents.tuning.study` (the study folder, the sampler and pruner, resuming),
:mod:`~agents.tuning.records` (``trials.csv`` and the figure), :mod:`~agents.tuning.layout`
(the folder's file names), :mod:`~agents.tuning.cli`.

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

from agents.tuning.layout import BEST, FIGURE, JOURNAL, STUDY, TRIALS, TRIALS_CSV
from agents.tuning.records import CSV_COLUMNS, plot_study, write_trials_csv
from agents.tuning.space import (
    SPACES,
    parse_point,
    sample,
    shipped_params,
    torch_twin,
    trial_hyperparams,
)
from agents.tuning.study import (
    StudySettings,
    best_hyperparams,
    best_point_of,
    load_study,
    run_study,
)
from agents.tuning.trial import PRECISION_SCALE_M, PRECISION_WEIGHT, PRUNE_AFTER, evaluation_score

__all__ = ["SPACES", "parse_point", "sample", "shipped_params", "trial_hyperparams", "torch_twin",
           "StudySettings",
           "run_study", "load_study", "best_hyperparams", "best_point_of", "write_trials_csv",
           "plot_study",
           "CSV_COLUMNS", "evaluation_score", "PRECISION_WEIGHT", "PRECISION_SCALE_M",
           "PRUNE_AFTER", "STUDY", "JOURNAL", "TRIALS_CSV", "BEST", "TRIALS", "FIGURE"]
