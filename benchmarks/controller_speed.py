"""Cost of the reference controllers and of a full evaluation, against ``env.step``
measured in the same run.

    python benchmarks/controller_speed.py            # predict cost + evaluate wall time
    python benchmarks/controller_speed.py --skip-evaluate

Prints the mean cost of one ``predict`` call (µs) of each controller for a single
observation and a batch of 100, against a single env step measured in the same
run, then times ``python evaluate.py --policy dob pid --episodes 100
--scenario randomized --no-plots`` as a subprocess (target: under a minute).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import hauq_env
from baselines import NominalModel, make_policy

ROOT = Path(__file__).resolve().parents[1]


def _per_call(fn, seconds: float) -> float:
    fn()
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(20):
            fn()
        n += 20
    return (time.perf_counter() - t0) / n * 1e6


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=1.0)
    p.add_argument("--skip-evaluate", action="store_true")
    args = p.parse_args()
    env = gym.make(hauq_env.ENV_ID, scenario="randomized")
    obs, _ = env.reset(seed=0)
    model = NominalModel.from_env(env)
    a0 = np.zeros(4, dtype=np.float32)
    step_us = _per_call(lambda: env.step(a0), args.seconds)
    print(f"{'call':<28} {'µs/call':>9} {'µs/env':>9} {'x env step':>11}")
    print(f"{'env.step (reference)':<28} {step_us:>9.1f} {step_us:>9.1f} {1.0:>11.2f}")
    batch = np.repeat(obs[None], 100, axis=0)
    for name in ("dob", "pid"):
        policy = make_policy(name, model)
        for label, o in (("1", obs), ("100", batch)):
            policy.reset()
            n = 1 if o.ndim == 1 else len(o)
            us = _per_call(lambda policy=policy, o=o: policy.predict(o), args.seconds)
            print(f"{name + ' predict, batch ' + label:<28} {us:>9.1f} {us / n:>9.2f} "
                  f"{us / step_us:>11.2f}")
    if args.skip_evaluate:
        return
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, str(ROOT / "evaluate.py"), "--policy", "dob", "pid",
               "--episodes", "100", "--scenario", "randomized", "--no-plots", "--no-progress",
               "--out", tmp]
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
        wall = time.perf_counter() - t0
    print(f"evaluate.py --policy dob pid --episodes 100 (3 runs each): {wall:.1f} s wall "
          "(target < 60 s)")


if __name__ == "__main__":
    main()
