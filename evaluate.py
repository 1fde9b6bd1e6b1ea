"""Evaluate policies on the same seeded take-offs and compare their control metrics.

    python evaluate.py --policy dob                       # paper scenario, a quick look
    python evaluate.py --policy dob pid --scenario randomized --episodes 100 --seed 0 \\
        --out results/cmp

Episode i uses seed + i for every policy. Writes to ``--out`` (default
``results/<timestamp>/``): ``summary.json`` (policy -> metric -> {mean, std, ci95,
n, n_nan}), the same as a Markdown table in ``summary.md``, ``episodes.csv`` (one
row per policy and episode, with the episode's scenario parameters) and PNG figures
(unless ``--no-plots``). The protocol and the metric definitions are in
``docs/evaluation.md`` (code: ``hauq_env/evaluation/``).

``--gust-grid`` (physical scenarios) also flies the wind-gust test grid (step-form
1-cosine gusts, V_m x T_g x axis, on the same seeds): ``gust_grid.csv`` and
``figures/gust_grid.png``.

``--video`` also writes ``videos/episode0.mp4`` (episode 0 of every policy, side by
side, one frame per control step) and ``videos/episode0_gust.mp4`` (the same episode
with the gust), drawn from the recorded trajectories that were scored.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import textwrap
import time
import traceback
from pathlib import Path
from typing import Any

if __name__ == "__main__":  # a signal during the imports below (seconds) is one line
    from programs.cli import quiet_start

    quiet_start("evaluate.py")

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

import agents  # noqa: F401  (registers the learned policies; imports no torch)
import hauq_env
from baselines import POLICIES, NominalModel, policy_spec
from hauq_env.evaluation import GUST_GRID, GUST_PROTOCOLS, summarize
from hauq_env.evaluation.disturbances import gust_refusal
from hauq_env.evaluation.metrics import METRIC_UNITS
from hauq_env.evaluation.options import EvaluateArgs
from hauq_env.evaluation.results import (
    PolicyResults,
    fly_episodes,
    format_stat,
    model_records,
    out_refusal,
    write_results_folder,
)
from hauq_env.evaluation.rollout import PolicyError
from hauq_env.evaluation.summary import grid_by_axis
from hauq_env.extras import MissingExtraError, require
from hauq_env.fileio import FolderLock, LockedError, remove_partials
from hauq_env.interrupts import is_interrupt
from hauq_env.options import OptionError
from hauq_env.provenance import manifest
from hauq_env.scenarios import DistributionConfig, make_scenario, mixture_of
from programs.cli import exit_code, fail, started


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="evaluate.py", description=__doc__.splitlines()[0],
        epilog=textwrap.fill(f"registered policies: {', '.join(POLICIES)}", 88),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    EvaluateArgs.add_arguments(p)  # one flag per field of hauq_env.evaluation.options
    return p


def _check_args(parser: argparse.ArgumentParser, args: EvaluateArgs
                ) -> tuple[Path, DistributionConfig, dict[str, Any]]:
    """Check the arguments and build every policy; returns the output folder, the
    scenario and the policies by name."""
    out = args.out or Path("results") / time.strftime("%Y%m%d-%H%M%S")
    refusal = out_refusal(out, args.force)
    if refusal:
        parser.error(f"--out {out} {refusal}")
    scenario = make_scenario(args.scenario)
    if args.video:
        try:
            require("video", "--video")
        except MissingExtraError as exc:
            parser.error(str(exc))
    refusal = gust_refusal(args.gust, args.scenario, scenario.field_names())
    if refusal:
        parser.error(f"--{refusal}")
    if args.gust_grid:
        if "wind_gust_step" not in scenario.field_names():
            parser.error(f"--gust-grid is for the physical-* scenarios (wind acts through the "
                         f"air drag); scenario {args.scenario!r} has no wind")
    if len(set(args.policy)) != len(args.policy):
        parser.error(f"--policy lists a name twice: {' '.join(args.policy)}")
    specs = {}
    for name in args.policy:
        try:
            specs[name] = policy_spec(name)
        except ValueError as exc:
            parser.error(f"--policy: {exc}")
    learned = [name for name, spec in specs.items() if spec.learned]
    if args.model is not None:
        if not learned:
            parser.error("--model applies to learned policies "
                         f"({', '.join(n for n, s in POLICIES.items() if s.learned)}), and none "
                         f"was selected (selected: {', '.join(args.policy)})")
        if len(learned) > 1:
            parser.error(f"--model is for one learned policy; {', '.join(learned)} selected")
        if not args.model.exists():
            parser.error(f"--model {args.model} does not exist")
    model = NominalModel.from_scenario(scenario)
    policies: dict[str, Any] = {}
    for name, spec in specs.items():
        try:
            policies[name] = spec(model, seed=args.seed,
                                  path=args.model if spec.learned else None,
                                  safe=args.safe_load)
        except MissingExtraError as exc:
            parser.error(str(exc))
        except ValueError as exc:
            hint = (f" (train one with: python train.py --algo {spec.kwargs['algo']})"
                    if spec.learned and args.model is None else "")
            parser.error(f"--policy {name}: {exc}{hint}")
    for name in policies:  # warnings only once every policy is known to load
        files = getattr(policies[name], "files", None)
        for line in getattr(files, "warnings", ()):
            print(f"evaluate.py: warning: --policy {name}: {line}", file=sys.stderr)
        trained = getattr(files, "scenario", None)
        if trained is not None and args.scenario not in (mixture_of(trained) or (trained,)):
            print(f"evaluate.py: warning: --policy {name} was trained on scenario {trained!r} "
                  f"and is flown on {args.scenario!r}", file=sys.stderr)
    return out, scenario, policies


def _title(scenario: str, episodes: int) -> str:
    return (f"{hauq_env.ENV_ID}, scenario {scenario!r}, {episodes} episodes: "
            "mean ± std [95 % bootstrap CI]")


def _table(summary: dict[str, dict], scenario: str, episodes: int) -> Table:
    policies = list(summary)
    table = Table(title=_title(scenario, episodes), show_lines=True)
    table.add_column("metric")
    table.add_column("unit")
    for p in policies:
        table.add_column(p, justify="right")
    metrics = [m for m in METRIC_UNITS if any(m in summary[p] for p in policies)]
    for m in metrics:
        table.add_row(m, METRIC_UNITS[m], *(format_stat(summary[p][m]) if m in summary[p]
                                           else "—" for p in policies))
    return table


def _grid_table(grid: dict[str, list[dict]]) -> Table:
    """Per policy and gust axis: the worst cell's mean peak deviation, the mean
    recovery time and the crashed share over the grid."""
    table = Table(title="wind-gust test grid (step-form 1-cosine, V_m x T_g per axis)")
    for col in ("policy", "axis", "worst mean peak [mm]", "mean recovery [s]", "crashed"):
        table.add_column(col, justify="right")
    for name, rows in grid.items():
        for r in grid_by_axis(rows):
            table.add_row(name, r["axis"], f"{1000 * r['worst_peak_m']:.1f}",
                          f"{r['mean_recovery_s']:.2f}", f"{r['crashed']:.0%}")
    return table


def main(argv: list[str] | None = None) -> int:
    started()
    parser = build_parser()
    try:
        args = EvaluateArgs.from_namespace(parser.parse_args(argv))
    except OptionError as exc:
        fail(parser, exc)
    argv = list(sys.argv[1:] if argv is None else argv)
    learned = [n for n in args.policy if n in POLICIES and POLICIES[n].learned]
    if learned:
        try:
            for name in learned:  # each learner's own extra: train, or jax for sbx's
                require(POLICIES[name].kwargs.get("extra", "train"), f"--policy {name}")
        except MissingExtraError as exc:
            parser.error(str(exc))
        from agents.algorithms import backend_of

        for name in learned:  # one thread: small networks run faster on one
            backend_of(POLICIES[name].kwargs["algo"]).set_threads(1)
    out, scenario, policies = _check_args(parser, args)
    lock = FolderLock(out.parent, name=f".{out.name}.lock")
    try:
        lock.acquire()
    except LockedError as exc:
        parser.error(f"--out {out}: {exc}")
    except OSError as exc:
        parser.error(f"--out {out} is not writable ({exc.strerror or exc})")
    try:
        remove_partials(out)  # left by an interrupted run into the same folder
        return _run(parser, args, argv, out, scenario, policies)
    except (KeyboardInterrupt, SystemError) as exc:
        if not is_interrupt(exc):
            raise
        print(f"evaluate.py: interrupted; nothing was written to {out}", file=sys.stderr)
        return exit_code(signal.SIGINT)
    finally:
        lock.release()


def _run(parser: argparse.ArgumentParser, args: EvaluateArgs, argv: list[str],
         out: Path, scenario: DistributionConfig, policies: dict[str, Any]) -> int:
    """Fly every policy, print the tables, write the results folder as a whole."""
    console = Console()
    gust = GUST_PROTOCOLS[args.gust]
    runs = 2 + (gust is not None)
    grid_runs = 1 + len(GUST_GRID.cells()) if args.gust_grid else 0
    results: dict[str, PolicyResults] = {}
    t0 = time.perf_counter()
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=console, disable=not args.progress) as progress:
        for name in args.policy:
            task = progress.add_task(f"{name:>18}", total=args.episodes * (runs + grid_runs))
            try:
                results[name] = fly_episodes(
                    policies[name], scenario, args.episodes, args.seed, gust,
                    batch_size=args.batch_size, engine=args.engine, gust_grid=args.gust_grid,
                    keep_runs=args.video, on_episode_end=lambda t=task: progress.advance(t))
            except PolicyError as exc:
                progress.stop()
                if args.debug or os.environ.get("HAUQ_DEBUG", "") not in ("", "0"):
                    traceback.print_exception(exc.__cause__ or exc, file=sys.stderr)
                print(f"evaluate.py: error: policy {name!r} {exc.problem} {exc.where()} "
                      "(nothing was written; --debug shows the traceback)", file=sys.stderr)
                return 2
    wall = time.perf_counter() - t0
    summary = {name: summarize(res.rows) for name, res in results.items()}
    console.print(_table(summary, args.scenario, args.episodes))
    grid = {name: res.grid for name, res in results.items() if res.grid is not None}
    if grid:
        console.print(_grid_table(grid))
    meta = {"scenario": args.scenario, "episodes": args.episodes, "seed": args.seed,
            "gust": args.gust, "gust_grid": args.gust_grid, "policies": args.policy,
            "models": model_records(policies), "engine": args.engine, "wall_time_s": wall,
            "command": " ".join(["python", "evaluate.py", *argv])}
    if not args.force and out.is_dir() and any(out.iterdir()):
        parser.error(f"--out {out} was filled by another program while this one ran; "
                     "pass --force to replace it")
    seeds = list(range(args.seed, args.seed + args.episodes))
    lines = write_results_folder(
        out, results, scenario, meta, _title(args.scenario, args.episodes),
        lambda files: manifest(["evaluate.py", *argv], scenario=args.scenario, seeds=seeds,
                               gust=args.gust, policies=args.policy, wall_time_s=wall,
                               files=files),
        plots=args.plots, videos=args.video)
    for line in lines:
        console.print(line)
    console.print(f"{args.episodes} episodes x {len(args.policy)} policies x "
                  f"{runs + grid_runs} runs in {wall:.1f} s; results in {out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
