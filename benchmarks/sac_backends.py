"""SAC's training speed on two backends: stable-baselines3 (PyTorch) and sbx (JAX), with
the shipped ``sac.yml`` settings on the native batched env, measured alternately in one
run; prints timesteps/s per repeat and the ratio sbx / SB3.

    python benchmarks/sac_backends.py                 # about five minutes
    python benchmarks/sac_backends.py --steps 20000 --repeats 3

Each model first learns ``--warmup`` timesteps past ``learning_starts`` (sbx compiles its
update on the first call; SB3 fills its caches), then the timed ``learn`` of ``--steps``
more: one gradient step of batch 512 per env step of 4 envs, so the figure is dominated by
the updates. One torch thread (``torch.set_num_threads(1)``); XLA's CPU client as it comes
(its thread flags bound nothing: ``benchmarks/jax_threads.py``).
The floor: one update (actor on the next and the sampled observations, two critics and
their targets, forward and backward) is about 1.05e5 multiply-adds per sample (actor
22-64-64-8: 6.0e3; critic 26-64-64-1: 5.8e3), 1.1e8 FLOPs for a batch of 512: 1-10 ms on
one core at 10-100 GFLOP/s, so 100-1000 updates/s, i.e. 400-4000 timesteps/s with
4 envs a step. Small matrices rarely reach the upper end; per-call overhead decides.
"""

from __future__ import annotations

import argparse
import time

import torch

from agents.config import load_hyperparams, split_hyperparams
from agents.training import make_vec_env
from hauq_env import ENV_ID


def _model(backend: str, seed: int, learning_starts: int):
    params = load_hyperparams("sac", ENV_ID)
    zoo, kwargs = split_hyperparams(params)
    kwargs["learning_starts"] = learning_starts
    venv = make_vec_env(int(zoo["n_envs"]), "randomized", seed, dict(zoo["normalize"]))
    if backend == "sb3":
        from stable_baselines3 import SAC
    else:
        from sbx import SAC
        pk = dict(kwargs.get("policy_kwargs", {}))
        pk.pop("activation_fn", None)  # a torch class; sbx's default is ReLU, as sac.yml's
        kwargs["policy_kwargs"] = pk
    return SAC(zoo["policy"], venv, seed=seed, verbose=0, **kwargs)


def _rate(backend: str, seed: int, warmup: int, steps: int, learning_starts: int) -> float:
    model = _model(backend, seed, learning_starts)
    model.learn(learning_starts + warmup)
    t = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - t)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--steps", type=int, default=8000, help="timed timesteps per repeat")
    p.add_argument("--warmup", type=int, default=2000, help="untimed timesteps of updates")
    p.add_argument("--learning-starts", type=int, default=1000)
    p.add_argument("--repeats", type=int, default=2)
    args = p.parse_args()
    torch.set_num_threads(1)
    rates: dict[str, list[float]] = {"sb3": [], "sbx": []}
    for rep in range(args.repeats):
        for backend in ("sb3", "sbx") if rep % 2 == 0 else ("sbx", "sb3"):
            rate = _rate(backend, rep, args.warmup, args.steps, args.learning_starts)
            rates[backend].append(rate)
            print(f"repeat {rep} {backend}: {rate:7.1f} timesteps/s", flush=True)
    for backend, values in rates.items():
        print(f"{backend}: {min(values):.0f}-{max(values):.0f} timesteps/s")
    ratio = [x / y for x, y in zip(rates["sbx"], rates["sb3"], strict=True)]
    print(f"sbx / SB3: {min(ratio):.2f}-{max(ratio):.2f}x (same repeat, same settings)")


if __name__ == "__main__":
    main()
