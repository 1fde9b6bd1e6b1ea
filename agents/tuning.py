"""Hyperparameter studies of the off-policy learners: Optuna over the settings that matter
here, each trial a real ``train.py`` run under a fixed compute budget, scored on held-out
take-off success.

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
start marks a trial left running as failed and runs its parameters again first.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from agents.config import apply_overrides, load_hyperparams
from hauq_env import ENV_ID
from hauq_env.fileio import atomic_write_json, atomic_write_text

__all__ = ["SPACES", "StudySettings", "sample", "trial_hyperparams", "run_study",
           "write_trials_csv", "best_hyperparams", "STUDY", "JOURNAL", "TRIALS_CSV",
           "BEST", "TRIALS"]

STUDY, JOURNAL, TRIALS_CSV, BEST, TRIALS = ("study.json", "journal.log", "trials.csv",
                                            "best.yml", "trials")
_LOCK = "study.lock"
#: The evaluation score's tie-breaker (see the module docstring): its weight and the
#: steady-state error at which it has fallen to 1/e of it [m].
PRECISION_WEIGHT, PRECISION_SCALE_M = 0.1, 0.1
#: The pruner compares a trial with the others from its evaluation PRUNE_AFTER + 1 on.
PRUNE_AFTER = 3

# The search space, one entry a parameter: name -> ("categorical", choices) or
# ("log", low, high). The update-to-data ratio ("utd": gradient steps per transition) and
# the widths are mapped onto SB3's arguments by :func:`trial_hyperparams`.
_COMMON: dict[str, tuple] = {
    "n_envs": ("categorical", [4, 8, 16]),
    "utd": ("categorical", [0.25, 0.5, 1.0, 2.0]),
    "batch_size": ("categorical", [128, 256, 512]),
    "learning_rate": ("log", 1e-4, 3e-3),
    "gamma": ("categorical", [0.98, 0.99, 0.995]),
    "learning_starts": ("categorical", [1000, 5000, 10000]),
    "target_entropy": ("categorical", [-2.0, -4.0, -8.0]),  # "auto" is -dim(action) = -4
    "use_sde": ("categorical", [False, True]),
}
#: Algorithm -> its search space.
SPACES: dict[str, dict[str, tuple]] = {
    "sac_jax": {**_COMMON, "tau": ("log", 0.002, 0.05),
                "width": ("categorical", [64, 128, 256])},
    "tqc_jax": {**_COMMON, "tau": ("log", 0.002, 0.05),
                "width": ("categorical", [64, 128, 256]),
                "top_quantiles_to_drop_per_net": ("categorical", [0, 2, 5])},
    "crossq_jax": {**_COMMON, "width": ("categorical", [64, 128, 256]),
                   "critic_width": ("categorical", [256, 512, 1024]),
                   "batch_norm_momentum": ("categorical", [0.9, 0.99]),
                   "renorm_warmup_steps": ("categorical", [10_000, 100_000]),
                   "policy_delay": ("categorical", [1, 3])},
}


@dataclass(frozen=True)
class StudySettings:
    """One study.

    Attributes:
        algo: a key of :data:`SPACES`.
        folder: the study folder.
        trials: trials to have finished (complete or pruned) when it stops.
        budget_s: CPU seconds of training per trial.
        every_s: CPU seconds between held-out evaluations.
        episodes: held-out episodes per evaluation.
        scenario: the training scenario.
        seed: the sampler's seed; every trial trains with seed 0.
        startup_trials: random trials before TPE (and before the pruner prunes).
    """

    algo: str
    folder: Path
    trials: int = 30
    budget_s: float = 480.0
    every_s: float = 60.0
    episodes: int = 20
    scenario: str = "randomized"
    seed: int = 0
    startup_trials: int = 8


def sample(trial: Any, algo: str) -> dict[str, Any]:
    """The trial's parameters from :data:`SPACES` (Optuna's ``suggest_*``)."""
    out: dict[str, Any] = {}
    for name, spec in SPACES[algo].items():
        if spec[0] == "categorical":
            out[name] = trial.suggest_categorical(name, spec[1])
        else:
            out[name] = trial.suggest_float(name, spec[1], spec[2], log=True)
    return out


def trial_hyperparams(algo: str, params: dict[str, Any],
                      base: dict[str, Any] | None = None) -> dict[str, Any]:
    """The full hyperparameters of a trial: ``base`` (default the shipped file) with the
    sampled ``params`` put in, as plain YAML data.

    ``utd`` becomes ``train_freq: 1`` and ``gradient_steps = max(1, round(utd * n_envs))``
    (SB3 counts both in vector steps); ``width`` the two hidden layers of the actor (and
    the critics, but for CrossQ's ``critic_width``); gSDE takes the zoo's
    ``log_std_init: -3``.
    """
    base = load_hyperparams(algo, ENV_ID) if base is None else base
    p = dict(params)
    n_envs = int(p.pop("n_envs"))
    utd = float(p.pop("utd"))
    sets = [f"n_envs={n_envs}", "train_freq=1",
            f"gradient_steps={max(1, round(utd * n_envs))}"]
    width = p.pop("width", None)
    critic = p.pop("critic_width", None)
    if critic is not None:
        sets.append(f"policy_kwargs.net_arch={{pi: [{width}, {width}], "
                    f"qf: [{critic}, {critic}]}}")
    elif width is not None:
        sets.append(f"policy_kwargs.net_arch=[{width}, {width}]")
    for key in ("batch_norm_momentum", "renorm_warmup_steps", "top_quantiles_to_drop_per_net"):
        if key in p:
            sets.append(f"policy_kwargs.{key}={p.pop(key)}")
    if p.pop("use_sde", False):
        sets += ["use_sde=true", "policy_kwargs.log_std_init=-3"]
    sets += [f"{k}={v!r}" if isinstance(v, float) else f"{k}={v}" for k, v in p.items()]
    out = apply_overrides(base, sets)
    out["buffer_size"] = max(int(out.get("buffer_size", 0)), 600_000)
    return out


def best_hyperparams(study: Any, algo: str) -> dict[str, Any]:
    """The best complete trial's hyperparameters (:func:`trial_hyperparams`)."""
    return trial_hyperparams(algo, study.best_trial.params)


def _budget_callback(trial: Any, settings: StudySettings,
                     clock: Callable[[], float] = time.process_time) -> Any:
    """An SB3 callback that ends training after ``budget_s`` CPU seconds, flies the
    held-out episodes every ``every_s`` of them, reports the running mean to the trial
    and asks its pruner."""
    from stable_baselines3.common.callbacks import BaseCallback

    from agents.callbacks import evaluate_success, normalization_of
    from agents.policy import LearnedPolicy
    from hauq_env.scenarios import make_scenario

    scenario = make_scenario(settings.scenario)

    class Budget(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.curve: list[dict[str, float]] = []
            self.pruned = False
            self.spent_eval = 0.0

        def _on_training_start(self) -> None:
            self.t0, self.wall0 = clock(), time.time()

        def elapsed(self) -> float:
            return clock() - self.t0 - self.spent_eval

        def _on_step(self) -> bool:
            mark = (len(self.curve) + 1) * settings.every_s
            if self.elapsed() < mark:
                return True
            e0 = clock()
            policy = LearnedPolicy(self.model, normalization_of(self.model))
            result = evaluate_success(policy, scenario, settings.episodes)
            self.spent_eval += clock() - e0
            self.curve.append({"cpu_s": round(mark, 1), "timesteps": self.num_timesteps,
                               "wall_s": round(time.time() - self.wall0, 1),
                               "success": result["success_rate"],
                               "crash_rate": result["crash_rate"],
                               "steady_state_error_m": result["steady_state_error_m"],
                               "score": evaluation_score(result)})
            running = sum(r["score"] for r in self.curve) / len(self.curve)
            trial.report(running, step=len(self.curve))
            if trial.should_prune():
                self.pruned = True
                return False
            return mark + 1e-9 < settings.budget_s

    return Budget()


def evaluation_score(result: dict[str, float]) -> float:
    """One evaluation's score: its success rate plus the precision tie-breaker (module
    docstring); an undefined error (every episode crashed) adds nothing."""
    sse = float(result["steady_state_error_m"])
    bonus = 0.0 if not math.isfinite(sse) else (
        PRECISION_WEIGHT * (1.0 - float(result["crash_rate"]))
        * math.exp(-sse / PRECISION_SCALE_M))
    return float(result["success_rate"]) + bonus


def _objective(settings: StudySettings) -> Callable[[Any], float]:
    import optuna

    from agents.training import TrainArgs, train

    def objective(trial: Any) -> float:
        params = sample(trial, settings.algo)
        hyper = trial_hyperparams(settings.algo, params)
        run = settings.folder / TRIALS / f"trial-{trial.number:04d}"
        run.mkdir(parents=True, exist_ok=True)
        hfile = run.parent / f"trial-{trial.number:04d}.yml"
        atomic_write_text(hfile, yaml.safe_dump({ENV_ID: hyper}, sort_keys=False))
        budget = _budget_callback(trial, settings)
        args = TrainArgs(settings.algo, total_timesteps=10**8, seed=0,
                         scenario=settings.scenario, run_dir=str(run), force=True,
                         hyperparams=str(hfile), progress=False, eval_freq=10**9,
                         eval_episodes=settings.episodes, checkpoint_freq=10**9)
        train(args, argv=["train.py", "--algo", settings.algo, "--hyperparams", str(hfile),
                          "--run-dir", str(run)], callbacks=[budget])
        curve = budget.curve
        trial.set_user_attr("curve", curve)
        reached = next((r for r in curve if r["success"] >= 0.9), None)
        trial.set_user_attr("cpu_s_to_90", None if reached is None else reached["cpu_s"])
        trial.set_user_attr("timesteps_to_90",
                            None if reached is None else reached["timesteps"])
        if budget.pruned:
            raise optuna.TrialPruned()
        return sum(r["score"] for r in curve) / max(1, len(curve))

    return objective


def _open_study(settings: StudySettings) -> Any:
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    storage = JournalStorage(JournalFileBackend(str(settings.folder / JOURNAL)))
    sampler = optuna.samplers.TPESampler(seed=settings.seed,
                                         n_startup_trials=settings.startup_trials,
                                         multivariate=True)
    pruner = optuna.pruners.MedianPruner(n_startup_trials=settings.startup_trials,
                                         n_warmup_steps=PRUNE_AFTER)
    return optuna.create_study(study_name=settings.algo, storage=storage, sampler=sampler,
                               pruner=pruner, direction="maximize", load_if_exists=True)


def _finished(study: Any) -> int:
    import optuna

    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    return sum(t.state in states for t in study.trials)


def run_study(settings: StudySettings, argv: list[str],
              log: Callable[[str], None] = print) -> Any:
    """Run (or resume) a study until ``settings.trials`` trials have finished.

    Raises:
        ValueError: the folder holds a study of other settings, or another process runs it.
    """
    import optuna

    from agents.training import TrainingInterrupted

    folder = settings.folder
    folder.mkdir(parents=True, exist_ok=True)
    described = _describe(settings, argv)
    if (folder / STUDY).is_file():
        old = json.loads((folder / STUDY).read_text())
        for key in ("algo", "budget_s", "every_s", "episodes", "scenario", "space",
                    "objective", "precision_weight", "precision_scale_m", "pruner"):
            if old.get(key) != described[key]:
                raise ValueError(f"{folder} holds a study with {key}={old.get(key)!r}, not "
                                 f"{described[key]!r}; give another folder")
    else:
        atomic_write_json(folder / STUDY, described)
    _take_lock(folder)
    try:
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        study = _open_study(settings)
        if not study.trials:  # the shipped file's own settings first, as a reference
            study.enqueue_trial(_shipped_params(settings.algo), skip_if_exists=True)
        for t in study.trials:  # left running by a process that was killed
            if t.state == optuna.trial.TrialState.RUNNING:
                study.tell(t.number, state=optuna.trial.TrialState.FAIL)
                study.enqueue_trial(t.params, skip_if_exists=False)
                log(f"trial {t.number} was left running: failed, its parameters queued again")
        while _finished(study) < settings.trials:
            t0 = time.time()
            try:
                study.optimize(_objective(settings), n_trials=1, catch=())
            except TrainingInterrupted:  # a signal: the trial runs again next time
                last = study.trials[-1]
                study.enqueue_trial(last.params, skip_if_exists=False)
                write_trials_csv(study, folder / TRIALS_CSV)
                log(f"trial {last.number} interrupted: its parameters are queued for the "
                    "next start")
                raise
            last = study.trials[-1]
            write_trials_csv(study, folder / TRIALS_CSV)
            value = "pruned" if last.value is None else f"{last.value:.3f}"
            log(f"trial {last.number}: {last.state.name.lower()} {value} "
                f"({time.time() - t0:.0f} s; {_finished(study)}/{settings.trials})")
            if any(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials):
                atomic_write_text(folder / BEST, yaml.safe_dump(
                    {ENV_ID: best_hyperparams(study, settings.algo)}, sort_keys=False))
        return study
    finally:
        (folder / _LOCK).unlink(missing_ok=True)


def _shipped_params(algo: str) -> dict[str, Any]:
    """The shipped file's settings in the search space's terms (those inside the space;
    the sampler draws the others)."""
    h = load_hyperparams(algo, ENV_ID)
    from agents.zoo_syntax import parse_kwargs

    pk = h.get("policy_kwargs") or {}
    pk = parse_kwargs(pk, "policy_kwargs") if isinstance(pk, str) else pk
    arch = pk.get("net_arch", [256, 256])
    pi = arch["pi"] if isinstance(arch, dict) else arch
    n_envs = int(h["n_envs"])
    out = {"n_envs": n_envs, "utd": h.get("gradient_steps", 1) / h.get("train_freq", 1) / n_envs,
           "batch_size": h["batch_size"], "learning_rate": float(h["learning_rate"]),
           "gamma": h["gamma"], "learning_starts": h["learning_starts"],
           "target_entropy": -4.0, "use_sde": bool(h.get("use_sde", False)),
           "tau": float(h.get("tau", 0.005)), "width": pi[0]}
    if isinstance(arch, dict):
        out["critic_width"] = arch["qf"][0]
    for key in ("batch_norm_momentum", "renorm_warmup_steps", "top_quantiles_to_drop_per_net"):
        if key in pk:
            out[key] = pk[key]
    if "policy_delay" in h:
        out["policy_delay"] = h["policy_delay"]
    space = SPACES[algo]
    return {k: v for k, v in out.items() if k in space
            and (v in space[k][1] if space[k][0] == "categorical"
                 else space[k][1] <= v <= space[k][2])}


def _take_lock(folder: Path) -> None:
    lock = folder / _LOCK
    if lock.exists():
        pid = int(lock.read_text().strip() or "0")
        try:
            os.kill(pid, 0)
        except (ProcessLookupError, PermissionError, ValueError):
            pass  # a stale lock: its process is gone
        else:
            if pid != os.getpid():
                raise ValueError(f"{folder} is being run by process {pid}")
    atomic_write_text(lock, f"{os.getpid()}\n")


def _describe(settings: StudySettings, argv: list[str]) -> dict[str, Any]:
    from hauq_env.provenance import manifest

    return {"algo": settings.algo, "budget_s": settings.budget_s,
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
            "manifest": manifest(argv, algo=settings.algo, scenario=settings.scenario)}


#: trials.csv's columns before the parameters.
CSV_COLUMNS = ("number", "state", "value", "success_auc", "cpu_s_to_90", "timesteps_to_90",
               "final_success", "evaluations", "started", "duration_s")


def write_trials_csv(study: Any, path: Path) -> None:
    """Every trial of ``study``: :data:`CSV_COLUMNS`, then one column a parameter."""
    names = sorted({k for t in study.trials for k in t.params})
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow([*CSV_COLUMNS, *names])
    for t in study.trials:
        curve = t.user_attrs.get("curve") or []
        duration = (t.datetime_complete - t.datetime_start).total_seconds() if (
            t.datetime_complete and t.datetime_start) else ""
        auc = sum(r["success"] for r in curve) / len(curve) if curve else ""
        w.writerow([t.number, t.state.name, "" if t.value is None else f"{t.value:.4f}",
                    f"{auc:.4f}" if curve else "", _blank(t.user_attrs.get("cpu_s_to_90")),
                    _blank(t.user_attrs.get("timesteps_to_90")),
                    curve[-1]["success"] if curve else "", len(curve),
                    t.datetime_start.isoformat(timespec="seconds") if t.datetime_start else "",
                    f"{duration:.0f}" if duration != "" else "",
                    *[_blank(t.params.get(k)) for k in names]])
    atomic_write_text(path, buf.getvalue())


def _blank(value: Any) -> Any:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return value


def build_parser() -> Any:
    import argparse

    p = argparse.ArgumentParser(prog="python -m agents.tuning",
                                description="Run or resume a hyperparameter study of an "
                                            "off-policy learner (see docs/training.md).")
    p.add_argument("--algo", required=True, choices=sorted(SPACES))
    p.add_argument("--out", required=True, help="the study folder (resumed if it exists)")
    p.add_argument("--trials", type=int, default=30,
                   help="finished trials to reach (default 30)")
    p.add_argument("--budget-s", type=float, default=480.0,
                   help="CPU seconds of training per trial (default 480)")
    p.add_argument("--every-s", type=float, default=60.0,
                   help="CPU seconds between held-out evaluations (default 60)")
    p.add_argument("--episodes", type=int, default=20,
                   help="held-out episodes per evaluation (default 20)")
    p.add_argument("--scenario", default="randomized")
    p.add_argument("--seed", type=int, default=0, help="the sampler's seed (default 0)")
    return p


def main(argv: list[str] | None = None) -> int:
    import sys

    from hauq_env.extras import MissingExtraError, require
    from hauq_env.scenarios import SCENARIOS

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        require("jax", "python -m agents.tuning")
        import optuna  # noqa: F401
    except (MissingExtraError, ImportError) as exc:
        parser.error(str(exc).splitlines()[0])
    from agents.training import TrainingInterrupted

    for name, value, ok, allowed in [
            ("--trials", args.trials, args.trials >= 1, ">= 1"),
            ("--budget-s", args.budget_s, math.isfinite(args.budget_s) and args.budget_s > 0,
             "a finite number > 0"),
            ("--every-s", args.every_s, math.isfinite(args.every_s)
             and 0 < args.every_s <= args.budget_s, "in (0, --budget-s]"),
            ("--episodes", args.episodes, args.episodes >= 1, ">= 1"),
            ("--scenario", args.scenario, args.scenario in SCENARIOS,
             ", ".join(sorted(SCENARIOS))),
            ("--seed", args.seed, args.seed >= 0, ">= 0")]:
        if not ok:
            parser.error(f"{name} {value!r}: must be {allowed}")
    settings = StudySettings(args.algo, Path(args.out), args.trials, args.budget_s,
                             args.every_s, args.episodes, args.scenario, args.seed)
    try:
        run_study(settings, ["python", "-m", "agents.tuning",
                             *(sys.argv[1:] if argv is None else argv)])
    except TrainingInterrupted as exc:
        print(f"python -m agents.tuning: {exc}", file=sys.stderr)
        return 128 + int(exc.signum)
    except ValueError as exc:
        parser.error(str(exc).splitlines()[0])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
