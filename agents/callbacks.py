"""Training callbacks: take-off success rate on held-out seeds (keeps the best model as a
bundle in the run folder's ``best/`` slot) and checkpoint bundles a resume continues
from exactly, periodically and when a signal asks training to stop."""

from __future__ import annotations

import csv
import io
import math
import time
from pathlib import Path
from typing import Any

from stable_baselines3.common.callbacks import BaseCallback, ProgressBarCallback
from stable_baselines3.common.vec_env import VecNormalize

from agents.algorithms import backend_of
from agents.bundle import Normalization, bundle_name, prune_slot, save_bundle
from agents.policy import LearnedPolicy
from agents.resume_state import capture
from agents.run_folder import BEST, EVALUATIONS
from hauq_env.evaluation.results import finite_mean, fly_episodes
from hauq_env.evaluation.seeds import EVAL_SEED_OFFSET
from hauq_env.fileio import atomic_write_text
from hauq_env.scenarios import DistributionConfig, make_scenarios

__all__ = ["SuccessEvalCallback", "BundleCheckpointCallback", "RunProgressBar",
           "evaluate_success", "score", "normalization_of"]


def evaluate_success(policy: LearnedPolicy,
                     scenario: DistributionConfig | tuple[DistributionConfig, ...],
                     episodes: int) -> dict[str, float]:
    """Success rate and the main metrics of ``policy`` on the held-out episodes
    ``EVAL_SEED_OFFSET + i`` (base runs only), all flown at once on one native vector
    env. For a mixture (a tuple of configs) episode ``i`` flies scenario ``i mod m``, as
    env ``i`` of the training envs does, and the figures are over all of them."""
    configs = scenario if isinstance(scenario, tuple) else (scenario,)
    rows: list[dict[str, Any]] = []
    m = len(configs)
    for j, config in enumerate(configs):
        share = len(range(j, max(episodes, m), m))  # episodes j, j + m, ... (one at least)
        rows += fly_episodes(policy, config, share, EVAL_SEED_OFFSET, None,
                             batch_size=max(1, share), quiet=False).rows

    def mean(key: str) -> float:
        return finite_mean([r[key] for r in rows])

    return {"success_rate": mean("success"), "crash_rate": mean("crashed"),
            "settle_time_s": mean("settle_time_s"),
            "steady_state_error_m": mean("steady_state_error_m"),
            "rms_position_error_m": mean("rms_position_error_m")}


class SuccessEvalCallback(BaseCallback):
    """Every ``eval_freq`` timesteps, fly the current policy on held-out seeds.

    Logs ``eval/success_rate`` (and the other figures of :func:`evaluate_success`) to
    TensorBoard, adds a row to ``<run_dir>/evaluations.csv`` (timesteps, wall time since
    the start, figures; the file is rewritten atomically) and, whenever the success rate
    improves (ties: lower steady-state error), saves the model with its statistics as a
    bundle in ``<run_dir>/best/`` (the older best is removed once the new one is in
    place). The statistics are frozen copies of the training ones.

    Args:
        run_dir: the run folder.
        scenario: env scenario of the evaluation (and of training).
        algo: the algorithm's name (recorded in the bundle).
        eval_freq: timesteps between evaluations.
        n_episodes: episodes per evaluation (seeds ``EVAL_SEED_OFFSET + i``).
        start_time: wall-clock start of the run (``time.time()``), for the curve.
        stop_at_success: end training (``_on_step`` returns False) at the first
            evaluation whose success rate is at least this (None: never).
        env_kwargs: scenario overrides of the training envs (the evaluation flies the
            same scenario; every scenario of a mixture, in equal shares).
        eval_at: evaluate at the first step at or after each of these timesteps instead of
            every ``eval_freq`` (a tuning trial's evaluations, replayed).
    """

    def __init__(self, run_dir: Path, scenario: str, algo: str, eval_freq: int,
                 n_episodes: int, start_time: float | None = None,
                 bundle_info: dict[str, Any] | None = None, verbose: int = 0,
                 stop_at_success: float | None = None,
                 env_kwargs: dict[str, Any] | None = None,
                 eval_at: list[int] | None = None) -> None:
        super().__init__(verbose)
        self.eval_at = sorted(eval_at or [])
        configs = make_scenarios(scenario, **dict(env_kwargs or {}))
        self.config = configs[0] if len(configs) == 1 else configs
        self.run_dir = Path(run_dir)
        self.scenario = scenario
        self.algo = algo
        self.bundle_info = dict(bundle_info or {})
        self.eval_freq = int(eval_freq)
        self.n_episodes = int(n_episodes)
        self.start_time = start_time if start_time is not None else time.time()
        self.best = (-1.0, math.inf)
        self._last = 0
        self.history: list[dict[str, float]] = []
        self.stop_at_success = stop_at_success
        self.reached = False  # stop_at_success was reached
        self._loaded = False

    def _init_callback(self) -> None:
        if not self._loaded:
            self.load_history(self.model.num_timesteps)

    def load_history(self, timesteps: int) -> None:
        """Take up the curve of a resumed run at ``timesteps``: the rows up to it, the best
        so far, the wall-clock offset and the schedule (the next evaluation is due
        ``eval_freq`` after the last one made)."""
        self._loaded = True
        path = self.run_dir / EVALUATIONS
        if path.exists():
            with path.open() as fh:
                rows = list(csv.DictReader(fh))
            self.history = [{k: float(v) for k, v in r.items()} for r in rows
                            if float(r["timesteps"]) <= timesteps]
            self.best = max([self.best, *(score(r) for r in self.history)])
            if self.history:  # the curve's wall time goes on from where the run stopped
                self.start_time -= self.history[-1]["wall_time_s"]
        self._last = int(self.history[-1]["timesteps"]) if self.history else 0

    def catch_up(self, model: Any) -> None:
        """Before a run resumed from a checkpoint without a resume state (an older
        version's, taken before its evaluation) trains on: the evaluation due at that
        checkpoint if the run was killed between the two, on the model as loaded (its
        statistics before the env's first reset moves them). An exact resume needs none:
        the evaluation at a timestep is written before the checkpoint of that timestep."""
        self.load_history(model.num_timesteps)
        if model.num_timesteps > 0 and self.due(model.num_timesteps):
            self._last = model.num_timesteps
            self.evaluate(model)

    def due(self, timesteps: int) -> bool:
        """Whether an evaluation is due at ``timesteps`` (the last one was at
        ``self._last``)."""
        if self.eval_at:
            return any(self._last < t <= timesteps for t in self.eval_at)
        return timesteps - self._last >= self.eval_freq

    def _on_step(self) -> bool:
        if self.due(self.num_timesteps):
            self._last = self.num_timesteps
            row = self.evaluate()
            if self.stop_at_success is not None and row["success_rate"] >= self.stop_at_success:
                self.reached = True
                return False
        return True

    def evaluate(self, model: Any = None) -> dict[str, float]:
        """Fly the held-out episodes with ``model`` (default: the one training), add the
        row, keep the best; log to TensorBoard while training."""
        training = model is None
        model = self.model if training else model
        normalization = normalization_of(model)
        result = evaluate_success(LearnedPolicy(model, normalization), self.config,
                                  self.n_episodes)
        row = {"timesteps": float(model.num_timesteps),
               "wall_time_s": time.time() - self.start_time, **result}
        self.history.append(row)
        if training:
            for k, v in result.items():
                self.logger.record(f"eval/{k}", v)
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=list(row))
        w.writeheader()
        w.writerows(self.history)
        atomic_write_text(self.run_dir / EVALUATIONS, buf.getvalue())
        current = score(result)
        if current > self.best:
            self.best = current
            slot = self.run_dir / BEST
            folder = slot / bundle_name(model.num_timesteps)
            if not folder.exists():
                save_bundle(folder, model, normalization, algo=self.algo,
                            scenario=self.scenario,
                            extra={**self.bundle_info, "evaluation": row})
            prune_slot(slot, keep=folder)
        return row


