"""The gain study of the L1-adaptive PID (``baselines/l1.py``): a grid of filter cut-offs
and adaptation periods around the model's base gains, flown with the disturbance-rejection
protocol on *training* seeds (below the test range), each against the PID on the same
episodes.

    python benchmarks/l1_gains.py --model paper --out docs/results/l1_gains/paper.csv
    python benchmarks/l1_gains.py --model physical --out docs/results/l1_gains/physical.csv
    python benchmarks/l1_gains.py --test --out docs/results/l1_gains/test.csv

``--test`` flies the registered ``l1-pid`` and ``l1-pid-physical`` (the chosen gains) and the
PID on every scenario's *test* episodes instead (seed 2,000,000 on, 100 episodes), one row
per policy and scenario.

For each grid point and scenario it writes one CSV row (schema in
``docs/controllers.md``): success, gust peak deviation and recovery time, steady-state
error, and ``p_better_gust``, the share of episodes whose gust peak deviation is below the
PID's on the same seed (ties count half). It prints the grid point it would choose: the
one whose success is at least the PID's on every scenario and that has the most
scenarios with ``p_better_gust >= 0.75``, then the lowest mean gust peak deviation.
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

import hauq_env  # noqa: F401  (registers the env)
from baselines import NominalModel
from baselines.l1 import PHYSICAL_L1_GAINS, L1AdaptivePID, L1Gains
from baselines.pid import PIDController
from hauq_env.evaluation.protocol import evaluate_policy
from hauq_env.evaluation.seeds import TEST_SEED_MIN
from hauq_env.fileio import atomic_write_text

SCENARIOS = {
    "paper": ["paper", "randomized", "nominal", "uneven-drainage"],
    "physical": ["physical", "physical-calm", "physical-sea-state-1", "physical-sea-state-2",
                 "physical-gusty", "physical-asymmetric-drainage"],
}
BASE = {"paper": L1Gains(), "physical": PHYSICAL_L1_GAINS}
#: model -> the grid: filter cut-offs [rad/s] and the laws' sampling period [steps]
GRID = {
    "paper": {"force_cutoff": [0.0, 2.0, 5.0, 10.0, 20.0, 40.0, 80.0],
              "torque_cutoff": [0.0, 10.0, 30.0, 60.0], "period": [1]},
    "physical": {"force_cutoff": [0.0, 2.0, 5.0, 10.0], "torque_cutoff": [0.0, 30.0],
                 "period": [1, 5]},
}
COLUMNS = ["force_cutoff", "torque_cutoff", "period", "scenario", "episodes", "success",
           "pid_success", "gust_peak_deviation_m", "pid_gust_peak_deviation_m",
           "gust_recovery_time_s", "steady_state_error_m", "p_better_gust"]


def _fly(policy, scenario: str, episodes: int, seed: int) -> list[dict[str, float]]:
    rows, _ = evaluate_policy(policy, scenario, episodes, seed=seed, quiet=False)
    return rows


def _p_better(ours: list[float], theirs: list[float]) -> float:
    a, b = np.asarray(ours), np.asarray(theirs)
    ok = np.isfinite(a) & np.isfinite(b)
    if not ok.any():
        return float("nan")
    return float(np.mean((a[ok] < b[ok]) + 0.5 * (a[ok] == b[ok])))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", choices=sorted(SCENARIOS))
    p.add_argument("--test", action="store_true",
                   help="fly the registered gains on the test episodes of every scenario")
    p.add_argument("--episodes", type=int, default=None,
                   help="episodes per scenario (default 20; 100 with --test)")
    p.add_argument("--seed", type=int, default=None,
                   help="first episode seed (default 0, a training seed; the first test "
                        "seed with --test)")
    p.add_argument("--out", type=Path, required=True, help="the CSV to write")
    p.add_argument("--force", action="store_true", help="replace an existing --out")
    args = p.parse_args(argv)
    if args.test == (args.model is not None):
        p.error("give either --model (the gain grid on training seeds) or --test")
    if args.out.exists() and not args.force:
        p.error(f"--out {args.out} exists; pass --force to replace it")
    if args.test:
        return _test(args.out, args.episodes or 100,
                     TEST_SEED_MIN if args.seed is None else args.seed)
    args.episodes = args.episodes or 20
    args.seed = 0 if args.seed is None else args.seed
    if args.seed < 0 or args.seed + args.episodes > TEST_SEED_MIN:
        p.error(f"--seed {args.seed}: training seeds are 0 to {TEST_SEED_MIN - 1} (the test "
                "seeds start there)")
    rows: list[dict[str, object]] = []
    pid_runs: dict[str, list[dict[str, float]]] = {}
    for scenario in SCENARIOS[args.model]:
        model = NominalModel.from_scenario(scenario)
        pid_runs[scenario] = _fly(PIDController(model), scenario, args.episodes, args.seed)
    grid = GRID[args.model]
    for fc, tc, period in itertools.product(grid["force_cutoff"], grid["torque_cutoff"],
                                            grid["period"]):
        gains = replace(BASE[args.model], force_cutoff=fc, torque_cutoff=tc,
                        force_period=period, torque_period=period)
        for scenario in SCENARIOS[args.model]:
            model = NominalModel.from_scenario(scenario)
            ours = _fly(L1AdaptivePID(model, gains), scenario, args.episodes, args.seed)
            pid = pid_runs[scenario]

            def mean(runs, key):
                v = np.array([r[key] for r in runs], dtype=float)
                return float(np.nanmean(v)) if np.isfinite(v).any() else float("nan")

            row = {"force_cutoff": fc, "torque_cutoff": tc, "period": period,
                   "scenario": scenario,
                   "episodes": args.episodes, "success": mean(ours, "success"),
                   "pid_success": mean(pid, "success"),
                   "gust_peak_deviation_m": mean(ours, "gust_peak_deviation_m"),
                   "pid_gust_peak_deviation_m": mean(pid, "gust_peak_deviation_m"),
                   "gust_recovery_time_s": mean(ours, "gust_recovery_time_s"),
                   "steady_state_error_m": mean(ours, "steady_state_error_m"),
                   "p_better_gust": _p_better([r["gust_peak_deviation_m"] for r in ours],
                                              [r["gust_peak_deviation_m"] for r in pid])}
            rows.append(row)
            print(", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                            for k, v in row.items()), flush=True)
    _write(args.out, COLUMNS, rows)
    best = _choose(rows)
    print(f"wrote {args.out}; chosen: force_cutoff={best[0]:g}, torque_cutoff={best[1]:g}, "
          f"period={best[2]}")
    return 0


TEST_COLUMNS = ["policy", "scenario", "episodes", "success", "pid_success",
                "gust_peak_deviation_m", "pid_gust_peak_deviation_m", "gust_recovery_time_s",
                "pid_gust_recovery_time_s", "settle_time_s", "pid_settle_time_s",
                "overshoot_pct", "pid_overshoot_pct", "steady_state_error_m",
                "pid_steady_state_error_m", "p_better_gust"]


def _test(out: Path, episodes: int, seed: int) -> int:
    """The registered gains against the PID on every scenario's test episodes."""
    from baselines import make_policy

    rows = []
    for scenario in SCENARIOS["paper"] + SCENARIOS["physical"]:
        model = NominalModel.from_scenario(scenario)
        pid = _fly(PIDController(model), scenario, episodes, seed)
        for name in ("l1-pid", "l1-pid-physical"):
            ours = _fly(make_policy(name, model), scenario, episodes, seed)
            row: dict[str, object] = {"policy": name, "scenario": scenario,
                                      "episodes": episodes}
            for key in ("success", "gust_peak_deviation_m", "gust_recovery_time_s",
                        "settle_time_s", "overshoot_pct", "steady_state_error_m"):
                for who, runs in (("", ours), ("pid_", pid)):
                    v = np.array([r[key] for r in runs], dtype=float)
                    row[who + key] = float(np.nanmean(v)) if np.isfinite(v).any() else math.nan
            row["p_better_gust"] = _p_better([r["gust_peak_deviation_m"] for r in ours],
                                             [r["gust_peak_deviation_m"] for r in pid])
            rows.append(row)
            print(", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                            for k, v in row.items()), flush=True)
    _write(out, TEST_COLUMNS, rows)
    print(f"wrote {out}")
    return 0


def _write(out: Path, columns: list[str], rows: list[dict[str, object]]) -> None:
    lines = [",".join(columns)] + [",".join(f"{r[c]:.6g}" if isinstance(r[c], float)
                                            else str(r[c]) for c in columns) for r in rows]
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out, "\n".join(lines) + "\n")


def _choose(rows: list[dict[str, object]]) -> tuple[float, float, int]:
    """The grid point :func:`main`'s docstring describes."""
    points: dict[tuple[float, float, int], list[dict[str, object]]] = {}
    for r in rows:
        points.setdefault((r["force_cutoff"], r["torque_cutoff"], r["period"]), []).append(r)

    def key(point):
        rs = points[point]
        ok = all(r["success"] >= r["pid_success"] for r in rs)
        wins = sum(r["p_better_gust"] >= 0.75 for r in rs)
        return (ok, wins, -np.nanmean([r["gust_peak_deviation_m"] for r in rs]))

    return max(points, key=key)


if __name__ == "__main__":
    sys.exit(main())
