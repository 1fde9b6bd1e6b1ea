"""Every invalid parameter raises a ValueError that names it, its value and the range."""

from __future__ import annotations

import math

import gymnasium as gym
import pytest

from hauq_env.params import RewardParams, SimParams, TerminationParams, VehicleParams


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"dry_mass": -1.0}, r"dry_mass=-1\.0 is outside the allowed range \(0, inf\)"),
        ({"dry_mass": 0.0}, r"dry_mass=0\.0 .*\(0, inf\)"),
        ({"dry_mass": math.nan}, r"dry_mass=nan must be finite"),
        ({"max_water_mass": -0.1}, r"max_water_mass=-0\.1 .*\[0, inf\)"),
        ({"arm_length": 0.0}, r"arm_length=0\.0 .*\(0, inf\)"),
        ({"yaw_coefficient": -1.0}, r"yaw_coefficient=-1\.0"),
        ({"gravity": 0.0}, r"gravity=0\.0"),
        ({"max_rotor_force": 22.0}, r"max_rotor_force=22\.0 is outside the allowed range \(22\.05"),
        ({"max_rotor_force": 22.05}, r"max_rotor_force=22\.05 "),
        ({"inertia": ((1, 0, 0), (0, 1, 0), (0, 0, -1))}, r"inertia=.*positive definite"),
        ({"inertia": ((1, 0.5, 0), (0, 1, 0), (0, 0, 1))}, r"inertia=.*symmetric"),
        ({"inertia": ((1, 0), (0, 1))}, r"inertia=.*3 x 3"),
        ({"inertia": ((1, 2, 0), (2, 1, 0), (0, 0, 1))}, r"inertia=.*smallest eigenvalue -1"),
    ],
)
def test_vehicle_params_invalid(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        VehicleParams(**kwargs)


def test_vehicle_params_default_thrust_to_weight_is_two():
    v = VehicleParams()
    assert 4 * v.max_rotor_force == pytest.approx(2 * (v.dry_mass + v.max_water_mass) * v.gravity)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"control_dt": 0.0}, r"control_dt=0\.0 is outside the allowed range \(0, 1\]"),
        ({"control_dt": -0.01}, r"control_dt=-0\.01"),
        ({"physics_dt": 0.0}, r"physics_dt=0\.0 .*\(0, 0\.01\]"),
        ({"physics_dt": 0.02}, r"physics_dt=0\.02 .*\(0, 0\.01\]"),
        ({"physics_dt": 0.003}, r"physics_dt=0\.003 must divide control_dt=0\.01"),
    ],
)
def test_sim_params_invalid(kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        SimParams(**kwargs)


def test_sim_params_substeps():
    assert SimParams().n_substeps == 5
    assert SimParams(control_dt=0.005, physics_dt=0.0005).n_substeps == 10


@pytest.mark.parametrize(
    ("cls", "kwargs", "pattern"),
    [
        (TerminationParams, {"max_tilt": 0.0}, r"max_tilt=0\.0 .*\(0, 3\.14159"),
        (TerminationParams, {"max_tilt": 4.0}, r"max_tilt=4\.0"),
        (TerminationParams, {"xy_bound": -1.0}, r"xy_bound=-1\.0"),
        (TerminationParams, {"z_min": 5.0}, r"z_min=5\.0 .*\(-inf, 4\)"),
        (RewardParams, {"crash": -1.0}, r"crash=-1\.0 .*\[0, 1e\+06\]"),
        (RewardParams, {"position_scale": 0.0}, r"position_scale=0\.0"),
    ],
)
def test_task_params_invalid(cls, kwargs, pattern):
    with pytest.raises(ValueError, match=pattern):
        cls(**kwargs)












def test_invalid_env_arguments():
    with pytest.raises(ValueError, match=r"physics_dt=0\.003 must divide"):
        gym.make("HAUQTakeoff-v0", physics_dt=0.003)
    with (
        pytest.warns(UserWarning, match="not in the possible render_modes"),
        pytest.raises(ValueError, match=r"render_mode='ansi' is not supported"),
    ):
        gym.make("HAUQTakeoff-v0", render_mode="ansi")
    with pytest.raises(ValueError, match=r"max_rotor_force=10"):
        gym.make("HAUQTakeoff-v0", vehicle={"max_rotor_force": 10.0})
    with pytest.raises(TypeError, match=r"reward=3 must be a RewardParams"):
        gym.make("HAUQTakeoff-v0", reward=3)


