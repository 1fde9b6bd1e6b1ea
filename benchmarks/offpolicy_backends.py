"""An off-policy learner's training speed on two backends, sbx (JAX) and
stable-baselines3 / sb3-contrib (PyTorch), at the shipped JAX file's settings on the native
batched env, measured alternately in one run; prints timesteps/s per repeat and the ratio
sbx / PyTorch.

    python benchmarks/offpolicy_backends.py --algo tqc      # tqc_jax.yml against tqc
    python benchmarks/offpolicy_backends.py --algo sac --steps 20000 --repeats 3

Both learners get ``agents/hyperparams/<algo>_jax.yml`` (or ``--hyperparams``) put in the
PyTorch twin's terms by :func:`tuning.torch_twin`. An option the PyTorch learner has
no form of (sbx's layer normalisation or dropout in the critics) is taken out of both, and
the run says so: the pair then differs from the shipped settings by that option alone.

Each model first learns ``--warmup`` timesteps past ``learning_starts`` (sbx compiles its
update on the first call; PyTorch fills its caches), then the timed ``learn`` of
``--steps`` more, so the figure is dominated by the gradient steps. One torch thread
(``torch.set_num_threads(1)``); XLA's CPU client as it comes (its thread flags bound
nothing: ``benchmarks/jax_threads.py``).

The floor, for SAC with two [64, 64] critics and a [64, 64] actor on the 22 observations and
4 actions: one update (actor on the next and the sampled observations, two critics and
their targets, forward and backward) is about 1.05e5 multiply-adds per sample, 2.7e7 FLOPs
for a batch of 128: 0.3-3 ms on one core at 10-100 GFLOP/s. A [128, 128] TQC with 25
quantiles per critic is about 4e5 multiply-adds per sample, 1e8 FLOPs for a batch of 128:
1-10 ms. Small matrices rarely reach the upper end; per-call overhead decides.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from agents.algorithms import ALGORITHMS, algorithm_class, backend_of, torch_twin, twin_on
from agents.backends import JAX, TORCH
from agents.config import load_hyperparams, split_hyperparams
from agents.training import make_vec_env
from agents.zoo_syntax import policy_kwargs_of
from hauq_env import ENV_ID

#: sbx-only policy options, taken out of both learners when set.
JAX_ONLY = JAX.JAX_ONLY


def settings(algo: str, path: Path | None) -> tuple[dict[str, Any], dict[str, Any], list[str]]:
    """(JAX hyperparameters, PyTorch hyperparameters, the options taken out of both)."""
    jax = load_hyperparams(twin_on(algo, JAX), ENV_ID, path)
    pk = policy_kwargs_of(jax)
    dropped = [f"{k}={pk.pop(k)!r}" for k in JAX_ONLY if pk.get(k)]
    for key in JAX_ONLY:
        pk.pop(key, None)
    jax = {**jax, "policy_kwargs": pk}
    _, twin = torch_twin(twin_on(algo, JAX), jax)
    return jax, twin, dropped


def _model(name: str, params: dict[str, Any], seed: int, learning_starts: int) -> Any:
    zoo, kwargs = split_hyperparams(params, backend_of(name))
    kwargs["learning_starts"] = learning_starts
    venv = make_vec_env(int(zoo["n_envs"]), "randomized", seed, dict(zoo["normalize"]))
    return algorithm_class(name)(zoo["policy"], venv, seed=seed, verbose=0, **kwargs)


def _rate(name: str, params: dict[str, Any], seed: int, warmup: int, steps: int,
          learning_starts: int) -> float:
    model = _model(name, params, seed, learning_starts)
    model.learn(learning_starts + warmup)
    t = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - t)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--algo", default="sac",
                   choices=[n for n in ALGORITHMS if twin_on(n, JAX) not in (None, n)])
    p.add_argument("--hyperparams", type=Path, default=None,
                   help="a JAX learner's file (default agents/hyperparams/<algo>_jax.yml)")
    p.add_argument("--steps", type=int, default=8000, help="timed timesteps per repeat")
    p.add_argument("--warmup", type=int, default=2000, help="untimed timesteps of updates")
    p.add_argument("--learning-starts", type=int, default=1000)
    p.add_argument("--repeats", type=int, default=2)
    args = p.parse_args()
    TORCH.set_threads(1)
    jax, twin, dropped = settings(args.algo, args.hyperparams)
    if dropped:
        print(f"taken out of both (no PyTorch form): {', '.join(dropped)}")
    learners = {twin_on(args.algo, JAX): jax, args.algo: twin}
    rates: dict[str, list[float]] = {name: [] for name in learners}
    names = list(learners)
    for rep in range(args.repeats):
        for name in names if rep % 2 == 0 else names[::-1]:
            rate = _rate(name, learners[name], rep, args.warmup, args.steps,
                         args.learning_starts)
            rates[name].append(rate)
            print(f"repeat {rep} {name}: {rate:7.1f} timesteps/s", flush=True)
    for name, values in rates.items():
        print(f"{name}: {min(values):.0f}-{max(values):.0f} timesteps/s")
    ratio = [x / y for x, y in zip(*rates.values(), strict=True)]
    print(f"sbx / PyTorch: {min(ratio):.2f}-{max(ratio):.2f}x (same repeat, same settings)")


if __name__ == "__main__":
    main()
