"""Training runs: env construction, run folders, resume, clean interruption (``train.py``).

A run folder (its layout: :mod:`agents.run_folder`) holds the run's settings, its
held-out evaluations and its checkpoint, best and final model bundles.

Every file is written atomically and every bundle (:mod:`agents.bundle`) as a whole, so a
kill at any moment leaves the last complete checkpoint, best and final model usable.
A resumed run (``TrainArgs.resume``) continues from the newest complete checkpoint and
says which; it continues exactly as the uninterrupted run would have (checkpoints are
taken at the start of a rollout with the generators' and envs' state,
:mod:`agents.resume_state`). SIGINT or SIGTERM saves a checkpoint at the next rollout
start and ends the run (:class:`TrainingInterrupted`); a second signal ends it at once.
"""

from __future__ import annotations

import shlex
import shutil
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any

import yaml
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from agents.algorithms import algorithm_class, backend_of, load_model
from agents.bundle import (
    MODEL,
    REPLAY_BUFFER,
    RESUME_STATE,
    STATS,
    Normalization,
    bundle_name,
    newest_bundle,
    prune_slot,
    read_manifest,
    save_bundle,
)
from agents.callbacks import (
    BundleCheckpointCallback,
    RunProgressBar,
    SuccessEvalCallback,
    normalization_of,
)
from agents.config import (
    apply_overrides,
    check_hyperparams,
    load_hyperparams,
    split_hyperparams,
)
from agents.options import DEFAULTS, RESUME_FIXED, OptionError, TrainArgs
from agents.resume_state import restore
from agents.run_folder import (
    ARGS,
    CHECKPOINTS,
    COMMAND,
    CONFIG,
    FINAL,
    MANIFEST,
    TENSORBOARD,
    WALL_TIME,
)
from agents.vec_env import SB3VecEnvAdapter
from hauq_env import ENV_ID
from hauq_env.fileio import atomic_write_json, atomic_write_text, unwritable_reason
from hauq_env.provenance import manifest
from hauq_env.scenarios import make_scenarios, overrides_from_data

__all__ = ["TrainArgs", "TrainingInterrupted", "make_vec_env", "new_run_dir", "train",
           "latest_checkpoint", "is_run_folder"]


class TrainingInterrupted(RuntimeError):
    """Training ended on a signal after saving a checkpoint.

    Attributes:
        run_dir: the run folder. checkpoint: the checkpoint bundle saved.
        signum: the signal (``signal.SIGINT`` or ``signal.SIGTERM``).
    """

    def __init__(self, run_dir: Path, checkpoint: Path, signum: int) -> None:
        self.run_dir, self.checkpoint, self.signum = run_dir, checkpoint, signum
        name = signal.Signals(signum).name
        super().__init__(f"{name}: stopped at {checkpoint.name}; checkpoint saved in "
                         f"{checkpoint.parent} (resume={run_dir} continues it)")


def make_vec_env(n_envs: int, scenario: str, seed: int | None,
                 normalize: dict[str, Any] | None,
                 scenario_set: dict[str, Any] | None = None, history: int = 1) -> VecEnv:
    """The native batched env as an SB3 ``VecEnv``, with ``VecMonitor`` and, if asked,
    ``VecNormalize`` (``scenario_set``: field overrides as plain data; ``history``:
    observation frames, the hyperparameters' ``frame_stack``)."""
    venv: VecEnv = VecMonitor(SB3VecEnvAdapter(n_envs, scenario=scenario, history=history,
                                         **overrides_from_data(scenario_set or {})))
    venv.seed(seed)
    if normalize:
        venv = VecNormalize(venv, **normalize)
    return venv


def new_run_dir(args: TrainArgs, root: Path = Path("runs")) -> Path:
    """``runs/<algo>/<env>__<algo>__<seed>__<time>`` (or ``args.run_dir``)."""
    if args.run_dir:
        return Path(args.run_dir)
    seed = DEFAULTS["seed"] if args.seed is None else args.seed
    return root / args.algo / f"{ENV_ID}__{args.algo}__{seed}__{int(time.time())}"


