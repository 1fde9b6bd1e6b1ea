"""Training runs: env construction, run folders, resume (used by ``train.py``).

A run folder ``runs/<algo>/<env>__<algo>__<seed>__<time>/`` holds ``model.zip``,
``vecnormalize.pkl`` (if normalising), ``config.yml`` (resolved hyperparameters),
``args.yml``, ``command.txt``, ``tb/`` (TensorBoard), ``checkpoints/`` (periodic
model, normalisation statistics and, for SAC, the replay buffer),
``evaluations.csv`` and ``best_model.zip`` / ``best_vecnormalize.pkl`` (best
take-off success rate on held-out seeds).
"""

from __future__ import annotations

import re
import shlex
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import torch
import yaml
from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from agents.algorithms import algorithm_class
from agents.callbacks import SuccessEvalCallback
from agents.config import apply_overrides, load_hyperparams, split_hyperparams
from agents.vec_env import HAUQVecEnv
from hauq_env import ENV_ID

__all__ = ["TrainArgs", "make_vec_env", "new_run_dir", "train", "latest_checkpoint"]


@dataclass
class TrainArgs:
    """Arguments of one training run (``train.py``'s options)."""

    algo: str
    total_timesteps: int | None = None  # None: the hyperparameter file's n_timesteps
    n_envs: int | None = None  # None: the file's n_envs
    seed: int = 0
    scenario: str = "randomized"
    run_dir: str | None = None
    resume: str | None = None
    device: str = "cpu"
    hyperparams: str | None = None
    set: list[str] = field(default_factory=list)
    progress: bool = True
    force: bool = False
    threads: int = 1
    eval_freq: int = 100_000
    eval_episodes: int = 20
    checkpoint_freq: int = 200_000


def make_vec_env(n_envs: int, scenario: str, seed: int | None,
                 normalize: dict[str, Any] | None) -> VecEnv:
    """The native batched env as an SB3 ``VecEnv``, with ``VecMonitor`` and, if asked,
    ``VecNormalize``."""
    venv: VecEnv = VecMonitor(HAUQVecEnv(n_envs, scenario=scenario))
    venv.seed(seed)
    if normalize:
        venv = VecNormalize(venv, **normalize)
    return venv


def new_run_dir(args: TrainArgs, root: Path = Path("runs")) -> Path:
    """``runs/<algo>/<env>__<algo>__<seed>__<time>`` (or ``--run-dir``)."""
    if args.run_dir:
        return Path(args.run_dir)
    return root / args.algo / f"{ENV_ID}__{args.algo}__{args.seed}__{int(time.time())}"


def latest_checkpoint(run_dir: Path) -> tuple[Path, int]:
    """The newest ``checkpoints/rl_model_<steps>_steps.zip`` and its step count.

    Raises:
        ValueError: the folder has no checkpoint.
    """
    found = []
    for p in (run_dir / "checkpoints").glob("rl_model_*_steps.zip"):
        m = re.fullmatch(r"rl_model_(\d+)_steps\.zip", p.name)
        if m:
            found.append((int(m.group(1)), p))
    if not found:
        raise ValueError(f"--resume {run_dir}: no checkpoint in {run_dir / 'checkpoints'}")
    steps, path = max(found)
    return path, steps


def _write_yaml(path: Path, data: dict[str, Any]) -> None:
    path.write_text(yaml.safe_dump(data, sort_keys=False))


