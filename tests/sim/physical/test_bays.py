"""The flooded bays: Torricelli drainage, inflow, the moving centre of mass."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from hauq_env.sim import physical
from hauq_env.sim.physical import hull
from tests.sim.physical.common import HULL, RHO, G, _deep, _episode, _noise


def _closed_form_drain_time(area_fraction: float, hole_area: float, cd: float = 0.6) -> float:
    """Torricelli for a horizontal cylindrical bay: L 2 sqrt(r^2 - y^2) y' = -Cd A sqrt(2 g
    (y + r)) integrates to t(y) = 4 L (r - y)^(3/2) / (3 Cd A sqrt(2 g)) from full."""
    r, length = HULL.bay_radius, HULL.bay_length
    y = brentq(lambda yy: hull.segment_area(yy, r) - area_fraction * math.pi * r * r, -r, r)
    return 4 * length * (r - y) ** 1.5 / (3 * cd * hole_area * math.sqrt(2 * G))


def _drain(theta, x, seconds: float, dt: float = 0.002):
    """Integrate with the hull high in the air; record the bay volumes per ms."""
    t = np.zeros(1)
    vols = [x[0, physical.BAYS].copy()]
    for _ in range(round(seconds / dt)):
        x = physical.integrate(t, x, np.zeros((1, 4)), theta, _noise(), dt, 1)
        t = t + dt
        x[0, physical.POS] = (0.0, 0.0, 50.0)  # keep it clear of the water
        x[0, physical.VEL] = 0.0
        vols.append(x[0, physical.BAYS].copy())
    return np.array(vols)


@pytest.mark.parametrize("hole_cm2", [3.1, 12.6, 25.1])
def test_free_drainage_matches_torricelli(hole_cm2):
    area = hole_cm2 * 1e-4
    theta, state = _episode(hole_area_front=area, hole_area_rear=area / 2)
    x = state.copy()
    x[0, physical.POS] = (0.0, 0.0, 50.0)
    t95 = _closed_form_drain_time(0.05, area)
    vols = _drain(theta, x, 1.3 * t95) / HULL.bay_volume
    dt = 0.002
    t_sim = np.argmax(vols[:, 0] <= 0.05) * dt
    assert t_sim == pytest.approx(t95, rel=0.01, abs=dt)
    # Half the hole area: twice the time to the same fill (the rear bay).
    t50_rear = np.argmax(vols[:, 1] <= 0.5) * dt
    assert t50_rear == pytest.approx(2 * _closed_form_drain_time(0.5, area), rel=0.01, abs=dt)
    assert vols.min() >= 0.0


def test_spec_drain_table():
    """docs/physical-mode.md: t95 of one 1 L bay by hole area (Cd = 0.6) from Torricelli's
    law, which the model follows; the specification's table is 1-3 % shorter than it."""
    law = {3.1: 5.236, 12.6: 1.288, 25.1: 0.6466, 44.7: 0.3631}
    spec = {3.1: 5.1, 12.6: 1.27, 25.1: 0.63, 44.7: 0.36}
    for cm2, t95 in law.items():
        closed = _closed_form_drain_time(0.05, cm2 * 1e-4)
        assert closed == pytest.approx(t95, rel=1e-3)
        assert 0.97 * closed < spec[cm2] < closed


def test_no_drainage_below_the_outside_water_and_inflow_when_submerged():
    theta, state = _episode()
    x = _deep(theta, state, z=-1.0)
    d = physical.state_derivative(np.zeros(1), x, np.zeros((1, 4)), theta, _noise())
    np.testing.assert_allclose(d[0, physical.BAYS], 0.0, atol=1e-12)  # full and submerged
    x[0, physical.BAYS] = 0.5 * HULL.bay_volume
    d = physical.state_derivative(np.zeros(1), x, np.zeros((1, 4)), theta, _noise())
    assert (d[0, physical.BAYS] > 0).all()  # half empty and submerged: refills


def test_uneven_water_moves_the_centre_of_mass():
    """Spec example: front bay empty, rear full: c = (-4.1, 0, -2.8) cm."""
    theta, state = _episode()
    x = state.copy()
    x[0, physical.BAYS] = (0.0, HULL.bay_volume)
    mp = physical.mass_properties(x, theta)[0]
    assert mp[0] == pytest.approx(7.0 + RHO * HULL.bay_volume)
    assert mp[1] == pytest.approx(-0.041, abs=5e-4)
    assert mp[2] == 0.0
    assert mp[3] == pytest.approx(-0.028, abs=5e-4)