def latest_checkpoint(run_dir: Path) -> tuple[Path, list[Path]]:
    """The newest complete checkpoint bundle of a run, and the newer incomplete ones
    passed over.

    Raises:
        ValueError: the run has no complete checkpoint.
    """
    try:
        return newest_bundle(Path(run_dir) / CHECKPOINTS)
    except ValueError as exc:
        raise OptionError("resume", str(exc), value=run_dir) from None


def is_run_folder(path: Path) -> bool:
    """Whether ``path`` holds a train.py run (its ``config.yml`` and ``args.yml``)."""
    return (path / CONFIG).is_file() and (path / ARGS).is_file()


def _write_yaml(path: Path, data: dict[str, Any]) -> None:
    atomic_write_text(path, yaml.safe_dump(data, sort_keys=False))


def train(args: TrainArgs, argv: list[str] | None = None,
          log: Callable[[str], None] | None = None,
          callbacks: list[BaseCallback] | None = None) -> Path:
    """Run (or resume) one training; returns the run folder.

    Args:
        args: the settings.
        argv: the command line, for ``command.txt`` and the manifest.
        log: receives one-line progress messages (e.g. which checkpoint a resume uses).
        callbacks: more SB3 callbacks, run after the run's own (a tuning trial's budget
            and reports, :mod:`tuning`); one that ends training early ends it as
            ``stop_at_success`` does.

    Raises:
        ValueError: bad arguments, an existing run folder without ``force``, an
            incompatible or empty resume folder, a resume setting that contradicts the
            run's own.
        TrainingInterrupted: SIGINT/SIGTERM; a checkpoint was saved first.
    """
    log = log or (lambda _: None)
    algo_cls = algorithm_class(args.algo)
    run_dir, params, saved = _run_folder_and_params(args)
    args = _resolved(args, saved)
    try:
        make_scenarios(args.scenario, **overrides_from_data(args.scenario_set))
    except (TypeError, ValueError) as exc:
        raise OptionError("scenario_set", str(exc)) from None
    backend = backend_of(args.algo)
    problem = backend.check_device(args.device)
    if problem:
        raise OptionError("device", problem, value=repr(args.device))
    backend.set_threads(args.threads)
    check_hyperparams(args.algo, params)
    zoo, kwargs = split_hyperparams(params, backend)
    n_envs, total = int(zoo["n_envs"]), int(zoo["n_timesteps"])
    history = int(zoo["frame_stack"])
    if args.total_timesteps is not None:
        total = args.total_timesteps
    if n_envs < 1 or total < 1:
        raise ValueError(f"n_envs={n_envs} and n_timesteps={total} must be >= 1")
    resume = saved is not None
    if resume:
        checkpoint, skipped = latest_checkpoint(run_dir)
        for p in skipped:
            log(f"passing over the incomplete checkpoint {p}")
        log(f"resuming from {checkpoint}")
        model, exact = _resumed_model(args, checkpoint, n_envs, history, log)
        remaining = total - model.num_timesteps
        finished = (run_dir / FINAL / bundle_name(model.num_timesteps)).exists()
        if remaining < 0 or (remaining == 0 and finished):
            raise OptionError("resume", f"already at {model.num_timesteps} of {total} "
                              "timesteps; raise {total_timesteps}", value=run_dir)
        if remaining == 0:  # stopped after its checkpoint at the budget, before the final
            log(f"the budget is reached; writing the final model of {checkpoint.name}")
    else:
        if run_dir.exists() and args.force:
            shutil.rmtree(run_dir)  # force starts from an empty folder
        run_dir.mkdir(parents=True, exist_ok=True)
        norm = dict(zoo["normalize"])
        if norm and "gamma" in kwargs:  # as the zoo does: returns discounted like the agent
            norm["gamma"] = kwargs["gamma"]
        venv = make_vec_env(n_envs, args.scenario, args.seed, norm or None, args.scenario_set,
                            history)
        model = algo_cls(zoo["policy"], venv, seed=args.seed, device=args.device,
                         tensorboard_log=str(run_dir / TENSORBOARD), verbose=0, **kwargs)
        remaining = total
        _write_run_files(args, run_dir, params, argv)
    start = time.time()
    # plain YAML types: what safe loading rebuilds from; the history its loader builds
    info = {"hyperparams": params, "history": history}
    flag: dict[str, Any] = {}
    checkpoints = BundleCheckpointCallback(
        run_dir / CHECKPOINTS, args.checkpoint_freq, args.algo, args.scenario,
        replay_buffer=hasattr(model, "replay_buffer"), bundle_info=info, stop=flag)
    evaluation = SuccessEvalCallback(run_dir, args.scenario, args.algo, args.eval_freq,
                                     args.eval_episodes, start, bundle_info=info,
                                     stop_at_success=args.stop_at_success,
                                     env_kwargs=overrides_from_data(args.scenario_set),
                                     eval_at=args.eval_at)
    if resume and not exact:
        evaluation.catch_up(model)  # an exact resume redoes every evaluation after it
    with _stop_on_signals(flag):
        bar = [RunProgressBar()] if args.progress else []
        model.learn(remaining, callback=CallbackList([checkpoints, evaluation, *bar,
                                                      *(callbacks or [])]),
                    reset_num_timesteps=not resume, tb_log_name=args.algo)
    if "checkpoint" in flag:
        raise TrainingInterrupted(run_dir, flag["checkpoint"], flag["signum"])
    if not evaluation.reached:  # the budget reached after an update: a rollout's start
        checkpoints.on_rollout_start()
    final = run_dir / FINAL / bundle_name(model.num_timesteps)
    if not final.exists():
        save_bundle(final, model, normalization_of(model), algo=args.algo,
                    scenario=args.scenario, extra=info)
    prune_slot(run_dir / FINAL, keep=final)
    if not evaluation.history or evaluation.history[-1]["timesteps"] != model.num_timesteps:
        evaluation.evaluate()  # the final model's figures; the best model if it is the best
    atomic_write_text(run_dir / WALL_TIME, f"{time.time() - start:.1f}\n")
    return run_dir


