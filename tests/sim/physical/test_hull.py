"""The hull's geometry: circle segments, the bays' level table, the strips, the hydrostatic
stiffnesses."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from hauq_env.scenarios.physical import GEOMETRIC_BUOYANCY_RATIO, PHYSICAL_VEHICLE
from hauq_env.sim import physical
from hauq_env.sim.physical import hull
from tests.sim.physical.common import HULL, RHO, SL, G, _deep, _episode


def test_segment_area_is_c1_across_the_surface():
    r = 0.06
    assert hull.segment_area(r, r) == pytest.approx(math.pi * r * r)
    assert hull.segment_area(0.0, r) == pytest.approx(math.pi * r * r / 2)
    assert hull.segment_area(-r, r) == 0.0
    assert hull.segment_centroid(0.0, r) == pytest.approx(-4 * r / (3 * math.pi))
    # Slope 2 sqrt(r^2 - y^2): it vanishes at both ends, so no jump in A or A'.
    y = np.linspace(-1.2 * r, 1.2 * r, 20001)
    a = hull.segment_area(y, r)
    slope = np.gradient(a, y)
    expected = 2 * np.sqrt(np.clip(r * r - y * y, 0, None))
    assert np.abs(slope - expected).max() < 2e-3 * 2 * r
    assert np.abs(np.diff(a)).max() < 2.5 * r * (y[1] - y[0])
    # The compiled kernel agrees with the vectorised form, and the level table inverts it.
    for yy in np.linspace(-r, r, 41):
        area, moment, da = hull.segment_area_into(yy, r)
        assert area == pytest.approx(float(hull.segment_area(yy, r)), abs=1e-15)
        assert moment == pytest.approx(float(hull.segment_centroid(yy, r)) * area, abs=1e-15)
        assert hull.level_from_area(area, r) == pytest.approx(yy, abs=2e-4 * r)


def test_the_level_table_lookup_is_numpys_interp_bit_for_bit():
    """The compiled lookup replaces numba's np.interp (slow for one value): same values."""
    rng = np.random.default_rng(0)
    tables = hull._A_TABLE
    values = np.concatenate([
        rng.uniform(-0.5, math.pi + 0.5, 20000), tables, tables[1:] - 1e-17,
        np.nextafter(tables, -np.inf), np.nextafter(tables, np.inf),
        [0.0, math.pi, -1e-300, math.pi + 1e-12, -np.inf, np.inf]])
    got = np.array([hull._table_level(v) for v in values])
    assert np.array_equal(got, np.interp(values, tables, hull._U_TABLE))
    assert math.isnan(hull._table_level(math.nan))


def test_strip_bays_cover_exactly_the_bay_volume():
    frac = HULL.strip_bay_fractions()
    dx = HULL.length / HULL.n_strips
    assert frac.sum() * dx == pytest.approx(2 * HULL.bay_length)
    assert HULL.envelope_volume == pytest.approx(9.05e-3, rel=1e-3)  # spec: 9.05 L
    assert HULL.bay_volume == pytest.approx(1.0e-3, rel=1e-3)  # 1.0 L each
    assert HULL.solid_volume == pytest.approx(7.05e-3, rel=1e-3)  # 7.05 L


def test_spec_hydrostatic_stiffnesses():
    """Section 1 and 8: capsizing moment W BG ~ 15 N m/rad submerged (CoM 0.224 m above the
    centre of buoyancy), waterplane heave stiffness rho g 2 R L = 942 N/m at half draft."""
    theta, state = _episode(fill_fraction=0.0)
    up, tilted = (physical.hydrostatics(np.zeros(1), _deep(theta, state, z=-2.0,
                                                               attitude=(0.0, a, 0.0)), theta)[0]
                  for a in (0.0, 0.01))
    # Buoyancy B acts on the hull axis d_h below O: a pitch of +a moves it to x = -d_h sin(a)
    # and gives +B d_h sin(a) about O, which increases the pitch (capsizing).
    slope = (tilted[4] - up[4]) / 0.01
    weight = PHYSICAL_VEHICLE.dry_mass * G
    assert slope == pytest.approx(1.007 * weight * HULL.axis_depth, rel=0.01)  # 15.5 N m/rad
    z_half = HULL.axis_depth  # axis on the surface
    lo, hi = (physical.hydrostatics(np.zeros(1), _deep(theta, state, z=z_half + dz), theta)[0, 2]
              for dz in (-0.001, 0.001))
    solid_scale = theta[0, SL["solid_scale"]]
    waterplane = 2 * HULL.radius * (HULL.length - 2 * HULL.bay_length * HULL.bay_radius
                                    / HULL.radius)
    assert (lo - hi) / 0.002 == pytest.approx(RHO * G * solid_scale * waterplane, rel=1e-3)
    assert RHO * G * 2 * HULL.radius * HULL.length == pytest.approx(942, abs=1)


@pytest.mark.parametrize("n_strips", [8, 32])
def test_hull_parameters_pass_through_the_env(n_strips):
    """``hull=HullParams(...)`` (or a dict) reaches the physics; the strip count changes
    the discretisation, not the submerged buoyancy."""
    env = gym.make("HAUQTakeoff-v0", scenario="physical-calm", hull={"n_strips": n_strips})
    env.reset(seed=0)
    sim = env.unwrapped.sim
    assert sim.theta[0, SL["n_strips"]] == n_strips
    x = _deep(sim.theta, sim.state)
    wrench = physical.hydrostatics(np.zeros(1), x, sim.theta)[0]
    beta = GEOMETRIC_BUOYANCY_RATIO  # physical-calm: the hull as built
    assert wrench[2] == pytest.approx(RHO * G * (beta * 7.0 / RHO + 2 * HULL.bay_volume),
                                      rel=1e-12)
    assert beta == pytest.approx(RHO * HULL.solid_volume / 7.0, rel=1e-15)
    with pytest.raises(TypeError, match="hull=3 must be a HullParams"):
        gym.make("HAUQTakeoff-v0", scenario="physical", hull=3)
    with pytest.raises(ValueError, match="n_strips=1 is outside"):
        gym.make("HAUQTakeoff-v0", scenario="physical", hull={"n_strips": 1})
