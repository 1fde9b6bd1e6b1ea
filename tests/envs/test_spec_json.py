"""An env spec survives ``EnvSpec.to_json`` / ``from_json`` (Gymnasium's way to save and
share an env's construction), also with a scenario config object: the same config, the
same trajectory."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.envs.registration import EnvSpec

from hauq_env import ENV_ID
from hauq_env.scenarios import SCENARIOS, make_scenario
from hauq_env.scenarios.distributions import PerEnv, Uniform, UnitVector
from hauq_env.scenarios.registry import config_from_fields


def _same_trajectory(a: gym.Env, b: gym.Env, steps: int = 40) -> bool:
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    same = np.array_equal(oa, ob)
    action = np.array([0.4, 0.2, 0.4, 0.2], dtype=np.float32)
    for _ in range(steps):
        ra, rb = a.step(action), b.step(action)
        same &= np.array_equal(ra[0], rb[0]) and ra[1] == rb[1]
    return bool(same)


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_a_spec_with_a_config_object_round_trips(name):
    config = make_scenario(name)
    env = gym.make(ENV_ID, scenario=config)
    again = gym.make(EnvSpec.from_json(env.spec.to_json()))
    assert again.unwrapped.sim.scenario == config
    assert _same_trajectory(env, again)


def test_every_kind_of_field_value_round_trips():
    """Log-uniform (not taken for uniform), uniform vectors, unit vectors, per-env
    values, fixed tuples and the physical hull, as asdict writes them."""
    import dataclasses

    paper = make_scenario("randomized", wave_amplitude=(0.5, 1.0),
                          gust_force_direction=UnitVector(0.2), target=(0.0, 0.1, 0.6))
    physical = make_scenario("physical-gusty", fill_fraction=Uniform(0.8, 0.9),
                             start_position=((-0.1, -0.1, -0.6), (0.1, 0.1, -0.4)))
    assert type(paper.drain_base).__name__ == "LogUniform"
    for config in (paper, physical):
        assert config_from_fields(dataclasses.asdict(config)) == config
    per_env = make_scenario("nominal", wave_amplitude=PerEnv((0.0, 1.0)))
    assert config_from_fields(dataclasses.asdict(per_env)) == per_env


def test_fields_of_no_config_are_refused_with_one_line():
    with pytest.raises(ValueError, match="not the fields of a scenario config"):
        make_scenario({"name": "x", "water_mass0": 1.0})
    with pytest.raises(ValueError, match="unknown scenario"):
        make_scenario(3)
