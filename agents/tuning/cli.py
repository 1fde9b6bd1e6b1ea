"""``python -m agents.tuning``: run or resume a study, or draw its figure."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from agents.tuning.layout import FIGURE, STUDY, TRIALS_CSV
from agents.tuning.space import SPACES, parse_point
from agents.tuning.study import StudySettings, finished, load_study, run_study

__all__ = ["build_parser", "main"]


def build_parser() -> Any:
    """The command line of ``python -m agents.tuning``."""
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
    p.add_argument("--enqueue-best-of", metavar="FOLDER", default=None,
                   help="run next the best trial of the study in FOLDER (another algorithm's: "
                        "its parameters that this space has; the others are sampled)")
    p.add_argument("--enqueue", nargs="+", metavar="NAME=VALUE", default=None,
                   help="run next this point of the space (values in YAML; with "
                        "--enqueue-best-of they replace that trial's; the others are sampled), "
                        "e.g. critic_width=256 policy_delay=1")
    p.add_argument("--report", action="store_true",
                   help="train nothing: write the study's trials.csv and figure "
                        f"({FIGURE}) from its journal and print its best trials")
    return p


def main(argv: list[str] | None = None) -> int:
    """Check the arguments (exit 2 with one line), then run, resume or report a study."""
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
    try:
        point = parse_point(args.algo, args.enqueue or [])
    except ValueError as exc:
        parser.error(str(exc))
    if args.report:
        try:
            return report(args.algo, Path(args.out))
        except ValueError as exc:
            parser.error(str(exc).splitlines()[0])
    settings = StudySettings(args.algo, Path(args.out), args.trials, args.budget_s,
                             args.every_s, args.episodes, args.scenario, args.seed)
    try:
        run_study(settings, ["-m", "agents.tuning",  # manifest() puts "python" in front
                             *(sys.argv[1:] if argv is None else argv)],
                  enqueue_best_of=args.enqueue_best_of, enqueue=point or None)
    except TrainingInterrupted as exc:
        print(f"python -m agents.tuning: {exc}", file=sys.stderr)
        return 128 + int(exc.signum)
    except ValueError as exc:
        parser.error(str(exc).splitlines()[0])
    return 0


def _title(algo: str, folder: Path, n_finished: int) -> str:
    """The figure's title: the learner, the ``n_finished`` trials and the study's budget (from
    ``study.json``; the folder's name where that is missing)."""
    import json

    try:
        s = json.loads((folder / STUDY).read_text())
        return (f"{algo} tuning study: {n_finished} trials of {s['budget_s']:.0f} CPU s "
                f"on {s['scenario']}, held-out success every {s['every_s']:.0f} CPU s")
    except (OSError, ValueError, KeyError, TypeError):
        return f"{algo}: {folder.name}"


def report(algo: str, folder: Path) -> int:
    """Write ``trials.csv`` and the figure of the study in ``folder``; print its best
    five complete trials."""
    import optuna

    from agents.tuning.records import plot_study, write_trials_csv

    study = load_study(folder, algo)
    write_trials_csv(study, folder / TRIALS_CSV)
    plot_study(study, folder / FIGURE, title=_title(algo, folder, finished(study)))
    states = [t.state for t in study.trials]
    counts = ", ".join(f"{states.count(s)} {s.name.lower()}" for s in optuna.trial.TrialState
                       if states.count(s))
    print(f"{folder}: {len(states)} trials ({counts}); wrote {TRIALS_CSV} and {FIGURE}")
    done = sorted((t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE),
                  key=lambda t: t.value, reverse=True)
    for t in done[:5]:
        cpu = t.user_attrs.get("cpu_s_to_90")
        print(f"trial {t.number}: {t.value:.3f}; 90 % at "
              f"{'-' if cpu is None else f'{cpu:.0f} CPU s'}; {t.params}")
    return 0
