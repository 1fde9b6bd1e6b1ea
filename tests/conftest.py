"""Shared helpers for the test suite."""

from __future__ import annotations

import numpy as np
import pytest

import hauq_env
from hauq_env.params import VehicleParams
from hauq_env.scenarios import make_scenario, sample_episodes
from hauq_env.sim import paper

SCENARIO_NAMES = sorted(hauq_env.SCENARIOS)


def pytest_configure(config) -> None:
    config.addinivalue_line(
        "markers", "jax: imports JAX into the test process; such tests run last, since JAX "
        "is multithreaded and a later test's fork of the process would warn of (and risk) a "
        "deadlock")


def pytest_sessionstart(session) -> None:
    """Compile both models' numba kernels before any test runs, one process per model.

    In the controlling process only (pytest-xdist starts its workers after this hook):
    on an empty cache (a fresh clone) every worker, and every ``train.py`` or ``sweep.py``
    a test starts, would otherwise compile the same kernels at once. A warm cache costs
    a few seconds; a failure here is left to the tests to show."""
    if hasattr(session.config, "workerinput"):
        return
    from hauq_env.envs.warm import warm_in_processes

    warm_in_processes(["paper", "physical"])


def pytest_collection_modifyitems(session, config, items) -> None:
    """Run the tests marked ``jax`` after every other test, each group in its own order.

    Under pytest-xdist (``-n``, ``--dist load``: the project's default) the order holds in
    every worker too: the scheduler hands tests out from the front of this collection
    order, and a worker runs them in the order it received them, so no worker gets a test
    not marked ``jax`` after one marked ``jax``. :func:`pytest_runtest_setup` checks it in
    each process."""
    items[:] = ([i for i in items if i.get_closest_marker("jax") is None]
                + [i for i in items if i.get_closest_marker("jax") is not None])


_previous: list[str] = []


def pytest_runtest_setup(item) -> None:
    """Keep the order's promise: before a test not marked ``jax``, JAX is not loaded."""
    import sys

    if item.get_closest_marker("jax") is None and "jax" in sys.modules:
        before = _previous[-1] if _previous else "collection"
        pytest.fail(f"JAX is loaded in the test process before {item.nodeid}: "
                    f"{before} (or an import at collection) loaded it without the jax mark",
                    pytrace=False)
    _previous[:] = [item.nodeid]


def draw_theta(scenario: str = "paper", n: int = 1, seed: int = 0, **overrides) -> tuple:
    """(theta, state, target) for ``n`` episodes of a scenario."""
    rngs = [np.random.default_rng([seed, i]) for i in range(n)]
    draw = sample_episodes(make_scenario(scenario, **overrides), VehicleParams(), rngs)
    return draw.theta, draw.state, draw.target


QUIET = {
    "force_noise_std": 0.0,
    "rate_noise_std": 0.0,
}


@pytest.fixture
def quiet_paper_theta():
    """Paper scenario with its noise off: a deterministic model for reference checks."""
    return draw_theta("paper", **QUIET)


def zero_noise(n: int = 1) -> np.ndarray:
    return np.zeros((n, paper.NOISE_DIM))
