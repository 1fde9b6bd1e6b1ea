"""Run or resume a hyperparameter study of a learner, or report it.

    python tune.py --algo sac_jax --out results/tuning/sac_jax     # run or resume
    python tune.py --algo sac_jax --out results/tuning/sac_jax --report

A study (:mod:`tuning`) is Optuna over the settings that matter here, each trial a real
training run under a fixed CPU-time budget, scored on held-out take-off success; its folder
keeps Optuna's journal, so the same command resumes it after a kill or Ctrl-C. Bad input
exits with status 2 and one line; a signal stops the study with one line (128 + the
signal), the trial it stopped queued to run again. See docs/training.md.
"""

from __future__ import annotations

import argparse
import signal
import sys

if __name__ == "__main__":  # a signal during the imports below (seconds) is one line
    from programs.cli import quiet_start

    quiet_start("tune.py")

from hauq_env.extras import MissingExtraError, require
from hauq_env.interrupts import is_interrupt
from hauq_env.options import OptionError
from programs.cli import exit_code, fail, started
from tuning.options import TuneArgs


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tune.py", description=__doc__.splitlines()[0])
    TuneArgs.add_arguments(p)  # one flag per field of tuning.options.TuneArgs
    return p


def main(argv: list[str] | None = None) -> int:
    """Check the arguments (exit 2 with one line), then run, resume or report a study."""
    started()
    parser = build_parser()
    try:
        args = TuneArgs.from_namespace(parser.parse_args(argv))
        require("jax", "tune.py")
        if args.workers > 1 or args.address is not None:
            require("sweep", "tune.py --workers")  # Ray
        import optuna  # noqa: F401
    except (OptionError, MissingExtraError, ImportError) as exc:
        fail(parser, exc)
    from agents.training import TrainingInterrupted
    from tuning.records import report_study
    from tuning.space import parse_point
    from tuning.study import run_study

    try:
        point = parse_point(args.algo, args.enqueue)
        if args.report:
            print("\n".join(report_study(args.algo, args.folder)))
            return 0
        run_study(args.settings(), ["tune.py", *(sys.argv[1:] if argv is None else argv)],
                  enqueue_best_of=args.enqueue_best_of, enqueue=point or None,
                  workers=args.workers, address=args.address)
    except TrainingInterrupted as exc:
        print(f"tune.py: {exc}", file=sys.stderr)
        return exit_code(exc.signum)
    except (KeyboardInterrupt, SystemError) as exc:  # on Ray: the driver's Ctrl-C
        if not is_interrupt(exc):
            raise
        print("tune.py: interrupted; the trials that were running are queued again at the "
              "next start", file=sys.stderr)
        return exit_code(signal.SIGINT)
    except ValueError as exc:
        fail(parser, exc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
