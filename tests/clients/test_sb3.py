"""stable-baselines3's vector envs of single envs, as docs/integrations.md shows them."""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

from tests.clients.commands import PAGE


def test_subproc_vec_env_equals_dummy_vec_env():
    assert 'make_vec_env("hauq_env:HAUQTakeoff-v0", n_envs=4' in PAGE.read_text()
    kw = {"n_envs": 2, "seed": 0, "env_kwargs": {"scenario": "physical"}}
    sub = make_vec_env("hauq_env:HAUQTakeoff-v0", vec_env_cls=SubprocVecEnv, **kw)
    dummy = make_vec_env("hauq_env:HAUQTakeoff-v0", vec_env_cls=DummyVecEnv, **kw)
    try:
        np.testing.assert_array_equal(sub.reset(), dummy.reset())
        action = np.full((2, 4), 0.2, dtype=np.float32)
        for _ in range(20):
            a, b = sub.step(action), dummy.step(action)
            np.testing.assert_array_equal(a[0], b[0])
            # DummyVecEnv keeps rewards in a float32 buffer, SubprocVecEnv stacks floats
            np.testing.assert_array_equal(a[1].astype(np.float32), b[1])
            np.testing.assert_array_equal(a[2], b[2])
        assert sub.get_attr("unwrapped")[0].sim.scenario.name == "physical"
    finally:
        sub.close()
        dummy.close()
