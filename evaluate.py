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
import csv
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

import hauq_env
from baselines import POLICIES, NominalModel, policy_spec
from hauq_env.evaluation import (
    ENGINES,
    GUST_GRID,
    GUST_PROTOCOLS,
    evaluate_gust_grid,
    evaluate_policy,
    summarize,
)
from hauq_env.evaluation.metrics import METRIC_UNITS
from hauq_env.fileio import (
    FolderLock,
    LockedError,
    atomic_write_json,
    remove_partials,
    sha256_file,
    staged_folder,
)
from hauq_env.provenance import manifest
from hauq_env.scenarios import SCENARIOS, make_scenario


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
        if not ((out / "manifest.json").is_file() or (out / "summary.json").is_file()):
            parser.error(f"--out {out} is not a results folder of evaluate.py (no "
                         "manifest.json or summary.json); --force replaces only results "
                         "folders")
    ancestor = out.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir() or not os.access(ancestor, os.W_OK | os.X_OK):
        parser.error(f"--out {out} is not writable: {ancestor} is not a writable folder")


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


def _check_args(parser: argparse.ArgumentParser,
                args: argparse.Namespace) -> tuple[Path, dict[str, Any]]:
    """Validate the arguments and build every policy; returns the output folder and the
    policies by name."""
    if not 1 <= args.episodes <= MAX_EPISODES:
        parser.error(f"--episodes={args.episodes} is outside the allowed range "
                     f"[1, {MAX_EPISODES}]")
    if args.batch_size < 1:
        parser.error(f"--batch-size={args.batch_size} is outside the allowed range [1, inf)")
    if args.seed < 0:
        parser.error(f"--seed={args.seed} is outside the allowed range [0, inf)")
    out = args.out or Path("results") / time.strftime("%Y%m%d-%H%M%S")
    _check_out(parser, out, args.force)
    gust = GUST_PROTOCOLS[args.gust]
    if gust is not None:
        fields = make_scenario(args.scenario).field_names()
        missing = [k for k in gust.overrides() if k not in fields]
        if missing:
            parser.error(f"--gust {args.gust} needs scenario fields {', '.join(missing)}, which "
                         f"scenario {args.scenario!r} does not have (wind gusts are for the "
                         "physical-* scenarios)")
    if args.gust_grid:
        fields = make_scenario(args.scenario).field_names()
        if "wind_gust_step" not in fields:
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
    model = NominalModel.from_env(gym.make(hauq_env.ENV_ID, scenario=args.scenario))
    policies: dict[str, Any] = {}
    for name, spec in specs.items():
        try:
            policies[name] = spec(model, seed=args.seed,
                                  path=args.model if spec.learned else None,
                                  safe=args.safe_load)
        except ValueError as exc:
            parser.error(f"--policy {name}: {exc}")
    for name in policies:  # warnings only once every policy is known to load
        files = getattr(policies[name], "files", None)
        for line in getattr(files, "warnings", ()):
            print(f"evaluate.py: warning: --policy {name}: {line}", file=sys.stderr)
        trained = getattr(files, "scenario", None)
        if trained is not None and trained != args.scenario:
            print(f"evaluate.py: warning: --policy {name} was trained on scenario {trained!r} "
                  f"and is flown on {args.scenario!r}", file=sys.stderr)
    return out, policies


def _fmt(stats: dict, sep: str = "\n") -> str:
    """``mean ± std`` and the 95 % CI (and the NaN count) of one metric."""
    if stats["n"] == 0:
        return f"nan ({stats['n_nan']} NaN)"
    lo, hi = stats["ci95"]
    txt = f"{stats['mean']:.3g} ± {stats['std']:.2g}{sep}[{lo:.3g}, {hi:.3g}]"
    return txt + (f" ({stats['n_nan']} NaN)" if stats["n_nan"] else "")