def train(args: TrainArgs, argv: list[str] | None = None) -> Path:
    """Run (or resume) one training; returns the run folder.

    Raises:
        ValueError: bad arguments, an existing run folder without ``force``, an
            incompatible or empty resume folder.
    """
    algo_cls = algorithm_class(args.algo)
    torch.set_num_threads(args.threads)
    run_dir, params, resume = _run_folder_and_params(args)
    zoo, kwargs = split_hyperparams(params)
    n_envs, total = int(zoo["n_envs"]), int(zoo["n_timesteps"])
    if args.total_timesteps is not None:
        total = args.total_timesteps
    if n_envs < 1 or total < 1:
        raise ValueError(f"n_envs={n_envs} and n_timesteps={total} must be >= 1")
    run_dir.mkdir(parents=True, exist_ok=True)
    start = time.time()
    callbacks = [
        CheckpointCallback(max(1, args.checkpoint_freq // n_envs), str(run_dir / "checkpoints"),
                           name_prefix="rl_model", save_replay_buffer=args.algo == "sac",
                           save_vecnormalize=bool(zoo["normalize"])),
        SuccessEvalCallback(run_dir, args.scenario, args.eval_freq, args.eval_episodes, start),
    ]
    if resume:
        model = _resumed_model(algo_cls, args, run_dir, n_envs, bool(zoo["normalize"]))
        remaining = total - model.num_timesteps
        if remaining <= 0:
            raise ValueError(f"--resume {run_dir}: already at {model.num_timesteps} of "
                             f"{total} timesteps; raise --total-timesteps")
    else:
        venv = make_vec_env(n_envs, args.scenario, args.seed, zoo["normalize"] or None)
        model = algo_cls(zoo["policy"], venv, seed=args.seed, device=args.device,
                         tensorboard_log=str(run_dir / "tb"), verbose=0, **kwargs)
        remaining = total
        _write_run_files(args, run_dir, params, argv)
    model.learn(remaining, callback=CallbackList(callbacks), progress_bar=args.progress,
                reset_num_timesteps=not resume, tb_log_name=args.algo)
    model.save(run_dir / "model.zip")
    if isinstance(model.get_env(), VecNormalize):
        model.get_env().save(str(run_dir / "vecnormalize.pkl"))
    callbacks[1].evaluate()  # the final model's figures, and best_model if it is the best
    (run_dir / "wall_time_s.txt").write_text(f"{time.time() - start:.1f}\n")
    return run_dir


def _run_folder_and_params(args: TrainArgs) -> tuple[Path, dict[str, Any], bool]:
    """The run folder, the resolved hyperparameters and whether this is a resume (whose
    folder's own configuration is checked against the arguments and used)."""
    if not args.resume:
        params = apply_overrides(load_hyperparams(args.algo, ENV_ID, args.hyperparams),
                                 args.set)
        if args.n_envs is not None:
            params["n_envs"] = args.n_envs
        if args.total_timesteps is not None:
            params["n_timesteps"] = args.total_timesteps
        run_dir = new_run_dir(args)
        if run_dir.exists() and any(run_dir.iterdir()) and not args.force:
            raise ValueError(f"run folder {run_dir} exists; pass --force to overwrite it")
        return run_dir, params, False
    resume = Path(args.resume)
    cfg_file = resume / "config.yml"
    if not cfg_file.exists():
        raise ValueError(f"--resume {resume}: not a run folder (no config.yml)")
    saved = yaml.safe_load(cfg_file.read_text())
    if saved.get("algo") != args.algo:
        raise ValueError(f"--resume {resume} is a {saved.get('algo')} run, not {args.algo}")
    if saved.get("scenario") != args.scenario:
        raise ValueError(f"--resume {resume} trained on scenario {saved.get('scenario')!r}, "
                         f"not {args.scenario!r}")
    return resume, saved["hyperparams"], True


def _resumed_model(algo_cls: Any, args: TrainArgs, run_dir: Path, n_envs: int,
                   normalize: bool) -> Any:
    """The model of the newest checkpoint, with its statistics and replay buffer."""
    ckpt, steps = latest_checkpoint(run_dir)
    venv: VecEnv = VecMonitor(HAUQVecEnv(n_envs, scenario=args.scenario))
    venv.seed(args.seed + steps)
    norm = run_dir / "checkpoints" / f"rl_model_vecnormalize_{steps}_steps.pkl"
    if normalize:
        if not norm.exists():
            raise ValueError(f"--resume {run_dir}: {norm.name} is missing")
        venv = VecNormalize.load(str(norm), venv)
    model = algo_cls.load(ckpt, env=venv, device=args.device,
                          tensorboard_log=str(run_dir / "tb"))
    buffer = run_dir / "checkpoints" / f"rl_model_replay_buffer_{steps}_steps.pkl"
    if args.algo == "sac":
        if not buffer.exists():
            raise ValueError(f"--resume {run_dir}: {buffer.name} is missing")
        model.load_replay_buffer(buffer)
    return model


def _write_run_files(args: TrainArgs, run_dir: Path, params: dict[str, Any],
                     argv: list[str] | None) -> None:
    """``config.yml``, ``args.yml`` and ``command.txt`` of a new run."""
    _write_yaml(run_dir / "config.yml", {"algo": args.algo, "env_id": ENV_ID,
                                         "scenario": args.scenario, "hyperparams": params})
    _write_yaml(run_dir / "args.yml", asdict(args))
    cmd = argv if argv is not None else sys.argv
    (run_dir / "command.txt").write_text("python " + shlex.join(cmd) + "\n")