class BundleCheckpointCallback(BaseCallback):
    """A checkpoint bundle in ``<run_dir>/checkpoints/step-<timesteps>`` (model,
    statistics, the state a resume needs and, with ``replay_buffer``, the replay buffer),
    written as a whole, at the start of the first rollout at or after every ``save_freq``
    timesteps, and at the first rollout start after ``stop["stop"]`` is set (a signal),
    which it records as ``stop["checkpoint"]``.

    The start of a rollout is the one moment at which the learner holds no half-collected
    data (the rollout buffer is empty, the last update made), so a run resumed from the
    checkpoint continues exactly as the uninterrupted run did (:mod:`agents.resume_state`).
    """

    def __init__(self, folder: Path, save_freq: int, algo: str, scenario: str,
                 replay_buffer: bool = False, bundle_info: dict[str, Any] | None = None,
                 stop: dict[str, Any] | None = None, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.folder = Path(folder)
        self.save_freq = int(save_freq)
        self.algo, self.scenario, self.replay_buffer = algo, scenario, replay_buffer
        self.bundle_info = dict(bundle_info or {})
        self.stop = stop if stop is not None else {}
        self._next = self.save_freq

    def _init_callback(self) -> None:
        self._next = (self.model.num_timesteps // self.save_freq + 1) * self.save_freq

    def _on_rollout_start(self) -> None:
        steps = self.model.num_timesteps
        if steps >= self._next:
            self.save()
            self._next = (steps // self.save_freq + 1) * self.save_freq
        if self.stop.get("stop") and "checkpoint" not in self.stop:
            self.stop["checkpoint"] = self.save()

    def _on_step(self) -> bool:
        return "checkpoint" not in self.stop

    def save(self) -> Path:
        """Write a checkpoint of the current model now (a no-op if one of this timestep
        exists); returns its folder. Exact for a resume at the start of a rollout."""
        folder = self.folder / bundle_name(self.model.num_timesteps)
        if not folder.exists():
            save_bundle(folder, self.model, normalization_of(self.model), algo=self.algo,
                        scenario=self.scenario, replay_buffer=self.replay_buffer,
                        resume_state=capture(self.model, backend_of(self.algo)),
                        extra=self.bundle_info)
        return folder


class RunProgressBar(ProgressBarCallback):
    """stable-baselines3's progress bar over the run's timesteps: a resumed run's bar starts
    where the run stopped (8,192 / 3,000,000), not at zero of the timesteps left."""

    def _on_training_start(self) -> None:
        from stable_baselines3.common.callbacks import tqdm

        self.pbar = tqdm(total=self.locals["total_timesteps"],
                         initial=self.model.num_timesteps)


def normalization_of(model: Any) -> Normalization | None:
    """Frozen statistics of a model's ``VecNormalize`` env, or ``None`` without one."""
    venv = model.get_env()
    return Normalization.from_vecnormalize(venv) if isinstance(venv, VecNormalize) else None


def score(r: dict[str, float]) -> tuple[float, float]:
    """Higher is better: success rate, then a lower steady-state error (the best model)."""
    sse = float(r["steady_state_error_m"])
    return (float(r["success_rate"]), -sse if math.isfinite(sse) else -math.inf)
