"""What thread settings buy a JAX learner: training timesteps/s with XLA's defaults (its
thread pool sized to the cores), with XLA's thread flags (``--xla_cpu_multi_thread_eigen=
false intra_op_parallelism_threads=1``) and with the process pinned to one core (CPU
affinity, ``os.sched_setaffinity``), for one training process alone and for two side by
side (as a sweep runs two trials on two cores; pinned: one core each), in the same run,
alternating. Each process also reports its CPU time over its wall time: the cores it used.

    python benchmarks/jax_threads.py                       # sac_jax, shipped file
    python benchmarks/jax_threads.py --algo crossq_jax --steps 4000

Each measurement is a fresh process (XLA reads its flags when it starts): the shipped
hyperparameters, ``learning_starts`` timesteps of random actions, a warm-up ``learn`` (XLA
compiles there), then ``--steps`` timed timesteps. Prints each process's rate and, per
setting, the mean over repeats of one process and of the two processes' sum.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = """
import json, os, sys, time
if int(sys.argv[5]) >= 0:
    os.sched_setaffinity(0, {int(sys.argv[5])})
import torch
torch.set_num_threads(1)
from agents.algorithms import algorithm_class, backend_of
from agents.config import load_hyperparams, split_hyperparams
from agents.training import make_vec_env
from hauq_env import ENV_ID
algo, steps, starts, warmup = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
zoo, kwargs = split_hyperparams(load_hyperparams(algo, ENV_ID), backend_of(algo))
kwargs["learning_starts"] = starts
venv = make_vec_env(int(zoo["n_envs"]), "randomized", 0, dict(zoo["normalize"]))
model = algorithm_class(algo)(zoo["policy"], venv, seed=0, verbose=0, **kwargs)
model.learn(starts + warmup)
t, c = time.perf_counter(), time.process_time()
model.learn(steps, reset_num_timesteps=False)
wall = time.perf_counter() - t
print(json.dumps({"rate": steps / wall, "cores": (time.process_time() - c) / wall}))
"""

#: Setting -> (XLA_FLAGS, pinned to a core).
SETTINGS = {
    "XLA defaults": ("", False),
    "XLA thread flags": ("--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1",
                         False),
    "pinned to one core": ("", True),
}


def _spawn(args: argparse.Namespace, setting: str, core: int) -> subprocess.Popen:
    flags, pinned = SETTINGS[setting]
    env = {**os.environ, "JAX_PLATFORMS": "cpu", "XLA_FLAGS": flags}
    return subprocess.Popen([sys.executable, "-c", CHILD, args.algo, str(args.steps),
                             str(args.learning_starts), str(args.warmup),
                             str(core if pinned else -1)], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, text=True)


def _rates(procs: list[subprocess.Popen]) -> list[tuple[float, float]]:
    out = []
    for p in procs:
        stdout, _ = p.communicate()
        if p.returncode != 0:
            raise SystemExit(f"a measuring process failed (exit {p.returncode})")
        row = json.loads(stdout.strip().splitlines()[-1])
        out.append((row["rate"], row["cores"]))
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--algo", default="sac_jax")
    p.add_argument("--steps", type=int, default=8000, help="timed timesteps per process")
    p.add_argument("--warmup", type=int, default=2000, help="untimed timesteps of updates")
    p.add_argument("--learning-starts", type=int, default=1000)
    p.add_argument("--repeats", type=int, default=2)
    args = p.parse_args()
    names = list(SETTINGS)
    alone: dict[str, list[float]] = {n: [] for n in names}
    pair: dict[str, list[float]] = {n: [] for n in names}
    for rep in range(args.repeats):
        for name in names if rep % 2 == 0 else names[::-1]:
            ((rate, cores),) = _rates([_spawn(args, name, 0)])
            alone[name].append(rate)
            print(f"repeat {rep} {name}, one process: {rate:7.1f} timesteps/s "
                  f"({cores:.2f} cores)", flush=True)
            two = _rates([_spawn(args, name, core) for core in (0, 1)])
            pair[name].append(sum(r for r, _ in two))
            print(f"repeat {rep} {name}, two processes: " + " + ".join(
                f"{r:7.1f} ({c:.2f} cores)" for r, c in two) + " timesteps/s", flush=True)
    ref = names[0]
    for name in names:
        a, p2 = sum(alone[name]) / len(alone[name]), sum(pair[name]) / len(pair[name])
        print(f"{name}: one process {a:.0f} timesteps/s ({sum(alone[name]) / sum(alone[ref]):.2f}x "
              f"{ref}), two processes {p2:.0f} in all ({sum(pair[name]) / sum(pair[ref]):.2f}x)")


if __name__ == "__main__":
    main()
