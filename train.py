"""Train PPO or SAC on HAUQTakeoff-v0 with the shipped hyperparameters.

    python train.py --algo ppo
    python train.py --algo sac --total-timesteps 200000 --seed 1 --scenario randomized
    python train.py --algo ppo --resume runs/ppo/HAUQTakeoff-v0__ppo__0__1765600000
    tensorboard --logdir runs/

Each run writes a run folder (see ``agents/training.py`` and ``docs/training.md``); at the
end the final and best models' take-off success on held-out seeds is printed. Ctrl-C (or
SIGTERM) saves a checkpoint and stops; ``--resume`` continues from it. A second Ctrl-C
stops at once (the last complete checkpoint stays usable).

Model files (``model.zip``, replay buffers) are stable-baselines3 pickles: resume and load
only run folders you trust.
"""

from __future__ import annotations

import argparse
import csv
import signal
import sys
from pathlib import Path

import yaml
from rich.console import Console
from rich.table import Table

from agents.callbacks import score
from agents.config import ALGOS
from agents.training import TrainArgs, TrainingInterrupted, train
from hauq_env.scenarios import SCENARIOS


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="train.py", description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", required=True, choices=ALGOS)
    p.add_argument("--total-timesteps", type=int, default=None,
                   help="timesteps to train (default: the hyperparameter file's n_timesteps)")
    p.add_argument("--n-envs", type=int, default=None, help="parallel envs (default: the file's)")
    p.add_argument("--seed", type=int, default=None, help="training seed (default 0)")
    p.add_argument("--scenario", default=None, choices=sorted(SCENARIOS),
                   help="training scenario (default randomized)")
    p.add_argument("--scenario-set", nargs="*", default=None, metavar="FIELD=VALUE",
                   help="override scenario fields (values in YAML), e.g. --scenario-set "
                        "gust_pulse_amplitude=[0,30] 'gust_pulse_direction={unit_vector: 0}'")
    p.add_argument("--run-dir", default=None,
                   help="the run folder (default runs/<algo>/<env>__<algo>__<seed>__<time>/)")
    p.add_argument("--resume", default=None, metavar="RUN_DIR",
                   help="continue a run from its newest complete checkpoint, with its own "
                        "settings (load only run folders you trust)")
    p.add_argument("--device", default="cpu", help="torch device (default cpu)")
    p.add_argument("--hyperparams", default=None, metavar="FILE",
                   help="YAML file keyed by env id (default agents/hyperparams/<algo>.yml)")
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="override hyperparameters, e.g. --set learning_rate=1e-4 n_epochs=5")
    p.add_argument("--threads", type=int, default=1,
                   help="torch threads (default 1: faster and steadier on a 2-core machine)")
    p.add_argument("--eval-freq", type=int, default=None,
                   help="timesteps between success-rate evaluations (default 100000)")
    p.add_argument("--eval-episodes", type=int, default=None,
                   help="held-out episodes per evaluation (default 20)")
    p.add_argument("--checkpoint-freq", type=int, default=None,
                   help="timesteps between checkpoints (default 200000)")
    p.add_argument("--stop-at-success", type=float, default=None, metavar="RATE",
                   help="end training at the first held-out evaluation with at least this "
                        "success rate, in (0, 1] (e.g. 0.9; default: train the full budget)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--force", action="store_true",
                   help="start an existing run folder anew (its contents are deleted)")
    return p


def _summary(run_dir: Path) -> Table:
    table = Table(title=f"held-out take-off success ({run_dir})")
    for col in ("model", "timesteps", "wall time [s]", "success", "crash", "settle [s]",
                "steady-state error [m]"):
        table.add_column(col, justify="right")
    with (run_dir / "evaluations.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    best = max(rows, key=score)
    for name, r in (("final (final/)", rows[-1]), ("best (best/)", best)):
        table.add_row(name, f"{float(r['timesteps']):.0f}", f"{float(r['wall_time_s']):.0f}",
                      f"{float(r['success_rate']):.2f}", f"{float(r['crash_rate']):.2f}",
                      f"{float(r['settle_time_s']):.2f}", f"{float(r['steady_state_error_m']):.4f}")
    return table


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    a = parser.parse_args(argv)
    for name in ("total_timesteps", "n_envs", "eval_freq", "eval_episodes", "checkpoint_freq"):
        value = getattr(a, name)
        if value is not None and value < 1:
            parser.error(f"--{name.replace('_', '-')}={value} is outside the allowed range "
                         "[1, inf)")
    if a.threads < 1:
        parser.error(f"--threads={a.threads} is outside the allowed range [1, inf)")
    if a.seed is not None and a.seed < 0:
        parser.error(f"--seed={a.seed} is outside the allowed range [0, inf)")
    if a.stop_at_success is not None and not 0.0 < a.stop_at_success <= 1.0:
        parser.error(f"--stop-at-success={a.stop_at_success} is outside the allowed range "
                     "(0, 1]")
    if a.resume and a.run_dir:
        parser.error("--resume continues the run in its own folder; do not give --run-dir")
    if a.resume and a.force:
        parser.error("--resume continues a run; --force would delete it")
    _check_device(parser, a.device)
    scenario_set = None
    if a.scenario_set is not None:
        scenario_set = {}
        for item in a.scenario_set:
            key, sep, value = item.partition("=")
            if not sep or not key:
                parser.error(f"--scenario-set {item!r}: expected FIELD=VALUE")
            try:
                scenario_set[key] = yaml.safe_load(value)
            except yaml.YAMLError:
                parser.error(f"--scenario-set {item!r}: the value is not valid YAML")
    args = TrainArgs(algo=a.algo, total_timesteps=a.total_timesteps, n_envs=a.n_envs,
                     seed=a.seed, scenario=a.scenario, scenario_set=scenario_set,
                     run_dir=a.run_dir, resume=a.resume,
                     device=a.device, hyperparams=a.hyperparams, set=list(a.set),
                     progress=not a.no_progress, force=a.force, threads=a.threads,
                     eval_freq=a.eval_freq, eval_episodes=a.eval_episodes,
                     stop_at_success=a.stop_at_success,
                     checkpoint_freq=a.checkpoint_freq)
    console = Console()
    try:
        run_dir = train(args, ["train.py", *(argv if argv is not None else sys.argv[1:])],
                        log=console.print)
    except ValueError as exc:
        parser.error(str(exc))
    except TrainingInterrupted as exc:
        print(f"train.py: {exc}", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print("train.py: interrupted again; stopped at once (the last complete checkpoint "
              "stays usable)", file=sys.stderr)
        return 128 + signal.SIGINT
    console.print(_summary(run_dir))
    console.print(f"saved: {run_dir / 'final'}, {run_dir / 'best'}")
    return 0


def _check_device(parser: argparse.ArgumentParser, device: str) -> None:
    import torch

    try:
        dev = torch.device(device)
    except (RuntimeError, TypeError) as exc:
        parser.error(f"--device {device!r} is not a torch device ({exc})")
    if dev.type == "cuda" and not torch.cuda.is_available():
        parser.error(f"--device {device!r}: CUDA is not available here; use cpu")
    if dev.type not in ("cpu", "cuda"):
        parser.error(f"--device {device!r}: only cpu and cuda are supported")


if __name__ == "__main__":
    sys.exit(main())
