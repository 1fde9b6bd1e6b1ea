"""Sensor noise: on the observation only."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest


def test_sensor_noise_is_on_the_observation_only():
    env = gym.make("HAUQTakeoff-v0", scenario="physical")
    exact = gym.make("HAUQTakeoff-v0", scenario="physical", position_noise_std=0.0,
                     velocity_noise_std=0.0, attitude_noise_std=0.0, rate_noise_std=0.0)
    errs = []
    for seed in range(3):
        o1, i1 = env.reset(seed=seed)
        o2, i2 = exact.reset(seed=seed)
        np.testing.assert_array_equal(i1["position"], i2["position"])
        for _ in range(50):
            a = np.full(4, 0.05, dtype=np.float32)
            o1, _, _, _, i1 = env.step(a)
            o2, _, _, _, i2 = exact.step(a)
            np.testing.assert_array_equal(i1["position"], i2["position"])  # physics unchanged
            errs.append(o1 - o2)
            rot = o1[6:15].reshape(3, 3)
            np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-6)  # still a rotation
    errs = np.array(errs)
    assert errs[:, :3].std() == pytest.approx(1e-3, rel=0.15)
    assert errs[:, 3:6].std() == pytest.approx(0.02, rel=0.15)
    assert errs[:, 15:18].std() == pytest.approx(3.4e-3, rel=0.15)