class _stop_on_signals:
    """While active (main thread only): the first SIGINT/SIGTERM sets ``flag["stop"]``
    and restores the default handlers, so a second signal ends the process at once."""

    def __init__(self, flag: dict[str, Any]) -> None:
        self.flag = flag
        self.previous: dict[int, Any] = {}

    def _handler(self, signum: int, frame: Any) -> None:
        self.flag["stop"], self.flag["signum"] = True, signum
        for sig, old in self.previous.items():
            signal.signal(sig, old)

    def __enter__(self) -> _stop_on_signals:
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self.previous[sig] = signal.signal(sig, self._handler)
        return self

    def __exit__(self, *exc: object) -> None:
        for sig, old in self.previous.items():
            signal.signal(sig, old)


def _run_folder_and_params(args: TrainArgs
                           ) -> tuple[Path, dict[str, Any], dict[str, Any] | None]:
    """The run folder, the resolved hyperparameters and, for a resume, the run's saved
    settings (checked against the arguments)."""
    if not args.resume:
        params = apply_overrides(load_hyperparams(args.algo, ENV_ID, args.hyperparams),
                                 args.set)
        if args.n_envs is not None:
            params["n_envs"] = args.n_envs
        if args.total_timesteps is not None:
            params["n_timesteps"] = args.total_timesteps
        if args.run_dir is not None and not str(args.run_dir).strip():
            raise OptionError("run_dir", "is empty; give a folder", value=repr(args.run_dir))
        run_dir = new_run_dir(args)
        if run_dir.exists() and not run_dir.is_dir():
            raise OptionError("run_dir", "is a file, not a folder", value=run_dir)
        reason = unwritable_reason(run_dir)
        if reason:
            raise OptionError("run_dir", f"is not writable: {reason}", value=run_dir)
        if run_dir.exists() and any(run_dir.iterdir()):
            if not args.force:
                raise OptionError("run_dir", "exists; pass {force} to start it anew (its "
                                  "contents are deleted)", value=run_dir)
            if not is_run_folder(run_dir):
                raise OptionError("run_dir", "is not a run folder (no config.yml and "
                                  "args.yml); {force} deletes only run folders", value=run_dir)
        return run_dir, params, None
    resume = Path(args.resume)
    try:
        saved_cfg = yaml.safe_load((resume / CONFIG).read_text())
        saved_args = yaml.safe_load((resume / ARGS).read_text())
    except FileNotFoundError as exc:
        raise OptionError("resume", f"not a run folder (no {Path(exc.filename).name})",
                          value=resume) from None
    except (OSError, yaml.YAMLError) as exc:
        raise OptionError("resume", f"its configuration cannot be read: {exc}",
                          value=resume) from None
    if not isinstance(saved_cfg, dict) or not isinstance(saved_args, dict):
        raise OptionError("resume", "config.yml or args.yml is not a mapping", value=resume)
    if saved_cfg.get("algo") != args.algo:
        raise OptionError("resume", f"is a {saved_cfg.get('algo')} run, not {args.algo}",
                          value=resume)
    for name in RESUME_FIXED:
        given = getattr(args, name)
        if given not in (None, []) and given != saved_args.get(name):
            raise OptionError("resume", f"the run has {name}={saved_args.get(name)!r}; "
                              f"{{{name}}} {given!r} contradicts it (omit it)", value=resume)
    if args.set:
        raise OptionError("resume", "keeps the run's hyperparameters; {set} cannot "
                         "change them")
    return resume, saved_cfg["hyperparams"], saved_args


