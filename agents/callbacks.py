"""Training callbacks: take-off success rate on held-out seeds (keeps ``best_model.zip``)."""

from __future__ import annotations

import csv
import math
import pickle
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

from agents.policy import LearnedPolicy
from hauq_env import ENV_ID
from hauq_env.evaluation import metrics, run_episodes

__all__ = ["SuccessEvalCallback", "EVAL_SEED_OFFSET", "evaluate_success", "score"]

#: Evaluation seeds start here: far from the training seeds (run seed + env index).
EVAL_SEED_OFFSET = 1_000_000


def evaluate_success(policy: LearnedPolicy, scenario: str, seeds: list[int],
                     env_kwargs: dict | None = None) -> dict[str, float]:
    """Success rate and the main metrics of ``policy`` on seeded episodes (base runs)."""
    kw = env_kwargs or {}
    trajs = run_episodes(policy, lambda i: gym.make(ENV_ID, scenario=scenario, **kw), seeds)
    ms = [metrics.episode_metrics(t) for t in trajs]

    def mean(key: str) -> float:
        v = np.array([m[key] for m in ms], dtype=float)
        return float(np.nanmean(v)) if np.isfinite(v).any() else math.nan

    return {"success_rate": mean("success"), "crash_rate": mean("crashed"),
            "settle_time_s": mean("settle_time_s"),
            "steady_state_error_m": mean("steady_state_error_m"),
            "rms_position_error_m": mean("rms_position_error_m")}


class SuccessEvalCallback(BaseCallback):
    """Every ``eval_freq`` timesteps, fly the current policy on held-out seeds.

    Logs ``eval/success_rate`` (and the other figures of :func:`evaluate_success`) to
    TensorBoard, appends a row to ``<run_dir>/evaluations.csv`` (timesteps, wall time
    since the start, figures) and saves ``best_model.zip`` with
    ``best_vecnormalize.pkl`` whenever the success rate improves (ties: lower steady
    state error). The normalisation statistics are frozen copies of the training ones.

    Args:
        run_dir: the run folder.
        scenario: env scenario of the evaluation.
        eval_freq: timesteps between evaluations.
        n_episodes: episodes per evaluation (seeds ``EVAL_SEED_OFFSET + i``).
        start_time: wall-clock start of the run (``time.time()``), for the curve.
    """

    def __init__(self, run_dir: Path, scenario: str, eval_freq: int, n_episodes: int,
                 start_time: float | None = None, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.run_dir = Path(run_dir)
        self.scenario = scenario
        self.eval_freq = int(eval_freq)
        self.seeds = [EVAL_SEED_OFFSET + i for i in range(n_episodes)]
        self.start_time = start_time if start_time is not None else time.time()
        self.best = (-1.0, math.inf)
        self._last = 0
        self.history: list[dict[str, float]] = []

    def _init_callback(self) -> None:
        path = self.run_dir / "evaluations.csv"
        if path.exists():  # resumed run: keep the curve and the best so far
            with path.open() as fh:
                rows = list(csv.DictReader(fh))
            self.history = [{k: float(v) for k, v in r.items()} for r in rows]
            self.best = max([self.best, *(score(r) for r in self.history)])
            if self.history:  # the curve's wall time goes on from where the run stopped
                self.start_time -= self.history[-1]["wall_time_s"]
        self._last = self.model.num_timesteps

    def _on_step(self) -> bool:
        if self.num_timesteps - self._last >= self.eval_freq:
            self._last = self.num_timesteps
            self.evaluate()
        return True

    def evaluate(self) -> dict[str, float]:
        venv = self.model.get_env()
        # Statistics only: VecNormalize pickles without its venv.
        normalizer = pickle.loads(pickle.dumps(venv)) if isinstance(venv, VecNormalize) else None
        result = evaluate_success(LearnedPolicy(self.model, normalizer), self.scenario,
                                  self.seeds)
        row = {"timesteps": float(self.num_timesteps),
               "wall_time_s": time.time() - self.start_time, **result}
        self.history.append(row)
        for k, v in result.items():
            self.logger.record(f"eval/{k}", v)
        new_file = not (self.run_dir / "evaluations.csv").exists()
        with (self.run_dir / "evaluations.csv").open("a", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(row))
            if new_file:
                w.writeheader()
            w.writerow(row)
        current = score(result)
        if current > self.best:
            self.best = current
            self.model.save(self.run_dir / "best_model.zip")
            if isinstance(venv, VecNormalize):
                venv.save(str(self.run_dir / "best_vecnormalize.pkl"))
        return row


def score(r: dict[str, float]) -> tuple[float, float]:
    """Higher is better: success rate, then a lower steady-state error (the best model)."""
    sse = float(r["steady_state_error_m"])
    return (float(r["success_rate"]), -sse if math.isfinite(sse) else -math.inf)
