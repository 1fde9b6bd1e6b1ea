"""Evaluation speed: the batched evaluator (native vector env) against one gym.make env
per episode, the same episodes in the same run.

    python benchmarks/eval_speed.py                      # dob and pid, randomized, 100 episodes
    python benchmarks/eval_speed.py --policy dob pid ppo --episodes 100 --json out.json

Times the full protocol of ``evaluate.py`` (base, gust and quiet runs) with
``engine="single"`` and ``engine="vector"`` for each policy, checks that both give the
same per-episode metrics, and prints the wall times and, last, the ratio single / vector.
Shared machines are noisy: repeat with ``--repeats`` (the best time of each engine is
used).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import torch

from baselines import NominalModel, make_policy
from hauq_env.evaluation import evaluate_policy
from hauq_env.fileio import atomic_write_json
from hauq_env.provenance import manifest

#: The speed-up asked of the batched evaluator.
TARGET = 5.0


def _same(a: list[dict], b: list[dict]) -> bool:
    return all(x.keys() == y.keys() and all(
        x[k] == y[k] or (math.isnan(x[k]) and math.isnan(y[k])) for k in x)
        for x, y in zip(a, b, strict=True))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--policy", nargs="+", default=["dob", "pid"])
    p.add_argument("--scenario", default="randomized")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--json", default=None, help="also write the figures here")
    a = p.parse_args(argv)
    if a.episodes < 1 or a.repeats < 1:
        p.error("--episodes and --repeats must be >= 1")
    torch.set_num_threads(1)
    model = NominalModel.from_scenario(a.scenario)
    policies = {name: make_policy(name, model) for name in a.policy}
    evaluate_policy(policies[a.policy[0]], a.scenario, 2, a.seed)  # compile, warm caches
    best = {"single": math.inf, "vector": math.inf}
    rows: dict[str, dict[str, list]] = {"single": {}, "vector": {}}
    for _ in range(a.repeats):
        for engine in ("single", "vector"):
            t0 = time.perf_counter()
            for name, policy in policies.items():
                rows[engine][name], _ = evaluate_policy(policy, a.scenario, a.episodes,
                                                        a.seed, engine=engine)
            best[engine] = min(best[engine], time.perf_counter() - t0)
    same = all(_same(rows["single"][n], rows["vector"][n]) for n in policies)
    ratio = best["single"] / best["vector"]
    runs = len(policies) * a.episodes * 3
    print(f"{', '.join(policies)} on {a.scenario}, {a.episodes} episodes x 3 runs each "
          f"({runs} episode runs)")
    print(f"single envs   {best['single']:7.2f} s")
    print(f"vector env    {best['vector']:7.2f} s")
    print(f"same per-episode metrics: {same}")
    print(f"speed-up single / vector: {ratio:.2f}x (target {TARGET:g}x)")
    if a.json:
        atomic_write_json(a.json, manifest(
            ["benchmarks/eval_speed.py", *(argv if argv is not None else sys.argv[1:])],
            policies=a.policy, scenario=a.scenario, episodes=a.episodes,
            single_s=best["single"], vector_s=best["vector"], speedup=ratio, target=TARGET,
            same_metrics=same))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
