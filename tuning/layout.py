"""The file names of a study folder, in one place (see :mod:`tuning`)."""

from __future__ import annotations

__all__ = ["STUDY", "JOURNAL", "TRIALS_CSV", "BEST", "TRIALS", "FIGURE", "LOCK",
           "REPLAY_SUFFIX"]

STUDY = "study.json"  # what the study is, written when it starts
JOURNAL = "journal.log"  # Optuna's journal: every trial's parameters, reports and value
TRIALS_CSV = "trials.csv"  # one row a trial
BEST = "best.yml"  # the best trial's hyperparameters, zoo format
TRIALS = "trials"  # the trials' run folders and hyperparameter files
REPLAY_SUFFIX = ".command.txt"  # trials/trial-<n>.command.txt: the train.py command again
FIGURE = "value_vs_trial.png"  # tuning.records.plot_study
LOCK = "study.lock"  # held by the process running the study (hauq_env.fileio.FolderLock)
