"""Compiling the env's numba kernels before the processes that use them start.

numba keeps every compiled kernel in its on-disk cache (``cache=True``), but processes that
start together on an empty cache each compile their own copy, a minute or more of CPU time
each, against seconds to load both from the cache (docs/performance.md has the figures). A
sweep's driver, a study run on Ray and the test suite's controller compile them once,
before their workers start.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterable

__all__ = ["warm_kernels", "warm_in_processes"]


def warm_kernels(scenarios: Iterable[str]) -> None:
    """Compile (or load) every numba kernel that envs of ``scenarios`` use, in this process.

    Args:
        scenarios: Registered scenario names; a mixture stands for its scenarios.
    """
    import gymnasium as gym
    import numpy as np

    import hauq_env
    from hauq_env.scenarios import mixture_of

    names = {name for s in scenarios for name in (mixture_of(s) or (s,))}
    for scenario in sorted(names):
        for n in (1, 64):  # the serial and the threaded integrator
            envs = gym.make_vec(hauq_env.ENV_ID, num_envs=n,
                                vectorization_mode="vector_entry_point", scenario=scenario)
            envs.reset(seed=0)
            envs.step(np.zeros((n, 4), dtype=np.float32))
            envs.close()


def warm_in_processes(scenarios: Iterable[str]) -> list[int]:
    """:func:`warm_kernels` for each scenario in a process of its own, all at once, so the
    models' kernels compile side by side on the machine's cores.

    Returns:
        Each process's exit code, in the order of ``scenarios`` (0: compiled or loaded).
    """
    procs = [subprocess.Popen(
        [sys.executable, "-c",
         f"from hauq_env.envs.warm import warm_kernels; warm_kernels([{s!r}])"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for s in scenarios]
    return [p.wait() for p in procs]
