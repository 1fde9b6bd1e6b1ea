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
import math
import os
import signal
import sys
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
from hauq_env.evaluation import ENGINES, GUST_GRID, GUST_PROTOCOLS, summarize
from hauq_env.evaluation.disturbances import gust_refusal
from hauq_env.evaluation.metrics import METRIC_UNITS
from hauq_env.evaluation.results import (
    MANIFEST,
    SUMMARY,
    PolicyResults,
    finite_mean,
    fly_episodes,
    format_stat,
    write_results_folder,
)
from hauq_env.evaluation.rollout import PolicyError
from hauq_env.extras import MissingExtraError, require
from hauq_env.fileio import (
    FolderLock,
    LockedError,
    remove_partials,
    sha256_file,
    unwritable_reason,
)
from hauq_env.interrupts import is_interrupt
from hauq_env.provenance import manifest
from hauq_env.scenarios import SCENARIOS, DistributionConfig, make_scenario, mixture_of
from programs.cli import started


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="evaluate.py", description=__doc__.splitlines()[0],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy", nargs="+", required=True, metavar="NAME",
                   help=f"one or more of: {', '.join(POLICIES)}; or a plug-in "
                        "'package.module:factory' (factory(nominal_model) -> an object with "
                        "SB3's predict)")
    p.add_argument("--scenario", default="paper", choices=sorted(SCENARIOS))
    p.add_argument("--episodes", type=int, default=10,
                   help=f"episodes per policy (1 to {MAX_EPISODES})")
    p.add_argument("--batch-size", type=int, default=256,
                   help="episodes flown at once (memory grows with it; the controllers' "
                        "flights do not depend on it)")
    p.add_argument("--seed", type=int, default=0, help="episode i uses seed + i")
    p.add_argument("--out", type=_out_path, default=None,
                   help="output folder (default results/<timestamp>/); must not exist or be "
                        "empty unless --force")
    p.add_argument("--force", action="store_true",
                   help="replace an existing --out folder (the old one stays until the new "
                        "one is complete)")
    p.add_argument("--model", type=Path, default=None,
                   help="model folder, run folder (its best model) or .zip of the (one) "
                        "learned policy selected; default: the model shipped in "
                        "models/<algo>/. Model files are pickles: load only files you trust")
    p.add_argument("--safe-load", action="store_true",
                   help="load learned models without unpickling the entries of their zip "
                        "(rebuilt from the model folder's manifest; SB3's custom_objects)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    p.add_argument("--gust", default="standard", choices=list(GUST_PROTOCOLS),
                   help="disturbance-rejection gust protocol ('none' skips the gust runs)")
    p.add_argument("--gust-grid", action="store_true",
                   help="also fly the wind-gust test grid (physical-* scenarios): "
                        f"{len(GUST_GRID.cells())} step-form 1-cosine gusts per episode")
    p.add_argument("--engine", choices=ENGINES, default="vector",
                   help="vector: a batch of episodes on one native vector env (default); "
                        "single: one gym.make env per episode, the slower reference with "
                        "the same results")
    p.add_argument("--video", action="store_true",
                   help="also write videos/episode0.mp4 and videos/episode0_gust.mp4: "
                        "episode 0 of every policy side by side (H.264, imageio-ffmpeg)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--debug", action="store_true",
                   help="on a policy's error, print its full traceback too (also with "
                        "HAUQ_DEBUG=1 in the environment)")
    return p


#: Most episodes per policy: every episode's metrics are kept for the summary.
MAX_EPISODES = 100_000


def _out_path(text: str) -> Path:
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r} is empty; give a folder")
    return Path(text)


def _check_out(parser: argparse.ArgumentParser, out: Path, force: bool) -> None:
    """Refuse an output folder that cannot be written, or holds results, before any work."""
    if out.exists() and not out.is_dir():
        parser.error(f"--out {out} is a file, not a folder")
    if out.is_dir() and any(out.iterdir()):
        if not force:
            parser.error(f"--out {out} exists and is not empty; pass --force to replace it")
        if not ((out / MANIFEST).is_file() or (out / SUMMARY).is_file()):
            parser.error(f"--out {out} is not a results folder of evaluate.py (no "
                         "manifest.json or summary.json); --force replaces only results "
                         "folders")
    reason = unwritable_reason(out)
    if reason is not None:
        parser.error(f"--out {out} is not writable: {reason}")


def _models(policies: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The trained models flown: file, SHA-256, algorithm, training scenario, timesteps."""
    out = {}
    for name, policy in policies.items():
        files = getattr(policy, "files", None)
        if files is not None:
            out[name] = {"model": str(files.model), "sha256": sha256_file(files.model),
                         "algo": files.algo, "trained_on": files.scenario,
                         "timesteps": files.manifest.get("timesteps"),
                         "normalization": None if files.stats is None else str(files.stats)}
    return out


def _check_args(parser: argparse.ArgumentParser, args: argparse.Namespace
                ) -> tuple[Path, DistributionConfig, dict[str, Any]]:
    """Validate the arguments and build every policy; returns the output folder, the
    scenario and the policies by name."""
    if not 1 <= args.episodes <= MAX_EPISODES:
        parser.error(f"--episodes={args.episodes} is outside the allowed range "
                     f"[1, {MAX_EPISODES}]")
    if args.batch_size < 1:
        parser.error(f"--batch-size={args.batch_size} is outside the allowed range [1, inf)")
    if args.seed < 0:
        parser.error(f"--seed={args.seed} is outside the allowed range [0, inf)")
    out = args.out or Path("results") / time.strftime("%Y%m%d-%H%M%S")
    _check_out(parser, out, args.force)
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
        for axis in dict.fromkeys(r["axis"] for r in rows):
            cells = [r for r in rows if r["axis"] == axis]
            peak = max((r["gust_peak_deviation_m"] for r in cells), default=math.nan)
            rec = finite_mean([r["gust_recovery_time_s"] for r in cells])
            table.add_row(name, axis, f"{1000 * peak:.1f}", f"{rec:.2f}",
                          f"{sum(r['gust_crashed'] for r in cells) / len(cells):.0%}")
    return table


def main(argv: list[str] | None = None) -> int:
    started()
    parser = build_parser()
    args = parser.parse_args(argv)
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
        return 128 + signal.SIGINT
    finally:
        lock.release()


def _run(parser: argparse.ArgumentParser, args: argparse.Namespace, argv: list[str],
         out: Path, scenario: DistributionConfig, policies: dict[str, Any]) -> int:
    """Fly every policy, print the tables, write the results folder as a whole."""
    console = Console()
    gust = GUST_PROTOCOLS[args.gust]
    runs = 2 + (gust is not None)
    grid_runs = 1 + len(GUST_GRID.cells()) if args.gust_grid else 0
    results: dict[str, PolicyResults] = {}
    t0 = time.perf_counter()
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=console, disable=args.no_progress) as progress:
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
            "models": _models(policies), "engine": args.engine, "wall_time_s": wall,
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
        plots=not args.no_plots, videos=args.video)
    for line in lines:
        console.print(line)
    console.print(f"{args.episodes} episodes x {len(args.policy)} policies x "
                  f"{runs + grid_runs} runs in {wall:.1f} s; results in {out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
