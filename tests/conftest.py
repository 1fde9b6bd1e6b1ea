"""Shared helpers for the test suite."""

from __future__ import annotations

import numpy as np
import pytest

import hauq_env
from hauq_env.params import VehicleParams
from hauq_env.scenarios import make_scenario, sample_episodes
from hauq_env.sim import paper

SCENARIO_NAMES = sorted(hauq_env.SCENARIOS)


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
