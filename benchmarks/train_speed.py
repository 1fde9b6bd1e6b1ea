"""Training speed: PPO and SAC timesteps/s with the native vector env and with
``DummyVecEnv`` over single envs, the share of time spent in the env, and the
learning curve (success rate against wall time and timesteps) of a training run.

    python benchmarks/train_speed.py                        # speed table (a few minutes)
    python benchmarks/train_speed.py --curve runs/ppo/<run> --out curve.png
    python benchmarks/train_speed.py --curve A --curve B --out curves.png
    python benchmarks/train_speed.py --time-to-success --algo ppo --seeds 0 1 2 3 4 \
        --json ppo_tts.json                                 # minutes per seed

``--time-to-success`` trains each seed alone, one after another, with ``train.py
--stop-at-success 0.9`` (any ``--set`` overrides passed on), and prints per seed the
timesteps and wall seconds to the first evaluation at >= 90 % held-out success (the
wall time of ``evaluations.csv``: training plus the evaluations before it), then the
median and the worst seed.

Both env set-ups are measured in the same run, with the shipped hyperparameters
and one torch thread. ``--curve`` reads a run folder's ``evaluations.csv`` (written by
``train.py``), plots it and prints the wall time and timesteps to the first
evaluation at >= 90 % success.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnvWrapper, VecMonitor, VecNormalize

import hauq_env
from agents.algorithms import algorithm_class, backend_of
from agents.config import load_hyperparams, split_hyperparams
from agents.run_folder import EVALUATIONS
from agents.vec_env import SB3VecEnvAdapter
from hauq_env.fileio import atomic_save


class TimedVecEnv(VecEnvWrapper):
    """Accumulates the wall time spent inside the wrapped env (reset and step)."""

    def __init__(self, venv):
        super().__init__(venv)
        self.env_time = 0.0

    def reset(self):
        t = time.perf_counter()
        obs = self.venv.reset()
        self.env_time += time.perf_counter() - t
        return obs

    def step_wait(self):
        t = time.perf_counter()
        out = self.venv.step_wait()
        self.env_time += time.perf_counter() - t
        return out


def _vec(kind: str, n: int):
    if kind == "native":
        return SB3VecEnvAdapter(n, scenario="randomized")
    return DummyVecEnv([lambda: gym.make(hauq_env.ENV_ID, scenario="randomized")] * n)


def measure(algo: str, kind: str, timesteps: int) -> tuple[float, float]:
    """(timesteps/s, share of the time in the env) of a short ``learn``."""
    zoo, kwargs = split_hyperparams(load_hyperparams(algo, hauq_env.ENV_ID), backend_of(algo))
    timed = TimedVecEnv(_vec(kind, int(zoo["n_envs"])))
    venv = VecMonitor(timed)
    if zoo["normalize"]:
        venv = VecNormalize(venv, **zoo["normalize"])
    if "learning_starts" in kwargs:
        kwargs["learning_starts"] = min(kwargs.get("learning_starts", 0), timesteps // 4)
    model = algorithm_class(algo)(zoo["policy"], venv, seed=0, device="cpu", verbose=0, **kwargs)
    t0 = time.perf_counter()
    model.learn(timesteps)
    wall = time.perf_counter() - t0
    return model.num_timesteps / wall, timed.env_time / wall


def curve(runs: list[Path], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for run in runs:
        with (run / EVALUATIONS).open() as fh:
            rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(fh)]
        steps = np.array([r["timesteps"] for r in rows])
        wall = np.array([r["wall_time_s"] for r in rows])
        succ = np.array([r["success_rate"] for r in rows])
        label = run.name
        axes[0].plot(wall / 60, succ, marker="o", label=label)
        axes[1].plot(steps / 1e6, succ, marker="o", label=label)
        hit = np.flatnonzero(succ >= 0.9)
        if hit.size:
            i = hit[0]
            print(f"{run}: first >= 90 % success at {steps[i]:.0f} timesteps, "
                  f"{wall[i]:.0f} s wall ({succ[i]:.2f})")
        else:
            print(f"{run}: never reached 90 % success (best {succ.max():.2f})")
    for ax, xl in zip(axes, ("wall time [min]", "timesteps [M]"), strict=True):
        ax.axhline(0.9, color="k", ls="--", lw=0.8)
        ax.set_xlabel(xl)
        ax.set_ylabel("take-off success rate (held-out seeds)")
        ax.set_ylim(-0.02, 1.02)
        ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_save(out, lambda tmp: fig.savefig(tmp, dpi=110))
    print(f"wrote {out}")


def first_success(run: Path, threshold: float = 0.9) -> tuple[float, float] | None:
    """(timesteps, wall seconds) of a run's first evaluation at or above ``threshold``."""
    with (run / EVALUATIONS).open() as fh:
        for r in csv.DictReader(fh):
            if float(r["success_rate"]) >= threshold:
                return float(r["timesteps"]), float(r["wall_time_s"])
    return None


