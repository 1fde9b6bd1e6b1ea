"""Scenario configs and distributions: every invalid field named with its value and range,
overrides coerced to distributions, the registered names."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from hauq_env.scenarios import (
    SCENARIOS,
    LogUniform,
    PaperScenarioConfig,
    Uniform,
    UniformVector,
    UnitVector,
    make_scenario,
)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"drain_base": 1.0}, r"drain_base=1\.0 is outside the allowed range \(0, 1\)"),
        ({"drain_base": 0.0}, r"drain_base=0\.0 .*\(0, 1\)"),
        ({"drain_base": LogUniform(0.001, 1.5)}, r"drain_base=1\.5 .*\(0, 1\)"),
        ({"water_mass0": -1.0}, r"water_mass0=-1\.0"),
        ({"wave_amplitude": Uniform(-1.0, 1.0)}, r"wave_amplitude=-1\.0"),
        ({"force_noise_std": -0.1}, r"force_noise_std=-0\.1"),
        ({"gust_frequency": math.inf}, r"gust_frequency=inf must be finite"),
        ({"target": (0.0, 0.0)}, r"target=.*3 entries"),
        ({"start_position": (0.0, math.nan, 0.0)}, r"start_position=.*finite"),
        ({"start_position": UnitVector()}, r"start_position=.*only for directions"),
        ({"water_mass0": "lots"}, r"water_mass0='lots' must be a number"),
    ],
)
def test_scenario_config_invalid(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        PaperScenarioConfig(**kwargs)


@pytest.mark.parametrize(
    ("factory", "pattern"),
    [
        (lambda: Uniform(1.0, 0.0), r"Uniform\.high=0\.0 .*\[1, inf\)"),
        (lambda: LogUniform(0.0, 1.0), r"LogUniform\.low=0\.0 .*\(0, inf\)"),
        (lambda: UniformVector((0, 0, 1), (0, 0, 0)), r"UniformVector\.high\[2\]=0"),
        (lambda: UnitVector(2.0), r"UnitVector\.max_elevation=2\.0"),
    ],
)
def test_distributions_invalid(factory, pattern):
    with pytest.raises(ValueError, match=pattern):
        factory()


def test_unknown_scenario_lists_valid_names():
    with pytest.raises(ValueError, match=r"unknown scenario .ocean.; valid scenarios: nominal, "
                                         r"paper, physical, physical-asymmetric-drainage"):
        make_scenario("ocean")
    with pytest.raises(ValueError, match="valid scenarios"):
        gym.make("HAUQTakeoff-v0", scenario="ocean")


def test_unknown_override_lists_valid_names():
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'drain_rate' \(not a "
                                         r"scenario parameter\); valid names: "
                                         r"water_mass0, drain_base"):
        gym.make("HAUQTakeoff-v0", drain_rate=0.1)


def test_water_beyond_vehicle_maximum_is_rejected():
    with pytest.raises(ValueError, match=r"water_mass0=3\.0 is outside the allowed range \[0, 2\]"):
        gym.make("HAUQTakeoff-v0", scenario="paper", water_mass0=3.0)
    with pytest.raises(ValueError, match=r"water_mass0=2\.5"):
        gym.make("HAUQTakeoff-v0", water_mass0=(1.0, 2.5))


def test_overrides_coerce_to_distributions():
    cfg = make_scenario("randomized", drain_base=(0.01, 0.1), wave_amplitude=(0.0, 1.0),
                        water_mass0=1.5, start_position=((0, 0, -1), (0, 0, -0.5)))
    assert cfg.drain_base == LogUniform(0.01, 0.1)  # stays log-uniform
    assert cfg.wave_amplitude == Uniform(0.0, 1.0)
    assert cfg.water_mass0 == 1.5
    assert cfg.start_position == UniformVector((0, 0, -1), (0, 0, -0.5))
    assert set(SCENARIOS) == {"paper", "randomized", "nominal", "uneven-drainage", "physical",
                              "physical-calm", "physical-sea-state-1", "physical-sea-state-2",
                              "physical-gusty", "physical-asymmetric-drainage"}
    assert np.isclose(make_scenario("paper").drain_base, 0.005)
