"""Hydrostatics of the strips in the water: buoyancy submerged, through the surface, afloat."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

import hauq_env
from hauq_env.scenarios.physical import PHYSICAL_VEHICLE
from hauq_env.sim import physical
from hauq_env.sim.physical import hull
from hauq_env.sim.rotations import euler_from_quat, quat_from_euler
from tests.sim.physical.common import HULL, RHO, SL, G, _deep, _episode, _noise


@pytest.mark.parametrize("beta", [0.95, 1.007, 1.05])
def test_fully_submerged_buoyancy_is_rho_g_v(beta):
    theta, state = _episode(buoyancy_ratio=beta)
    x = _deep(theta, state)
    wrench = physical.hydrostatics(np.zeros(1), x, theta)[0]
    v_water = x[0, physical.BAYS].sum()  # full bays: water below the waterline floats
    solid = beta * PHYSICAL_VEHICLE.dry_mass / RHO
    assert wrench[2] == pytest.approx(RHO * G * (solid + v_water), rel=1e-12)
    np.testing.assert_allclose(wrench[[0, 1, 3, 4, 5]], 0.0, atol=1e-9)
    # Tilted: the same force, still vertical in the world.
    x = _deep(theta, state, attitude=(0.2, -0.3, 0.5))
    w = physical.hydrostatics(np.zeros(1), x, theta)[0]
    r = hauq_env.sim.rotations.quat_to_rotmat(x[:, physical.QUAT])[0]
    np.testing.assert_allclose(r @ w[:3], [0, 0, RHO * G * (solid + v_water)], rtol=1e-12,
                               atol=1e-9)


def test_buoyancy_ramp_is_continuous_through_the_surface():
    theta, state = _episode()
    zs = np.linspace(-1.0, 0.4, 1401)
    fz = []
    for z in zs:
        fz.append(physical.hydrostatics(np.zeros(1), _deep(theta, state, z=z), theta)[0, 2])
    fz = np.array(fz)
    assert fz[0] > 80.0 and abs(fz[-1]) < 1e-12
    jumps = np.abs(np.diff(fz))
    # |dF/dz| <= rho g (2R L) (the widest waterplane), so no step between samples exceeds it.
    assert jumps.max() <= RHO * G * 2 * HULL.radius * HULL.length * (zs[1] - zs[0]) * 1.01


def _archimedes_depth(beta: float) -> float:
    """Hull axis height (level hull, empty bays) where the displaced solid volume
    balances the dry weight, from the circle-segment areas alone."""
    scale = beta * PHYSICAL_VEHICLE.dry_mass / (RHO * HULL.solid_volume)

    def net(y):  # y: waterline above the axis
        sub = HULL.length * hull.segment_area(y, HULL.radius) - 2 * HULL.bay_length * (
            hull.segment_area(y, HULL.bay_radius))
        return RHO * scale * sub - PHYSICAL_VEHICLE.dry_mass

    return -brentq(net, -HULL.radius, HULL.radius, xtol=1e-14)


@pytest.mark.parametrize("beta", [1.02, 1.05])
def test_floating_hull_settles_at_the_draft_of_its_buoyancy_ratio(beta):
    theta, state = _episode(buoyancy_ratio=beta, fill_fraction=0.0)
    theta[:, SL["linear_damping"]] = 150.0  # heave damping ratio ~0.2: settles in seconds
    z_axis = _archimedes_depth(beta)
    x = state.copy()
    x[0, physical.POS] = (0.0, 0.0, z_axis + HULL.axis_depth - 0.03)  # 3 cm too deep
    x[0, physical.ROTORS] = 0.0
    t = np.zeros(1)
    for _ in range(400):  # 8 s of heave, level by symmetry
        x = physical.integrate(t, x, np.zeros((1, 4)), theta, _noise(), 0.002, 10)
        t = t + 0.02
    assert abs(x[0, physical.VEL.start + 2]) < 1e-4
    assert x[0, 2] - HULL.axis_depth == pytest.approx(z_axis, abs=1e-4)


def test_the_floating_hull_is_unstable_in_pitch():
    """Afloat with full bays and the rotors off, the hull rides with its axis 57.5 mm down
    (2.5 mm of freeboard) and its dry centre of mass 0.17 m above the water: a small pitch
    grows with an e-folding time of about 1.2 s (physical for this geometry; a user who
    waits at the surface meets it). Level by symmetry it stays level."""
    theta, state = _episode(fill_fraction=1.0)
    damped = theta.copy()
    damped[:, SL["linear_damping"]] = 150.0  # to settle in heave quickly
    x = state.copy()
    x[0, physical.ROTORS] = 0.0
    x[0, physical.POS] = (0.0, 0.0, HULL.axis_depth)  # axis on the surface
    t = np.zeros(1)
    for _ in range(500):  # 10 s of heave, level by symmetry
        x = physical.integrate(t, x, np.zeros((1, 4)), damped, _noise(), 0.002, 10)
        t = t + 0.02
    assert x[0, 2] - HULL.axis_depth == pytest.approx(-0.0575, abs=5e-4)
    assert abs(euler_from_quat(x[:, physical.QUAT])[0, 1]) < 1e-9
    x[0, physical.QUAT] = quat_from_euler(np.array([(0.0, 1e-4, 0.0)]))[0]
    x[0, physical.VEL], x[0, physical.RATE] = 0.0, 0.0
    pitch = []
    for _ in range(400):
        x = physical.integrate(t, x, np.zeros((1, 4)), theta, _noise(), 0.002, 5)
        t = t + 0.01
        pitch.append(abs(euler_from_quat(x[:, physical.QUAT])[0, 1]))
    times = 0.01 * np.arange(1, 401)
    late = times > 1.0
    e_folding = 1.0 / np.polyfit(times[late], np.log(pitch)[late], 1)[0]
    assert 0.9 < e_folding < 1.6
