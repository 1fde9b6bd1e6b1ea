"""Env throughput against gymnasium's Pendulum-v1, measured in the same run.

    python benchmarks/env_throughput.py                 # table + ratios
    python benchmarks/env_throughput.py --json out.json # also machine-readable
    python benchmarks/env_throughput.py --no-jit        # also time the same code without numba

Measures env-steps/s with constant actions (resets included) of
``gym.make("HAUQTakeoff-v0")`` (all default wrappers), of the native vector env
at N = 1, 64, 1024, and of ``gym.make("Pendulum-v1")``, then prints each rate as
a ratio of Pendulum's. The physical mode is measured at N = 256 (``physical``,
calm water, and ``physical-sea-state-2``, 40 wave components) against the paper
mode (``randomized``) at the same N, in the same run. Shared machines are noisy:
compare ratios, not absolute rates, and repeat with ``--repeats``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

import gymnasium as gym
import numpy as np

import hauq_env  # noqa: F401
from hauq_env.fileio import atomic_write_json

#: Targets as ratios of Pendulum-v1's rate.
TARGETS = {"single": 0.5, "vector-1024": 8.0}
#: Physical-mode vector envs at N = 256 against the paper mode's at N = 256.
PHYSICAL_TARGETS = {"physical-256": 0.4, "sea-state-2-256": 0.2}


def single_rate(env_id: str, seconds: float, **kwargs) -> float:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    for _ in range(200):  # warm-up (compilation, caches)
        _, _, term, trunc, _ = env.step(action)
        if term or trunc:
            env.reset()
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(500):
            _, _, term, trunc, _ = env.step(action)
            if term or trunc:
                env.reset()
        n += 500
        elapsed = time.perf_counter() - t0
        if elapsed > seconds:
            return n / elapsed


def vector_rate(num_envs: int, seconds: float, scenario: str = "randomized") -> float:
    envs = gym.make_vec("HAUQTakeoff-v0", num_envs=num_envs,
                        vectorization_mode="vector_entry_point", scenario=scenario)
    envs.reset(seed=0)
    action = np.zeros((num_envs, 4), dtype=np.float32)  # autoreset covers the resets
    for _ in range(20):
        envs.step(action)
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(20):
            envs.step(action)
        n += 20 * num_envs
        elapsed = time.perf_counter() - t0
        if elapsed > seconds:
            return n / elapsed


def no_jit_rate(steps: int) -> float:
    """Single-env rate with numba disabled (same code, plain Python), in a subprocess."""
    code = (
        "import time, numpy as np, gymnasium as gym, hauq_env\n"
        "e = gym.make('HAUQTakeoff-v0'); e.reset(seed=0); a = np.zeros(4, np.float32)\n"
        f"t = time.perf_counter()\nfor _ in range({steps}):\n"
        "    _, _, te, tr, _ = e.step(a)\n    if te or tr:\n        e.reset()\n"
        f"print({steps} / (time.perf_counter() - t))\n"
    )
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=2.0, help="time per measurement [s]")
    parser.add_argument("--repeats", type=int, default=1,
                        help="rounds over all cases (medians of rates and of per-round ratios)")
    parser.add_argument("--json", type=str, default=None, help="write results to this file")
    parser.add_argument("--no-jit", action="store_true",
                        help="also time the single env with NUMBA_DISABLE_JIT=1")
    args = parser.parse_args()
    if args.seconds <= 0 or args.repeats < 1:
        parser.error(f"--seconds must be > 0 and --repeats >= 1 "
                     f"(got {args.seconds}, {args.repeats})")

    cases = {
        "Pendulum-v1": lambda: single_rate("Pendulum-v1", args.seconds),
        "single": lambda: single_rate("HAUQTakeoff-v0", args.seconds),
        "vector-1": lambda: vector_rate(1, args.seconds),
        "vector-64": lambda: vector_rate(64, args.seconds),
        "vector-1024": lambda: vector_rate(1024, args.seconds),
        "paper-256": lambda: vector_rate(256, args.seconds),
        "physical-256": lambda: vector_rate(256, args.seconds, "physical"),
        "sea-state-2-256": lambda: vector_rate(256, args.seconds, "physical-sea-state-2"),
    }
    # Round-robin: every round measures each case once, and each ratio is the median of
    # its per-round ratios, so a slow spell of a shared machine hits both sides of a ratio.
    rounds = [{name: fn() for name, fn in cases.items()} for _ in range(args.repeats)]
    if args.no_jit:
        for r in rounds:
            r["single-no-jit"] = no_jit_rate(300)

    def median(values) -> float:
        return float(np.median(list(values)))

    rates = {name: median(r[name] for r in rounds) for name in rounds[0]}
    ratios = {name: median(r[name] / r["Pendulum-v1"] for r in rounds) for name in rates}
    physical = {k: median(r[k] / r["paper-256"] for r in rounds) for k in PHYSICAL_TARGETS}
    print(f"{'case':<16} {'env-steps/s':>12} {'x Pendulum':>11} {'target':>8}")
    for name, rate in rates.items():
        target = TARGETS.get(name)
        mark = "" if target is None else f">= {target:g}"
        print(f"{name:<16} {rate:>12,.0f} {ratios[name]:>11.2f} {mark:>8}")
    for name, target in PHYSICAL_TARGETS.items():
        print(f"{name} / paper-256: {physical[name]:.2f} (target >= {target:g})")
    if "single-no-jit" in rates:
        speedup = median(r["single"] / r["single-no-jit"] for r in rounds)
        print(f"numba speed-up of the single env: {speedup:.0f}x")
    if args.json:
        atomic_write_json(args.json, {"rates": rates, "ratios": ratios,
                                      "physical_over_paper": physical,
                                      "targets": {**TARGETS, **PHYSICAL_TARGETS},
                                      "repeats": args.repeats},
                          indent=2)


if __name__ == "__main__":
    main()