def _markdown(summary: dict[str, dict], title: str) -> str:
    """The summary as a Markdown table (metrics x policies)."""
    policies = list(summary)
    metrics = [m for m in METRIC_UNITS if any(m in summary[p] for p in policies)]
    lines = [f"{title}\n", "| metric | unit | " + " | ".join(policies) + " |",
             "|---|---|" + "---|" * len(policies)]
    for m in metrics:
        cells = [_fmt(summary[p][m], " ") if m in summary[p] else "—" for p in policies]
        lines.append(f"| {m} | {METRIC_UNITS[m]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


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
        table.add_row(m, METRIC_UNITS[m], *(_fmt(summary[p][m]) if m in summary[p] else "—"
                                           for p in policies))
    return table


def _write_csv(path: Path, rows: dict[str, list[dict]], params: dict[str, list[dict]]) -> None:
    metric_cols = [m for m in METRIC_UNITS if any(m in r for rs in rows.values() for r in rs)]
    param_cols = sorted({k for ps in params.values() for p in ps for k in p})
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["policy", "episode", "seed", *metric_cols, *param_cols])
        for policy, rs in rows.items():
            for i, (r, p) in enumerate(zip(rs, params[policy], strict=True)):
                w.writerow([policy, i, int(r["seed"]), *(r.get(m, math.nan) for m in metric_cols),
                            *(p.get(k, math.nan) for k in param_cols)])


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
            rec = [r["gust_recovery_time_s"] for r in cells if not math.isnan(
                r["gust_recovery_time_s"])]
            table.add_row(name, axis, f"{1000 * peak:.1f}",
                          f"{sum(rec) / len(rec):.2f}" if rec else "nan",
                          f"{sum(r['gust_crashed'] for r in cells) / len(cells):.0%}")
    return table


def _keep_episode0(videos: dict[str, dict[str, Any]], name: str):
    """An ``on_run`` callback keeping episode 0 of the base and gust runs of ``name``."""
    def keep(run: str, trajectories: list) -> None:
        if run in videos:
            videos[run][name] = trajectories[0]
    return keep


def _write_videos(folder: Path, videos: dict[str, dict[str, Any]], scenario: str,
                  console: Console) -> None:
    """``episode0.mp4`` and ``episode0_gust.mp4``: every policy side by side."""
    from hauq_env.evaluation.video import side_by_side, trajectory_frames, write_mp4

    vehicle = make_scenario(scenario).default_vehicle()
    for run, file in (("base", "episode0.mp4"), ("gust", "episode0_gust.mp4")):
        episodes = videos[run]
        if not episodes:
            continue  # --gust none: no gust run
        dt = next(iter(episodes.values())).dt
        frames = {name: trajectory_frames(t, vehicle.arm_length, vehicle.max_water_mass)
                  for name, t in episodes.items()}
        n = write_mp4(folder / file, side_by_side(frames), fps=1.0 / dt)
        console.print(f"video: videos/{file}, {len(frames)} policies, {n} frames at "
                      f"{1.0 / dt:g} fps")


def _write_grid_csv(path: Path, grid: dict[str, list[dict]]) -> None:
    cols = list(next(iter(grid.values()))[0])
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["policy", *cols])
        for name, rows in grid.items():
            for r in rows:
                w.writerow([name, *(r[c] for c in cols)])


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    argv = list(sys.argv[1:] if argv is None else argv)
    if any(policy_spec(n).learned for n in args.policy if n in POLICIES):
        import torch

        torch.set_num_threads(1)  # one thread: faster and steadier on a 2-core machine
    out, policies = _check_args(parser, args)
    lock = FolderLock(out.parent, name=f".{out.name}.lock")
    try:
        lock.acquire()
    except LockedError as exc:
        parser.error(f"--out {out}: {exc}")
    try:
        remove_partials(out)  # left by an interrupted run into the same folder
        return _run(parser, args, argv, out, policies)
    finally:
        lock.release()