def _resolved(args: TrainArgs, saved: dict[str, Any] | None) -> TrainArgs:
    """``args`` with every unset setting filled: from the run folder on a resume, else
    from :data:`DEFAULTS`."""
    values = asdict(args)
    for f in fields(TrainArgs):
        if values[f.name] is None or (values[f.name] == [] and f.name in RESUME_FIXED):
            if saved is not None and f.name in RESUME_FIXED:
                values[f.name] = saved.get(f.name)
            elif f.name in DEFAULTS:
                values[f.name] = DEFAULTS[f.name]
        if values[f.name] is None and f.name in DEFAULTS:  # a run from before the setting
            values[f.name] = DEFAULTS[f.name]
    return TrainArgs(**values)


def _resumed_model(args: TrainArgs, checkpoint: Path, n_envs: int,
                   history: int, log: Callable[[str], None]) -> tuple[Any, bool]:
    """The model of a checkpoint bundle, with its statistics, replay buffer and, where
    the checkpoint holds it, the state that makes the continuation exact; and whether it
    does."""
    info = read_manifest(checkpoint)
    steps = int(info["timesteps"])
    venv = make_vec_env(n_envs, args.scenario, args.seed + steps, None, args.scenario_set,
                        history)
    if info.get("normalize"):
        venv = Normalization.load(checkpoint / STATS).to_vecnormalize(venv)
    run_dir = checkpoint.parent.parent
    model = load_model(args.algo, checkpoint / MODEL, env=venv, device=args.device,
                       tensorboard_log=str(run_dir / TENSORBOARD), force_reset=False)
    if REPLAY_BUFFER in info["files"]:
        model.load_replay_buffer(checkpoint / REPLAY_BUFFER)
    elif hasattr(model, "replay_buffer"):
        raise OptionError("resume", f"{checkpoint} holds no {REPLAY_BUFFER} for this "
                          f"{args.algo} run")
    if RESUME_STATE in info["files"]:
        try:
            restore(model, (checkpoint / RESUME_STATE).read_bytes(), backend_of(args.algo))
        except (ValueError, TypeError) as exc:
            raise OptionError("resume", f"{checkpoint / RESUME_STATE}: {exc}") from None
        return model, True
    model._last_obs = None  # a checkpoint of an older version: the env must be reset
    log(f"{checkpoint} holds no {RESUME_STATE}: the run goes on from new episodes and "
        "other random draws than the uninterrupted run's")
    return model, False


def _write_run_files(args: TrainArgs, run_dir: Path, params: dict[str, Any],
                     argv: list[str] | None) -> None:
    """``config.yml``, ``args.yml``, ``command.txt`` and ``manifest.json`` of a new run."""
    _write_yaml(run_dir / CONFIG, {"algo": args.algo, "env_id": ENV_ID,
                                         "scenario": args.scenario, "hyperparams": params})
    _write_yaml(run_dir / ARGS, asdict(args))
    cmd = list(argv if argv is not None else sys.argv)
    atomic_write_text(run_dir / COMMAND, "python " + shlex.join(cmd) + "\n")
    atomic_write_json(run_dir / MANIFEST, manifest(cmd, backend_of(args.algo).versions(),
                                                   algo=args.algo, scenario=args.scenario,
                                                   seed=args.seed))
