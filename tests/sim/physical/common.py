"""What the physical mode's tests share: the parameter slices, the hull, an episode's draw."""

from __future__ import annotations

import numpy as np

from hauq_env.scenarios import make_scenario
from hauq_env.scenarios.physical import PHYSICAL_VEHICLE
from hauq_env.sim import physical
from hauq_env.sim.physical.params import HullParams
from hauq_env.sim.rotations import quat_from_euler

__all__ = ["SL", "HULL", "RHO", "G", "_episode", "_noise", "_deep"]

SL = physical.PARAM_SLICES
HULL = HullParams()
RHO, G = 1000.0, 9.81



def _episode(scenario: str = "physical-calm", seed: int = 0, **overrides):
    """(theta, state) of one episode (n = 1)."""
    cfg = make_scenario(scenario, **overrides)
    draw = cfg.sample(PHYSICAL_VEHICLE, [np.random.default_rng(seed)])
    return draw.theta, draw.state


def _noise(n: int = 1) -> np.ndarray:
    return np.zeros((n, physical.NOISE_DIM))


def _deep(theta, state, z=-3.0, attitude=(0.0, 0.0, 0.0)):
    x = state.copy()
    x[0, physical.POS] = (0.0, 0.0, z)
    x[0, physical.QUAT] = quat_from_euler(np.array([attitude]))[0]
    return x