def _tts_settings(args: argparse.Namespace) -> dict:
    """What a time-to-success record was measured with (a resume must match it)."""
    import hashlib

    from agents.config import HYPERPARAMS_DIR

    file = args.hyperparams or HYPERPARAMS_DIR / f"{args.algo}.yml"  # the shipped file
    hp = {"path": str(args.hyperparams or file.relative_to(HYPERPARAMS_DIR.parents[1])),
          "sha256": hashlib.sha256(file.read_bytes()).hexdigest()}
    return {"algo": args.algo, "scenario": args.scenario, "eval_freq": args.eval_freq,
            "max_timesteps": args.max_timesteps, "hyperparams": hp, "set": list(args.set),
            "seeds": list(args.seeds)}


def _tts_resume(path: Path | None, settings: dict, force: bool) -> list[dict]:
    """The seeds an earlier, interrupted run of the same settings has measured.

    Raises:
        ValueError: ``path`` holds a record of other settings (and not ``force``).
    """
    import json

    if path is None or force or not path.exists():
        return []
    record = json.loads(path.read_text())
    if record.get("settings") != settings:
        raise ValueError(f"--json {path}: holds a time-to-success record of other settings "
                         f"({record.get('settings')}); pass --force to measure anew")
    return list(record.get("seeds", []))


def _tts_report(rows: list[dict]) -> tuple[float, float]:
    """(median, worst) wall seconds to success over ``rows`` (a seed never there: inf)."""
    walls = [r["wall_s"] if r["wall_s"] is not None else float("inf") for r in rows]
    return float(np.median(walls)), max(walls)


