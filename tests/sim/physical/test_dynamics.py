"""The rigid body with added mass: conservation laws, the mass matrix, hover, the integrator
against DOP853."""

from __future__ import annotations

import math

import numpy as np
import pytest

import hauq_env
from hauq_env.sim import physical
from hauq_env.sim.physical.params import HullParams
from hauq_env.sim.rotations import quat_from_euler
from tests.sim.physical.common import HULL, RHO, SL, G, _deep, _episode, _noise


def _forces_off(theta):
    th = theta.copy()
    for k in ("gravity", "cross_drag", "axial_drag", "linear_damping", "angular_damping",
              "air_density", "discharge_coefficient"):
        th[:, SL[k]] = 0.0
    return th


def _momenta(x, theta):
    """World linear and angular (about the world origin) impulse and kinetic energy."""
    mm = physical.mass_matrix(np.zeros(1), x, theta)[0]
    r = hauq_env.sim.rotations.quat_to_rotmat(x[:, physical.QUAT])[0]
    nu = np.concatenate([r.T @ x[0, physical.VEL], x[0, physical.RATE]])
    h = mm @ nu
    p_world = r @ h[:3]
    l_world = r @ h[3:] + np.cross(x[0, physical.POS], p_world)
    return p_world, l_world, 0.5 * nu @ h


@pytest.mark.parametrize("where", ["air", "submerged"])
def test_energy_and_momentum_are_conserved_with_external_forces_off(where):
    theta, state = _episode(fill_split=0.15)  # uneven bays: c off the origin
    th = _forces_off(theta)
    x = state.copy()
    x[0, physical.POS] = (0.1, -0.2, 50.0 if where == "air" else -20.0)
    x[0, physical.QUAT] = quat_from_euler(np.array([[0.2, -0.1, 0.4]]))[0]
    x[0, physical.VEL] = (0.3, -0.2, 0.1)
    x[0, physical.RATE] = (0.8, -0.5, 0.6)
    p0, l0, e0 = _momenta(x, th)
    if where == "submerged":
        mm = physical.mass_matrix(np.zeros(1), x, th)[0]
        assert mm[1, 1] > 7.0 + 2.0 + 8.0  # 9 kg of cross-flow added mass is in
    t = np.zeros(1)
    for _ in range(100):
        x = physical.integrate(t, x, np.zeros((1, 4)), th, _noise(), 0.002, 5)
        t = t + 0.01
    p1, l1, e1 = _momenta(x, th)
    assert e1 == pytest.approx(e0, rel=1e-9)
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-9 * np.abs(p0).max())
    np.testing.assert_allclose(l1, l0, rtol=0, atol=1e-9 * np.abs(l0).max())


def test_mass_matrix_is_symmetric_positive_definite():
    theta, state = _episode("physical", seed=3)
    for z, att in [(-1.0, (0, 0, 0)), (-0.7, (0.3, -0.2, 0.1)), (-0.28, (0.0, 0.4, 0.0)),
                   (2.0, (0.1, 0.1, 0.1))]:
        x = _deep(theta, state, z=z, attitude=att)
        mm = physical.mass_matrix(np.zeros(1), x, theta)[0]
        np.testing.assert_allclose(mm, mm.T, atol=1e-12)
        assert np.linalg.eigvalsh(mm).min() > 0.1
    # Fully submerged: pitch added inertia rho pi R^2 L^3 / 12 (0.48 kg m^2, spec section 3).
    x = _deep(theta, state, z=-3.0)
    mm_wet = physical.mass_matrix(np.zeros(1), x, theta)[0]
    x = _deep(theta, state, z=5.0)
    mm_dry = physical.mass_matrix(np.zeros(1), x, theta)[0]
    added = mm_wet - mm_dry
    assert added[2, 2] == pytest.approx(RHO * math.pi * HULL.radius**2 * HULL.length, rel=1e-9)
    pitch = added[4, 4] - added[0, 0] * HULL.axis_depth**2
    assert pitch == pytest.approx(RHO * math.pi * HULL.radius**2 * HULL.length**3 / 12,
                                  rel=0.01)  # strips: sum of x_j^2 dx, 0.4 % below the integral


def test_hover_thrust_equals_weight_in_air():
    theta, state = _episode()
    x = state.copy()
    x[0, physical.POS] = (0.0, 0.0, 3.0)
    m = physical.mass_properties(x, theta)[0, 0]
    f = np.full((1, 4), m * G / 4)
    x[0, physical.ROTORS] = f[0]
    d = physical.state_derivative(np.zeros(1), x, f, theta, _noise())
    np.testing.assert_allclose(d[0, physical.VEL], 0.0, atol=1e-12)
    np.testing.assert_allclose(d[0, physical.RATE], 0.0, atol=1e-12)
    np.testing.assert_allclose(d[0, physical.ROTORS], 0.0, atol=1e-12)


@pytest.mark.parametrize(("profile", "bound"), [("constant, pitching", 5e-6),
                                              ("step 30 -> 22 N", 1.2e-4)])
def test_rk4_water_exit_matches_dop853(profile, bound):
    """Open-loop water exits against scipy's DOP853 (benchmarks/integrator_accuracy.py):
    the 2 ms sub-step's largest position difference, within about 4x of what it measured
    (1.0e-6 m over the 1.2 s exit, 2.9e-5 m over the 3 s stepped climb)."""
    from benchmarks.integrator_accuracy import PROFILES, trajectories

    duration, force = PROFILES[profile]
    rk4, ref = trajectories(duration, force, 0.002)
    assert rk4[-1, 2] > 0.0 > rk4[0, 2]  # it left the water
    assert np.linalg.norm(rk4 - ref, axis=1).max() < bound


def test_exit_term_of_the_changing_added_mass():
    """hull.added_mass_rate adds -m_A' nu: a level hull leaving calm water at 0.5 m/s with its
    axis on the surface loses cross-flow added mass at rho (2R) L * 0.5 kg/s, a 24 N push."""
    def generalised_force(flag: bool) -> np.ndarray:
        theta, state = _episode(hull=HullParams(added_mass_rate=flag))
        x = _deep(theta, state, z=HULL.axis_depth)
        x[0, physical.VEL] = (0.0, 0.0, 0.5)
        x[0, physical.ROTORS] = 0.0
        d = physical.state_derivative(np.zeros(1), x, np.zeros((1, 4)), theta, _noise())
        mm = physical.mass_matrix(np.zeros(1), x, theta)[0]
        return mm @ np.concatenate([d[0, physical.VEL], d[0, physical.RATE]])  # level, w = 0

    push = generalised_force(True) - generalised_force(False)
    expected = RHO * 2 * HULL.radius * HULL.length * 0.5 * 0.5
    np.testing.assert_allclose(push, [0, 0, expected, 0, 0, 0], atol=1e-9)


def test_the_same_code_runs_without_numba():
    """NUMBA_DISABLE_JIT=1 runs every kernel as plain Python (benchmarks/env_throughput.py)."""
    import os
    import subprocess
    import sys

    code = ("import numpy as np, gymnasium as gym, hauq_env\n"
            "for s in ('paper', 'physical-sea-state-2'):\n"
            "    e = gym.make('HAUQTakeoff-v0', scenario=s); e.reset(seed=0)\n"
            "    for _ in range(2): e.step(np.zeros(4, np.float32))\n"
            "print('ok')\n")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "NUMBA_DISABLE_JIT": "1"}, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().endswith("ok")
