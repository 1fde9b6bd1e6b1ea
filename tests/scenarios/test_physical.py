"""The physical scenarios: reported and replayable draws, their nominal vehicle, what the DOB's
observer needs of them."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from hauq_env.scenarios import make_scenario
from hauq_env.scenarios.physical import PHYSICAL_VEHICLE
from tests.sim.physical.common import HULL, RHO


def test_physical_scenarios_are_reported_and_replayable():
    env = gym.make("HAUQTakeoff-v0", scenario="physical")
    _, info = env.reset(seed=4)
    rec = info["scenario_params"]
    for key in ("buoyancy_ratio", "hole_area_front", "hole_area_rear", "fill_fraction",
                "motor_time_constant_up", "yaw_coefficient", "turbulence_w20"):
        assert key in rec
    assert 3e-4 <= rec["hole_area_front"] <= 3e-3
    f0, split = rec["fill_fraction"], rec["fill_split"]
    fills = np.clip([f0 * (1 + split), f0 * (1 - split)], 0.0, 1.0)
    assert info["water_mass"] == pytest.approx(RHO * HULL.bay_volume * fills.sum(), rel=1e-12)
    cfg = make_scenario("physical")
    fixed = make_scenario("physical", **type(cfg).overrides_from_record(rec))
    draw = fixed.sample(PHYSICAL_VEHICLE, [np.random.default_rng(0)])
    np.testing.assert_array_equal(draw.record["hole_area_rear"], [rec["hole_area_rear"]])


def test_physical_mode_uses_its_own_nominal_vehicle():
    env = gym.make("HAUQTakeoff-v0", scenario="physical")
    assert env.unwrapped.sim.vehicle == PHYSICAL_VEHICLE
    assert PHYSICAL_VEHICLE.yaw_coefficient == 0.02 and PHYSICAL_VEHICLE.gravity == 9.81
    with pytest.raises(ValueError, match="max_water_mass"):
        gym.make("HAUQTakeoff-v0", scenario="physical-sea-state-2",
                 vehicle={"max_water_mass": 1.0, "gravity": 9.81})


def test_dob_needs_the_rotor_lag_in_its_observer():
    """physical-calm with 35 ms rotors and uneven drainage: the paper's observer (ideal
    rotors) crashes, the same controller predicting with the lag flies."""
    from baselines import NominalModel
    from baselines.dob import DOBController, DOBGains
    from hauq_env.evaluation import run_episodes

    kw = {"motor_time_constant_up": 0.035, "motor_time_constant_down": 0.035,
          "hole_area_front": 25e-4, "hole_area_rear": 5e-4, "start_attitude": (0.03, -0.03, 0.05)}

    def make(i):
        return gym.make("HAUQTakeoff-v0", scenario="physical-calm", **kw)

    model = NominalModel.from_env(make(0))
    blind, aware = (run_episodes(DOBController(model, DOBGains(actuator_time_constant=tau)),
                                 make, [0])[0] for tau in (0.0, 0.035))
    assert blind.terminated
    assert not aware.terminated
    assert np.abs(aware.position[-50:] - aware.target).max() < 0.02
