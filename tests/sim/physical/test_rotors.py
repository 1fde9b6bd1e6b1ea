"""The rotors: first-order lag, thrust lost under water."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np

from hauq_env.sim import physical
from hauq_env.sim.termination import code_of
from tests.sim.physical.common import _episode, _noise


def test_motor_lag_is_first_order_with_its_time_constants():
    theta, state = _episode(motor_time_constant_up=0.02, motor_time_constant_down=0.05)
    x = state.copy()
    x[0, physical.POS] = (0.0, 0.0, 50.0)
    f = np.full((1, 4), 30.0)
    x = physical.integrate(np.zeros(1), x, f, theta, _noise(), 0.001, 20)
    np.testing.assert_allclose(x[0, physical.ROTORS], 30.0 * (1 - math.exp(-1.0)), rtol=1e-6)
    x = physical.integrate(np.zeros(1), x, np.zeros((1, 4)), theta, _noise(), 0.001, 50)
    np.testing.assert_allclose(x[0, physical.ROTORS], 30.0 * (1 - math.exp(-1.0)) *
                               math.exp(-1.0), rtol=1e-6)


def test_rotor_under_water_loses_thrust_and_ends_the_episode():
    env = gym.make("HAUQTakeoff-v0", scenario="physical-calm", start_position=(0, 0, -1.0))
    env.reset(seed=0)
    steps = 0
    while True:
        _, _, term, trunc, info = env.step(np.full(4, 0.5, dtype=np.float32))
        steps += 1
        if term or trunc:
            break
    assert term and info["termination"] == code_of("rotor_immersed")
    assert steps == 11  # immersed for more than 0.1 s
    assert info["position"][2] < -0.9  # with no thrust it did not climb
