"""Property-based tests: valid parameters and random actions never give a non-finite output."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hauq_env.params import RewardParams, VehicleParams


@st.composite
def vehicles(draw):
    dry = draw(st.floats(1.0, 20.0))
    water = draw(st.floats(0.0, 5.0))
    g = draw(st.floats(1.0, 20.0))
    diag = [draw(st.floats(0.01, 2.0)) for _ in range(3)]
    off = draw(st.floats(-0.3, 0.3)) * min(diag[0], diag[1])
    inertia = ((diag[0], off, 0.0), (off, diag[1], 0.0), (0.0, 0.0, diag[2]))
    twr = draw(st.floats(1.05, 4.0))
    return VehicleParams(
        dry_mass=dry,
        max_water_mass=water,
        arm_length=draw(st.floats(0.05, 1.0)),
        yaw_coefficient=draw(st.floats(0.005, 2.0)),
        inertia=inertia,
        max_rotor_force=twr * (dry + water) * g / 4.0,
        gravity=g,
    )


@st.composite
def overrides(draw, max_water: float):
    lo = draw(st.floats(1e-6, 0.9))
    return {
        "water_mass0": draw(st.floats(0.0, 1.0)) * max_water,
        "drain_base": (lo, draw(st.floats(lo, 0.99))),
        "velocity_coupling_scale": draw(st.floats(0.0, 3.0)),
        "rate_coupling_scale": draw(st.floats(0.0, 3.0)),
        "wave_amplitude": draw(st.floats(0.0, 20.0)),
        "gust_force_amplitude": draw(st.floats(0.0, 20.0)),
        "gust_torque_amplitude": draw(st.floats(0.0, 2.0)),
        "force_noise_std": draw(st.floats(0.0, 5.0)),
    }


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), scenario=st.sampled_from(["paper", "randomized", "nominal"]),
       seed=st.integers(0, 2**31 - 1), control=st.sampled_from([(0.01, 0.001), (0.02, 0.005)]))
def test_random_valid_parameters_and_actions_stay_finite(data, scenario, seed, control):
    vehicle = data.draw(vehicles())
    over = data.draw(overrides(vehicle.max_water_mass))
    env = gym.make("HAUQTakeoff-v0", scenario=scenario, vehicle=vehicle,
                   control_dt=control[0], physics_dt=control[1], **over)
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    low, high = RewardParams().bounds
    for _ in range(100):
        action = rng.uniform(-1.5, 1.5, size=4)  # includes clipped values
        obs, r, term, trunc, info = env.step(action)
        assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
        assert np.isfinite(r) and low <= r <= high
        for key in ("position", "velocity", "attitude", "body_rates", "rotor_forces",
                    "disturbance"):
            assert np.all(np.isfinite(info[key])), key
        if term or trunc:
            obs, info = env.reset()
            assert np.all(np.isfinite(obs))


@st.composite
def physical_overrides(draw):
    return {
        "buoyancy_ratio": draw(st.floats(0.6, 1.4)),
        "hole_area_front": draw(st.floats(1e-5, 0.01)),
        "hole_area_rear": draw(st.floats(1e-5, 0.01)),
        "fill_fraction": draw(st.floats(0.0, 1.0)),
        "fill_split": draw(st.floats(-1.0, 1.0)),
        "cross_drag_coefficient": draw(st.floats(0.0, 5.0)),
        "motor_time_constant_up": draw(st.floats(1e-3, 0.2)),
        "motor_time_constant_down": draw(st.floats(1e-3, 0.2)),
        "yaw_coefficient": draw(st.floats(1e-3, 0.1)),
        "turbulence_w20": draw(st.floats(0.0, 30.0)),
        "mean_wind_speed": draw(st.floats(0.0, 20.0)),
        "wind_gust_speed": draw(st.floats(0.0, 30.0)),
        "water_effect": draw(st.floats(0.0, 1.0)),
        "attitude_noise_std": draw(st.floats(0.0, 0.5)),
    }


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data(), scenario=st.sampled_from(["physical", "physical-sea-state-2"]),
       seed=st.integers(0, 2**31 - 1))
def test_physical_mode_stays_finite_for_any_valid_parameters(data, scenario, seed):
    env = gym.make("HAUQTakeoff-v0", scenario=scenario, **data.draw(physical_overrides()))
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for _ in range(80):
        obs, r, term, trunc, info = env.step(rng.uniform(-1.5, 1.5, size=4))
        assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
        assert np.isfinite(r)
        for key in ("position", "velocity", "water_mass", "rotor_forces", "disturbance"):
            assert np.all(np.isfinite(info[key])), key
        if term or trunc:
            obs, info = env.reset()