def time_to_success(args: argparse.Namespace) -> int:
    """Train every seed alone to 90 % held-out success; print the table and the median.

    With ``--json``, the record is written after every seed; the same command after an
    interruption measures only the seeds not yet in it (a seed cut off is trained again
    from the start, in its ``--keep-runs`` folder too). A complete record is reported, not
    measured again, without ``--force``; ``--keep-runs`` folders that exist are started
    anew only then or on such a resume (otherwise ``train.py`` refuses them).
    """
    import subprocess
    import sys
    import tempfile

    from hauq_env.fileio import atomic_write_json
    from hauq_env.provenance import manifest

    root = Path(__file__).resolve().parents[1]
    settings = _tts_settings(args)
    try:
        rows = _tts_resume(args.json, settings, args.force)
    except ValueError as err:
        print(f"train_speed.py: error: {err}", file=sys.stderr)
        return 2
    done = {r["seed"] for r in rows}
    resuming = args.json is not None and args.json.exists()
    for r in rows:
        print(f"seed {r['seed']}: " + (f"90 % at {r['timesteps']:,.0f} timesteps, "
                                       f"{r['wall_s']:.0f} s" if r["wall_s"] is not None
                                       else "not reached") + f" (in {args.json})", flush=True)

    def write(complete: bool) -> tuple[float, float]:
        ordered = sorted(rows, key=lambda r: args.seeds.index(r["seed"]))
        median, worst = _tts_report(ordered)
        if args.json:
            atomic_write_json(args.json, manifest(
                ["benchmarks/train_speed.py", *sys.argv[1:]], algo=args.algo, set=args.set,
                scenario=args.scenario, eval_freq=args.eval_freq, settings=settings,
                complete=complete, seeds=ordered, median_s=median, worst_s=worst))
        return median, worst

    with tempfile.TemporaryDirectory() as tmp:
        for seed in args.seeds:
            if seed in done:
                continue
            run = (args.keep_runs or Path(tmp)) / f"{args.algo}-{seed}"
            cmd = [sys.executable, str(root / "train.py"), "--algo", args.algo, "--seed",
                   str(seed), "--scenario", args.scenario, "--run-dir", str(run),
                   "--no-progress", "--stop-at-success", "0.9", "--eval-freq",
                   str(args.eval_freq), "--total-timesteps", str(args.max_timesteps),
                   "--checkpoint-freq", str(10 * args.max_timesteps)]
            if args.force or resuming:  # a kept folder of this seed is a cut-off attempt
                cmd.append("--force")
            if args.hyperparams:
                cmd += ["--hyperparams", str(args.hyperparams)]
            if args.set:
                cmd += ["--set", *args.set]
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=root)
            process = time.perf_counter() - t0
            hit = first_success(run)
            rows.append({"seed": seed, "timesteps": hit[0] if hit else None,
                         "wall_s": hit[1] if hit else None, "process_s": process})
            print(f"seed {seed}: " + (f"90 % at {hit[0]:,.0f} timesteps, {hit[1]:.0f} s"
                                      if hit else f"not reached in {args.max_timesteps:,}")
                  + f" (process {process:.0f} s)", flush=True)
            write(complete=False)
    median, worst = write(complete=True) if len(done) < len(args.seeds) else _tts_report(rows)
    print(f"{args.algo} on {args.scenario}: median {median:.0f} s, worst {worst:.0f} s "
          f"to 90 % held-out success over seeds {', '.join(map(str, args.seeds))}")
    return 0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ppo-timesteps", type=int, default=65_536)
    p.add_argument("--sac-timesteps", type=int, default=4_000)
    p.add_argument("--curve", type=Path, action="append", default=[],
                   help="run folder(s) to plot instead of measuring speed")
    p.add_argument("--out", type=Path, default=Path("learning_curve.png"))
    p.add_argument("--time-to-success", action="store_true",
                   help="train --seeds one after another to 90 %% held-out success")
    p.add_argument("--algo", default="ppo")
    p.add_argument("--scenario", default="randomized", help="training scenario (time to "
                   "success)")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    p.add_argument("--eval-freq", type=int, default=100_000)
    p.add_argument("--max-timesteps", type=int, default=4_000_000)
    p.add_argument("--hyperparams", type=Path, default=None)
    p.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE")
    p.add_argument("--json", type=Path, default=None)
    p.add_argument("--force", action="store_true",
                   help="measure every seed anew even if --json holds them")
    p.add_argument("--keep-runs", type=Path, default=None,
                   help="keep the run folders here (default: a temporary folder)")
    args = p.parse_args()
    if args.hyperparams and not args.hyperparams.is_file():
        p.error(f"--hyperparams {args.hyperparams}: no such file")
    if args.time_to_success:
        raise SystemExit(time_to_success(args))
    if args.curve:
        for run in args.curve:
            if not (run / EVALUATIONS).is_file():
                p.error(f"--curve {run}: no evaluations.csv (not a train.py run folder)")
        curve(args.curve, args.out)
        return
    torch.set_num_threads(1)
    print(f"{'algo':<5} {'env':<22} {'timesteps/s':>12} {'env share':>10}")
    for algo, steps in (("ppo", args.ppo_timesteps), ("sac", args.sac_timesteps)):
        for kind, label in (("native", "native vector env"), ("dummy", "DummyVecEnv")):
            rate, share = measure(algo, kind, steps)
            print(f"{algo:<5} {label:<22} {rate:>12,.0f} {share:>10.1%}")


if __name__ == "__main__":
    main()
