"""One trial of a study: a ``train()`` run under a CPU-time budget, its held-out
evaluations and its score (see :mod:`tuning`)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import yaml

from hauq_env import ENV_ID
from hauq_env.fileio import atomic_write_text
from tuning.layout import REPLAY_SUFFIX, TRIALS
from tuning.space import sample, trial_hyperparams

if TYPE_CHECKING:
    from tuning.options import StudySettings

__all__ = ["PRECISION_WEIGHT", "PRECISION_SCALE_M", "PRUNE_AFTER", "evaluation_score",
           "budget_callback", "objective"]

#: The evaluation score's tie-breaker (see :mod:`tuning`): its weight and the
#: steady-state error at which it has fallen to 1/e of it [m].
PRECISION_WEIGHT, PRECISION_SCALE_M = 0.1, 0.1
#: The pruner compares a trial with the others from its evaluation PRUNE_AFTER + 1 on.
PRUNE_AFTER = 3
#: Every trial trains this seed.
TRIAL_SEED = 0


def evaluation_score(result: dict[str, float]) -> float:
    """One evaluation's score: its success rate plus the precision tie-breaker (module
    docstring); an undefined error (every episode crashed) adds nothing."""
    sse = float(result["steady_state_error_m"])
    bonus = 0.0 if not math.isfinite(sse) else (
        PRECISION_WEIGHT * (1.0 - float(result["crash_rate"]))
        * math.exp(-sse / PRECISION_SCALE_M))
    return float(result["success_rate"]) + bonus


def budget_callback(trial: Any, settings: StudySettings,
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


def replay_command(args: Any, curve: list[dict[str, Any]], timesteps: int) -> str:
    """The ``train.py`` command that trains a trial again, deterministically, and flies
    its held-out evaluations at the timesteps the CPU-time budget put them at (``eval_at``),
    up to where it stopped: the same validation curve, into a new run folder."""
    import shlex
    from dataclasses import replace

    from agents.options import command_line

    again = replace(args, total_timesteps=int(timesteps), run_dir=None, force=False,
                    eval_at=[int(r["timesteps"]) for r in curve])
    return "python " + shlex.join(command_line(again))


def objective(settings: StudySettings) -> Callable[[Any], float]:
    """Optuna's objective for the study ``settings`` describe: one trial (module
    docstring); raises ``optuna.TrialPruned`` when the pruner stops it."""
    import optuna

    from agents.options import TrainArgs, command_line
    from agents.training import train

    def run_trial(trial: Any) -> float:
        params = sample(trial, settings.algo)
        hyper = trial_hyperparams(settings.algo, params)
        run = settings.folder / TRIALS / f"trial-{trial.number:04d}"
        run.parent.mkdir(parents=True, exist_ok=True)
        hfile = run.parent / f"trial-{trial.number:04d}.yml"
        atomic_write_text(hfile, yaml.safe_dump({ENV_ID: hyper}, sort_keys=False))
        budget = budget_callback(trial, settings)
        args = TrainArgs(settings.algo, total_timesteps=10**8, seed=TRIAL_SEED,
                         scenario=settings.scenario, run_dir=str(run), force=True,
                         hyperparams=str(hfile), progress=False, eval_freq=10**9,
                         eval_episodes=settings.episodes, checkpoint_freq=10**9)
        train(args, argv=command_line(args), callbacks=[budget])
        curve = budget.curve
        trial.set_user_attr("curve", curve)
        replay = replay_command(args, curve, budget.model.num_timesteps)
        trial.set_user_attr("command", replay)
        atomic_write_text(run.parent / f"trial-{trial.number:04d}{REPLAY_SUFFIX}", replay + "\n")
        reached = next((r for r in curve if r["success"] >= 0.9), None)
        trial.set_user_attr("cpu_s_to_90", None if reached is None else reached["cpu_s"])
        trial.set_user_attr("timesteps_to_90",
                            None if reached is None else reached["timesteps"])
        if budget.pruned:
            raise optuna.TrialPruned()
        return sum(r["score"] for r in curve) / max(1, len(curve))

    return run_trial