def _run(parser: argparse.ArgumentParser, args: argparse.Namespace, argv: list[str],
         out: Path, policies: dict[str, Any]) -> int:
    """Fly every policy, print the tables, write the results folder as a whole."""
    console = Console()
    gust = GUST_PROTOCOLS[args.gust]
    runs = 2 + (gust is not None)
    grid_runs = 1 + len(GUST_GRID.cells()) if args.gust_grid else 0
    rows: dict[str, list[dict]] = {}
    grid: dict[str, list[dict]] = {}
    params: dict[str, list[dict]] = {}
    trajs = {}
    videos: dict[str, dict[str, Any]] = {"base": {}, "gust": {}}  # run -> policy -> episode 0
    t0 = time.perf_counter()
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=console, disable=args.no_progress) as progress:
        for name in args.policy:
            task = progress.add_task(f"{name:>18}", total=args.episodes * (runs + grid_runs))
            policy = policies[name]
            rows[name], params[name] = [], []
            for start in range(0, args.episodes, args.batch_size):  # memory: one batch
                n = min(args.batch_size, args.episodes - start)
                keep = _keep_episode0(videos, name) if args.video and start == 0 else None
                r, base = evaluate_policy(policy, args.scenario, n, args.seed + start, gust,
                                          on_episode_end=lambda t=task: progress.advance(t),
                                          on_run=keep, engine=args.engine)
                rows[name] += r
                params[name] += [b.scenario_params for b in base]
                trajs.setdefault(name, base[0])  # episode 0, for the figures
            if args.gust_grid:
                grid[name] = evaluate_gust_grid(
                    policy, args.scenario, args.episodes, args.seed,
                    on_episode_end=lambda t=task: progress.advance(t), engine=args.engine)
    wall = time.perf_counter() - t0
    summary = {name: summarize(r) for name, r in rows.items()}
    console.print(_table(summary, args.scenario, args.episodes))
    if grid:
        console.print(_grid_table(grid))
    meta = {"scenario": args.scenario, "episodes": args.episodes, "seed": args.seed,
            "gust": args.gust, "gust_grid": args.gust_grid, "policies": args.policy,
            "models": _models(policies), "engine": args.engine, "wall_time_s": wall,
            "command": " ".join(["python", "evaluate.py", *argv])}
    if not args.force and out.is_dir() and any(out.iterdir()):
        parser.error(f"--out {out} was filled by another program while this one ran; "
                     "pass --force to replace it")
    with staged_folder(out, replace=True) as stage:
        if grid:
            _write_grid_csv(stage / "gust_grid.csv", grid)
        (stage / "summary.json").write_text(json.dumps({"meta": meta, "policies": summary},
                                                       indent=2, allow_nan=True))
        _write_csv(stage / "episodes.csv", rows, params)
        (stage / "summary.md").write_text(_markdown(summary, _title(args.scenario,
                                                                    args.episodes)))
        if not args.no_plots:
            from hauq_env.evaluation.plots import episode_figures, metric_boxplots

            for name, first in trajs.items():
                episode_figures(first, name, stage / "figures")
            metric_boxplots(rows, stage / "figures" / "metrics_boxplot.png")
            if grid:
                from hauq_env.evaluation.plots import gust_grid_heatmaps
                gust_grid_heatmaps(grid, stage / "figures" / "gust_grid.png")
        if args.video:
            _write_videos(stage / "videos", videos, args.scenario, console)
        files = sorted(str(p.relative_to(stage)) for p in stage.rglob("*") if p.is_file())
        seeds = list(range(args.seed, args.seed + args.episodes))
        atomic_write_json(stage / "manifest.json", manifest(
            ["evaluate.py", *argv], scenario=args.scenario, seeds=seeds, gust=args.gust,
            policies=args.policy, wall_time_s=wall,
            files={f: sha256_file(stage / f) for f in files}))
    console.print(f"{args.episodes} episodes x {len(args.policy)} policies x "
                  f"{runs + grid_runs} runs in {wall:.1f} s; results in {out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
