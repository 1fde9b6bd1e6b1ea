"""What a sweep costs: measured time per trial and evaluation, and how it spreads over CPUs.

    python benchmarks/sweep_cost.py results/standard
    python benchmarks/sweep_cost.py results/standard --cpus 1 2 4 8 16 64 --json cost.json

Reads a sweep folder (its finished trials' ``evaluations.csv`` and ``trial.json``, its
evaluations' ``result.json``) and prints, per group of trials (algorithm, variant, training
scenario): how many are done, the mean training wall time and timesteps per second, and
the CPU counts of the Ray instances they ran on (``cluster_cpus``; ``?`` for records that
predate that field). Tasks not yet done are costed from the finished tasks of their kind:
a trial at the mean time of its group's, else at its own timesteps over its algorithm's
mean timesteps per second (any variant or scenario), else ``--assume ALGO=SECONDS``;
evaluations at the mean of those of trained models or of controllers.

The projection replays the runner's order on N one-CPU workers with those durations
(controllers' evaluations and every trial queued at the start in the suite's order, a
trial's evaluations queued when it ends; each task goes to the first free worker). It
assumes a task takes as long on any of N CPUs as it took where it was measured, which
holds only while the tasks do not compete for memory bandwidth or a shared file system:
figures beyond the CPUs it was measured on are estimates on paper. The model is
``sweeps/cost.py``, which also gives ``sweep.py status`` its time left.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path
from typing import Any

from hauq_env.fileio import atomic_write_json
from hauq_env.provenance import manifest
from sweeps.cost import makespan, measure
from sweeps.layout import RESOLVED


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out", type=Path, help="a sweep folder")
    p.add_argument("--cpus", type=int, nargs="+", default=[1, 2, 4, 8, 16, 32, 64])
    p.add_argument("--assume", nargs="+", default=[], metavar="ALGO=SECONDS",
                   help="training time of a trial of an algorithm none of whose trials is "
                        "done yet")
    p.add_argument("--json", type=Path, default=None, help="write the figures here too")
    args = p.parse_args(argv)
    assume = {}
    for item in args.assume:
        algo, _, value = item.partition("=")
        try:
            assume[algo] = float(value)
        except ValueError:
            p.error(f"--assume {item!r}: give ALGO=SECONDS, e.g. crossq=2100")
        if not assume[algo] > 0:
            p.error(f"--assume {item!r}: the seconds must be > 0")
    if not (args.out / RESOLVED).is_file():
        p.error(f"{args.out} holds no sweep (suite.resolved.json missing)")
    if any(n < 1 for n in args.cpus):
        p.error(f"--cpus={args.cpus} must all be >= 1")
    cost = measure(args.out, assume)
    missing = sorted({t["algo"] for t in cost["trials"].values() if t["seconds"] is None})
    if missing:
        p.error(f"{args.out}: no finished trial of {', '.join(missing)} to cost the others "
                "by; give --assume ALGO=SECONDS")
    if any(e["seconds"] is None for e in cost["evaluations"].values()):
        p.error(f"{args.out}: no finished evaluation of each kind to cost the others by")

    print(f"sweep {cost['suite']!r} in {args.out}")
    print(f"{'group':<30} {'done':>7} {'mean s':>8} {'timesteps/s':>12}  cluster CPUs")
    groups: dict[str, list[dict[str, Any]]] = {}
    for t in cost["trials"].values():
        groups.setdefault(t["group"], []).append(t)
    rows = []
    for g, ts in groups.items():
        done = [t for t in ts if not t["estimated"]]
        if not done:
            rows.append({"group": g, "trials": len(ts), "done": 0,
                         "mean_seconds": ts[0]["seconds"], "estimated_from": ts[0]["estimated"]})
            print(f"{g:<30} {0:>3}/{len(ts):<3} {ts[0]['seconds']:>8.0f} {'':>12}  "
                  f"(estimated from {ts[0]['estimated']})")
            continue
        rate = statistics.fmean(t["timesteps"] / t["seconds"] for t in done)
        cpus = sorted({str(t["cluster_cpus"] or "?") for t in done})
        rows.append({"group": g, "trials": len(ts), "done": len(done),
                     "mean_seconds": statistics.fmean(t["seconds"] for t in done),
                     "timesteps_per_s": rate, "cluster_cpus": cpus})
        print(f"{g:<30} {len(done):>3}/{len(ts):<3} {rows[-1]['mean_seconds']:>8.0f} "
              f"{rate:>12.0f}  {','.join(cpus)}")
    for kind in ("model", "controller"):
        es = [e for e in cost["evaluations"].values() if e["kind"] == kind]
        done = [e for e in es if not e["estimated"]]
        if es:
            print(f"{'evaluations of ' + kind + 's':<30} {len(done):>3}/{len(es):<3} "
                  f"{statistics.fmean(e['seconds'] for e in done):>8.1f}")
    trial_s = sum(t["seconds"] for t in cost["trials"].values())
    eval_s = sum(e["seconds"] for e in cost["evaluations"].values())
    estimated = sum(t["seconds"] for t in cost["trials"].values() if t["estimated"]) + sum(
        e["seconds"] for e in cost["evaluations"].values() if e["estimated"])
    print(f"total: {len(cost['trials'])} trials {trial_s / 3600:.2f} CPU-h + "
          f"{len(cost['evaluations'])} evaluations {eval_s / 3600:.2f} CPU-h "
          f"({estimated / 3600:.2f} CPU-h of it estimated from finished tasks)")
    spans = {n: makespan(cost, n) for n in args.cpus}
    longest = max(t["seconds"] for t in cost["trials"].values())
    print(f"{'CPUs':>5} {'wall s':>9} {'wall h':>7} {'speed-up':>9}   (longest trial "
          f"{longest:.0f} s)")
    for n, span in spans.items():
        print(f"{n:>5} {span:>9.0f} {span / 3600:>7.2f} {spans[args.cpus[0]] / span:>9.2f}")
    if args.json:
        atomic_write_json(args.json, manifest(
            ["benchmarks/sweep_cost.py", *(argv if argv is not None else sys.argv[1:])],
            suite=cost["suite"], groups=rows, trial_cpu_seconds=trial_s,
            evaluation_cpu_seconds=eval_s, estimated_cpu_seconds=estimated,
            longest_trial_s=longest, makespan_s={str(n): s for n, s in spans.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
