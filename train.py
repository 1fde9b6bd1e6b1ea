"""Train a learner on HAUQTakeoff-v0 with the shipped hyperparameters.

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

if __name__ == "__main__":  # a signal during the imports below (seconds) is one line
    from programs.cli import quiet_start

    quiet_start("train.py")

from rich.console import Console
from rich.table import Table

from agents.algorithms import ALGORITHMS
from agents.options import OptionError, add_arguments, from_namespace
from agents.run_folder import EVALUATIONS
from hauq_env.extras import MissingExtraError, require
from programs.cli import exit_code, fail, started


def build_parser() -> argparse.ArgumentParser:
    import textwrap

    learners = ", ".join(f"{name} ({row.label})" for name, row in ALGORITHMS.items())
    p = argparse.ArgumentParser(
        prog="train.py", formatter_class=argparse.RawDescriptionHelpFormatter,
        description=textwrap.fill(f"{__doc__.splitlines()[0]} Learners: {learners}.", 88))
    add_arguments(p)  # one flag per field of agents.options.TrainArgs
    return p


def _summary(run_dir: Path) -> Table:
    table = Table(title=f"held-out take-off success ({run_dir})")
    for col in ("model", "timesteps", "wall time [s]", "success", "crash", "settle [s]",
                "steady-state error [m]"):
        table.add_column(col, justify="right")
    with (run_dir / EVALUATIONS).open() as fh:
        rows = list(csv.DictReader(fh))
    from agents.callbacks import score

    best = max(rows, key=score)
    for name, r in (("final (final/)", rows[-1]), ("best (best/)", best)):
        table.add_row(name, f"{float(r['timesteps']):.0f}", f"{float(r['wall_time_s']):.0f}",
                      f"{float(r['success_rate']):.2f}", f"{float(r['crash_rate']):.2f}",
                      f"{float(r['settle_time_s']):.2f}", f"{float(r['steady_state_error_m']):.4f}")
    return table


def main(argv: list[str] | None = None) -> int:
    started()
    parser = build_parser()
    ns = parser.parse_args(argv)
    try:
        args = from_namespace(ns)
        require(ALGORITHMS[args.algo].extra, f"train.py --algo {args.algo}")
    except (OptionError, MissingExtraError) as exc:
        fail(parser, exc)
    from agents.training import TrainingInterrupted, train

    console = Console()
    try:
        run_dir = train(args, ["train.py", *(argv if argv is not None else sys.argv[1:])],
                        log=console.print)
    except ValueError as exc:  # an OptionError among them, with the flags named
        fail(parser, exc)
    except TrainingInterrupted as exc:
        print(f"train.py: {exc}; continue with: python train.py --algo {args.algo} "
              f"--resume {exc.run_dir}", file=sys.stderr)
        return exit_code(exc.signum)
    except KeyboardInterrupt:
        print("train.py: interrupted again; stopped at once (the last complete checkpoint "
              "stays usable)", file=sys.stderr)
        return exit_code(signal.SIGINT)
    console.print(_summary(run_dir))
    console.print(f"saved: {run_dir / 'final'}, {run_dir / 'best'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
