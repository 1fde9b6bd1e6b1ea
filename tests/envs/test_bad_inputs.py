"""Bad input to the env is one clear error naming the input, before any work, and no NaN
or inf reaches a caller: types, ranges, keywords, actions, the step protocol."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hauq_env
from hauq_env import VehicleParams
from hauq_env.sim.termination import code_of


@pytest.mark.parametrize(("kwargs", "error", "pattern"), [
    ({"wave_amplitude": True}, TypeError, r"wave_amplitude=True must be a real number"),
    ({"wave_amplitude": "0.5"}, TypeError, r"wave_amplitude='0\.5' must be a real number"),
    ({"wave_amplitude": 1 + 2j}, TypeError, r"wave_amplitude=\(1\+2j\)"),
    ({"drain_base": (0.3, 0.1)}, ValueError, r"drain_base=\(0\.3, 0\.1\) must be a \(low, high\)"),
    ({"drain_base": (math.nan, 0.1)}, ValueError, r"drain_base=\(nan, 0\.1\)"),
    ({"drain_base": (0.1, "x")}, TypeError, r"drain_base='x'"),
    ({"target": (0.0, 0.0, "1")}, TypeError, r"target='1'"),
    ({"target": ((0, 0, 1), (0, 0, 0.5))}, ValueError, r"target=.*low <= high"),
    ({"drain_rate": 0.1}, TypeError,
     r"unexpected keyword argument 'drain_rate' \(not a scenario parameter\); valid names"),
    ({"frameskip": 1}, TypeError, r"unexpected keyword argument 'frameskip'"),
    ({"vehicle": {"mass": 7.0}}, TypeError, r"vehicle: unknown VehicleParams field\(s\) 'mass'; "
                                            r"valid: dry_mass"),
    ({"reward": {"alive": 1, "bonus": 2}}, TypeError, r"reward: unknown RewardParams field"),
    ({"termination": 3}, TypeError, r"termination=3 must be a TerminationParams"),
    ({"physics_dt": 1e-9}, ValueError, r"physics_dt=1e-09 gives 10000000 RK4 sub-steps"),
    ({"scenario": "physical", "significant_wave_height": 1e-200}, ValueError,
     r"significant_wave_height=1e-200: .* below 0\.001 m; use 0 for calm water"),
    ({"scenario": "physical", "hull": {"strips": 8}}, TypeError, r"hull: unknown HullParams"),
    ({"scenario": "physical", "water_density": 1050.0, "vehicle": VehicleParams()},
     ValueError, r"vehicle max_water_mass=2\.0 kg is below the 2\.1.. kg the bays hold at "
                 r"water_density=1050"),
])
def test_bad_env_arguments_are_one_clear_error(kwargs, error, pattern):
    with pytest.raises(error, match=pattern):
        gym.make("HAUQTakeoff-v0", **kwargs)


def test_denser_water_gets_a_vehicle_that_holds_it():
    env = gym.make("HAUQTakeoff-v0", scenario="physical", water_density=1050.0)
    assert env.unwrapped.sim.vehicle.max_water_mass == pytest.approx(2.1, abs=1e-3)
    env.reset(seed=0)
    default = gym.make("HAUQTakeoff-v0", scenario="physical-sea-state-1")
    assert default.unwrapped.sim.vehicle == hauq_env.scenarios.PHYSICAL_VEHICLE  # unchanged


@pytest.mark.parametrize(("kwargs", "error", "pattern"), [
    ({"max_episode_steps": math.inf}, ValueError, r"max_episode_steps=inf is outside"),
    ({"max_episode_steps": "3"}, TypeError, r"max_episode_steps='3' must be a whole number"),
    ({"num_envs": 2.5}, ValueError, r"num_envs=2\.5 is outside"),
    ({"num_envs": True}, TypeError, r"num_envs=True"),
])
def test_bad_vector_env_arguments(kwargs, error, pattern):
    kw = {"num_envs": 2, **kwargs}
    with pytest.raises(error, match=pattern):
        hauq_env.envs.HAUQTakeoffVectorEnv(**kw)


@pytest.mark.parametrize("action", [np.array(["0"] * 4), np.zeros(4, complex),
                                    np.array([True] * 4), [None] * 4])
def test_actions_that_are_not_real_numbers_are_a_type_error(action):
    env = gym.make("HAUQTakeoff-v0")
    env.reset(seed=0)
    with pytest.raises(TypeError, match="expected real numbers"):
        env.unwrapped.step(action)


def test_stepping_without_a_reset_is_refused():
    env = gym.make("HAUQTakeoff-v0", scenario="nominal").unwrapped
    with pytest.raises(gym.error.ResetNeeded):
        env.step(np.zeros(4, np.float32))  # before the first reset
    env.reset(seed=0)
    terminated = False
    for _ in range(500):
        terminated = env.step(np.full(4, -1.0, np.float32))[2]  # rotors off: it sinks
        if terminated:
            break
    assert terminated
    with pytest.raises(gym.error.ResetNeeded):
        env.step(np.zeros(4, np.float32))
    env.reset(seed=1)
    env.step(np.zeros(4, np.float32))  # fine again


def test_a_non_finite_step_reports_finite_info():
    env = gym.make("HAUQTakeoff-v0", scenario="nominal")
    env.reset(seed=0)
    env.unwrapped.sim.state[0, 10:13] = 1e200  # body rates that overflow within the step
    obs, reward, terminated, _, info = env.step(np.zeros(4, np.float32))
    assert terminated and info["termination"] == code_of("non_finite")
    for key in ("position", "velocity", "attitude", "body_rates", "rotor_forces",
                "disturbance"):
        assert np.isfinite(info[key]).all(), key
    assert np.isfinite(obs).all() and math.isfinite(reward)


_FIELDS = sorted(hauq_env.PaperScenarioConfig.field_names())
_VALUES = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.booleans(),
                    st.text(max_size=3), st.none(), st.integers(-5, 5),
                    st.tuples(st.floats(), st.floats()),
                    st.tuples(st.floats(), st.floats(), st.floats()))


@settings(max_examples=300, deadline=None)
@given(key=st.sampled_from([*_FIELDS, "not_a_field"]), value=_VALUES)
def test_fuzzed_overrides_either_work_or_name_the_field(key, value):
    try:
        env = gym.make("HAUQTakeoff-v0", scenario="paper", **{key: value})
    except (TypeError, ValueError) as exc:
        assert key in str(exc), (key, value, exc)
        return
    obs, info = env.reset(seed=0)
    assert np.isfinite(obs).all()
    obs, reward, *_ = env.step(np.zeros(4, np.float32))
    assert np.isfinite(obs).all() and math.isfinite(reward)
