"""Physical mode against first principles and an independent reference
(docs/physical-mode.md)."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import hauq_env
from hauq_env.scenarios import make_scenario
from hauq_env.scenarios.physical import PHYSICAL_VEHICLE
from hauq_env.sim import physical
from hauq_env.sim.physical import hull, waves
from hauq_env.sim.physical.gusts import W20, dryden_parameters
from hauq_env.sim.physical.params import HullParams
from hauq_env.sim.rotations import quat_from_euler
from hauq_env.sim.termination import code_of

SL = physical.PARAM_SLICES
HULL = HullParams()
RHO, G = 1000.0, 9.81


def _episode(scenario: str = "physical-calm", seed: int = 0, **overrides):
    """(theta, state) of one episode (n = 1)."""
    cfg = make_scenario(scenario, **overrides)
    draw = cfg.sample(PHYSICAL_VEHICLE, [np.random.default_rng(seed)])
    return draw.theta, draw.state


def _noise(n: int = 1) -> np.ndarray:
    return np.zeros((n, physical.NOISE_DIM))


# --- geometry -------------------------------------------------------------------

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


# --- hydrostatics -----------------------------------------------------------------

def _deep(theta, state, z=-3.0, attitude=(0.0, 0.0, 0.0)):
    x = state.copy()
    x[0, physical.POS] = (0.0, 0.0, z)
    x[0, physical.QUAT] = quat_from_euler(np.array([attitude]))[0]
    return x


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


# --- drainage -------------------------------------------------------------------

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
    """docs/physical-mode.md: t95 of one 1 L bay by hole area (Cd = 0.6)."""
    table = {3.1: 5.1, 12.6: 1.27, 25.1: 0.63, 44.7: 0.36}
    for cm2, t95 in table.items():
        assert _closed_form_drain_time(0.05, cm2 * 1e-4) == pytest.approx(t95, rel=0.03)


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


# --- rigid body + added mass ---------------------------------------------------------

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


def test_rk4_water_exit_matches_dop853():
    """A full water exit (open loop, rising and pitching) against scipy's DOP853."""
    theta, state = _episode(hole_area_front=25e-4, hole_area_rear=8e-4)
    x0 = state.copy()
    commands = [np.array([[25.0, 25.5, 24.0, 23.5]]) + 0.0 * k for k in range(120)]
    t, x = np.zeros(1), x0.copy()
    rk4 = [x.copy()]
    for f in commands:
        x = physical.integrate(t, x, f, theta, _noise(), 0.002, 5)
        t = t + 0.01
        rk4.append(x.copy())
    ref = [x0[0].copy()]
    y = x0[0].copy()
    for k, f in enumerate(commands):
        def rhs(tt, yy, f=f):
            return physical.state_derivative(np.array([tt]), yy[None, :], f, theta, _noise())[0]

        sol = solve_ivp(rhs, (0.01 * k, 0.01 * (k + 1)), y, method="DOP853", rtol=1e-11,
                        atol=1e-13)
        y = sol.y[:, -1]
        y[physical.QUAT] /= np.linalg.norm(y[physical.QUAT])
        ref.append(y.copy())
    rk4, ref = np.array(rk4)[:, 0], np.array(ref)
    assert rk4[-1, 2] > 0.0 > rk4[0, 2]  # it left the water
    assert ref[-1, physical.BAYS].sum() < 0.5 * ref[0, physical.BAYS].sum()  # and drained
    assert np.abs(rk4[:, :3] - ref[:, :3]).max() < 1e-4  # spec tolerance
    assert np.abs(rk4[:, :3] - ref[:, :3]).max() < 1e-5  # what RK4 at 2 ms achieves (2e-6)


# --- rotors -----------------------------------------------------------------------

def test_motor_lag_is_first_order_with_its_time_constants():
    theta, state = _episode(motor_time_constant_up=0.02, motor_time_constant_down=0.05)
    x = state.copy()
    x[0, physical.POS] = (0.0, 0.0, 50.0)
    f = np.full((1, 4), 30.0)
    x = physical.integrate(np.zeros(1), x, f, theta, _noise(), 0.001, 20)
    np.testing.assert_allclose(x[0, physical.ROTORS], 30.0 * (1 - math.exp(-1.0)), rtol=1e-6)
    x = physical.integrate(np.zeros(1), x, np.zeros((1, 4)), theta, _noise(), 0.001, 50)
    np.testing.assert_allclose(x[0, physical.ROTORS], 30.0 * (1 - math.exp(-1.0)) *
                               math.exp(-1.0), rtol=1e-6)


def test_rotor_under_water_loses_thrust_and_ends_the_episode():
    env = gym.make("HAUQTakeoff-v0", scenario="physical-calm", start_position=(0, 0, -1.0))
    env.reset(seed=0)
    steps = 0
    while True:
        _, _, term, trunc, info = env.step(np.full(4, 0.5, dtype=np.float32))
        steps += 1
        if term or trunc:
            break
    assert term and info["termination"] == code_of("rotor_immersed")
    assert steps == 11  # immersed for more than 0.1 s
    assert info["position"][2] < -0.9  # with no thrust it did not climb


# --- waves and gusts ---------------------------------------------------------------

def test_wave_field_has_its_significant_height():
    rng = np.random.default_rng(0)
    hs, tp = 0.3, 5.0 * math.sqrt(0.3)
    heights = []
    for _ in range(40):
        comps = waves.sample_components(rng, hs, tp, 40, 0.0, math.pi / 6)
        m0 = 0.5 * (comps[:, 0] ** 2).sum()
        heights.append(4 * math.sqrt(m0))
    # The band [0.5, 3] w_p holds all but about 1 % of the variance.
    assert np.mean(heights) == pytest.approx(hs, rel=0.02)
    # A long record of the elevation at one point has the same 4 sigma.
    comps = waves.sample_components(np.random.default_rng(1), hs, tp, 40, 0.0, math.pi / 6)
    eta = waves.wave_elevation(comps, np.arange(0.0, 3000.0, 0.1), 0.0)
    assert 4 * eta.std() == pytest.approx(hs, rel=0.06)


def test_airy_velocities_decay_as_exp_kz():
    comps = np.array([[0.1, 2.0, 2.0**2 / 9.81, 1.0, 0.0, 0.3]])
    th = np.zeros(physical.PARAM_DIM)
    th[SL["waves"].start:SL["waves"].start + 6] = comps[0]
    out = np.empty(7)
    amps = []
    for z in (0.0, -0.5, -1.0):
        # probe at the trough-free phase where the velocity is horizontal and maximal
        waves.wave_point_into(th, SL["waves"].start, 1, 0.0, -0.3 / comps[0, 2], 0.0,
                              z + 0.1, out)
        amps.append(math.hypot(out[1], out[3]))
    k = comps[0, 2]
    eta = 0.1  # surface at the probe: cos(0) = 1
    for z, a in zip((0.0, -0.5, -1.0), amps, strict=True):
        zs = min(z + 0.1 - eta, 0.0)
        assert a == pytest.approx(0.1 * 2.0 * math.exp(k * zs), rel=1e-12)
    assert waves.iec_gamma(1.0, 5.0) == 1.0 and waves.iec_gamma(1.0, 3.0) == 5.0


def test_finite_depth_dispersion():
    k = waves.wavenumber(np.array([1.0, 3.0]), 9.81, 2.0)
    np.testing.assert_allclose(np.array([1.0, 3.0]) ** 2, 9.81 * k * np.tanh(2.0 * k), rtol=1e-12)


def test_dryden_constants_match_mil_f_8785c():
    sigma, length = dryden_parameters(W20["light"], 1.0)
    assert length[0] == pytest.approx(23.1, abs=0.1)
    assert length[2] == pytest.approx(3.05, abs=0.01)
    assert sigma[2] == pytest.approx(0.77, abs=0.01)
    assert sigma[0] == pytest.approx(1.51, abs=0.01)
    sigma, _ = dryden_parameters(W20["severe"], 1.0)
    assert sigma[[2, 0]] == pytest.approx([2.31, 4.54], abs=0.01)


@pytest.mark.parametrize("dt", [0.01, 0.02])
def test_dryden_filter_variance_and_correlation_time_do_not_depend_on_dt(dt):
    n = 3000
    theta, state = _episode("physical-gusty", turbulence_w20=W20["light"], mean_wind_speed=0.0)
    theta = np.repeat(theta, n, axis=0)
    x = np.repeat(state, n, axis=0)
    x[:, physical.POS] = (0.0, 0.0, 50.0)
    rng = np.random.default_rng(5)
    sigma, length = theta[0, SL["turbulence_sigma"]], theta[0, SL["turbulence_length"]]
    x[:, physical.TURBULENCE] = sigma * rng.standard_normal((n, 3))  # stationary start
    x0 = x[:, physical.TURBULENCE].copy()
    lag = length[2] / 1.0  # V = 1 m/s at hover: correlation time L_w / V [s]
    steps = round(lag / dt)
    for k in range(steps):
        noise = rng.standard_normal((n, physical.NOISE_DIM))
        physical.after_step(np.full(n, (k + 1) * dt), x, theta, noise, dt)
    x1 = x[:, physical.TURBULENCE]
    np.testing.assert_allclose(x1.std(axis=0), sigma, rtol=0.05)
    corr = np.mean(x0[:, 2] * x1[:, 2]) / sigma[2] ** 2
    assert corr == pytest.approx(math.exp(-1.0), abs=0.06)


# --- env-level ------------------------------------------------------------------------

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


def test_sensor_noise_is_on_the_observation_only():
    env = gym.make("HAUQTakeoff-v0", scenario="physical")
    exact = gym.make("HAUQTakeoff-v0", scenario="physical", position_noise_std=0.0,
                     velocity_noise_std=0.0, attitude_noise_std=0.0, rate_noise_std=0.0)
    errs = []
    for seed in range(3):
        o1, i1 = env.reset(seed=seed)
        o2, i2 = exact.reset(seed=seed)
        np.testing.assert_array_equal(i1["position"], i2["position"])
        for _ in range(50):
            a = np.full(4, 0.05, dtype=np.float32)
            o1, _, _, _, i1 = env.step(a)
            o2, _, _, _, i2 = exact.step(a)
            np.testing.assert_array_equal(i1["position"], i2["position"])  # physics unchanged
            errs.append(o1 - o2)
            rot = o1[6:15].reshape(3, 3)
            np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-6)  # still a rotation
    errs = np.array(errs)
    assert errs[:, :3].std() == pytest.approx(1e-3, rel=0.15)
    assert errs[:, 3:6].std() == pytest.approx(0.02, rel=0.15)
    assert errs[:, 15:18].std() == pytest.approx(3.4e-3, rel=0.15)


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


def test_no_sea_state_2_episode_is_lost_before_the_policy_can_act():
    """From the paper's -0.5 m start a crest drowned the rotors (0.13 m above the mean
    water) within 0.11 s in ~9 % of the episodes, whatever the policy; the scenario
    starts 0.1 m shallower so that no draw is decided before the first climb."""
    from baselines import NominalModel
    from baselines.pid import PIDController
    from hauq_env.evaluation import run_episodes

    def make(i):
        return gym.make("HAUQTakeoff-v0", scenario="physical-sea-state-2")

    trajectories = run_episodes(PIDController(NominalModel.from_env(make(0))), make,
                                list(range(40)))
    assert min(t.time[-1] for t in trajectories) > 1.0
    starts = [t.start[2] for t in trajectories]
    assert -0.45 <= min(starts) and max(starts) <= -0.35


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


def test_wind_gust_protocol_pushes_through_the_air_drag():
    """evaluate_policy with the 5 m/s 1-cosine wind gust: a measurable, survivable push."""
    from baselines import NominalModel, make_policy
    from hauq_env.evaluation import GUST_PROTOCOLS, evaluate_policy

    model = NominalModel.from_env(gym.make("HAUQTakeoff-v0", scenario="physical-calm"))
    rows, _ = evaluate_policy(make_policy("pid", model), "physical-calm", 1,
                              gust=GUST_PROTOCOLS["wind-5ms"])
    # Peak drag 0.5 rho_a CdA V^2 = 1.8 N on 9 kg for 1 s: millimetres to centimetres.
    assert 1e-3 < rows[0]["gust_peak_deviation_m"] < 0.05
    assert rows[0]["gust_crashed"] == 0.0


@pytest.mark.parametrize("step", [0.0, 1.0])
def test_one_cosine_wind_gust_pulse_and_step_forms(step):
    """Drag of a dry vehicle at rest in the air, 0.5 rho_a CdA v^2 along the gust: the
    pulse form peaks at V_m half-way and is calm after T_g; the step form rises to V_m
    over T_g (V_m / 2 half-way) and holds it."""
    vm, t0, tg = 5.0, 1.0, 0.8
    theta, state = _episode(fill_fraction=0.0, wind_gust_speed=vm, wind_gust_start=t0,
                            wind_gust_duration=tg, wind_gust_direction=(0.0, 1.0, 0.0),
                            wind_gust_step=step)
    state[:, physical.POS] = (0.0, 0.0, 5.0)
    k = 0.5 * HULL.air_density * HULL.air_drag_area
    half = 1.0 if step == 0.0 else 0.5
    after = 0.0 if step == 0.0 else 1.0
    for t, v in ((t0 - 0.1, 0.0), (t0 + 0.5 * tg, half * vm), (t0 + tg + 0.5, after * vm)):
        d = physical.lumped_disturbance(np.array([t]), state, np.zeros((1, 4)), theta,
                                        _noise())[0]
        assert d[1] == pytest.approx(k * v * v, rel=1e-9, abs=1e-12)
        assert d[0] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ValueError, match=r"wind_gust_step=0\.5"):
        make_scenario("physical", wind_gust_step=0.5)


def test_gust_grid_scores_each_cell_against_the_gust_free_runs():
    """A two-cell grid: the stronger wind pushes further; a 5 m/s steady wind holds PID
    off by a few millimetres (drag 1.8 N), and it comes back into the band."""
    from baselines import NominalModel, make_policy
    from hauq_env.evaluation import GustGrid, evaluate_gust_grid

    model = NominalModel.from_env(gym.make("HAUQTakeoff-v0", scenario="physical-calm"))
    grid = GustGrid(speeds=(1.0, 5.0), durations=(0.5,), axes=(("y", (0.0, 1.0, 0.0)),))
    rows = evaluate_gust_grid(make_policy("pid", model), "physical-calm", 2, grid=grid)
    assert [(r["axis"], r["speed_m_s"], r["duration_s"]) for r in rows] == [
        ("y", 1.0, 0.5), ("y", 5.0, 0.5)]
    weak, strong = (r["gust_peak_deviation_m"] for r in rows)
    assert 0.0 < weak < strong < 0.05
    assert strong == pytest.approx(25.0 * weak, rel=0.5)  # drag ~ V^2
    assert all(r["recovered"] == 1.0 and r["gust_crashed"] == 0.0 for r in rows)
    assert all(r["gust_peak_deviation_m_lo"] <= r["gust_peak_deviation_m"]
               <= r["gust_peak_deviation_m_hi"] for r in rows)
    for bad, msg in (({"episode_steps": 0}, "episode_steps=0"), ({"start": -1.0}, "start=-1"),
                     ({"speeds": ()}, "at least one speed")):
        with pytest.raises(ValueError, match=msg):
            GustGrid(**bad)


def test_wave_phase_recurrence_along_the_hull_matches_direct_evaluation():
    rng = np.random.default_rng(2)
    comps = waves.sample_components(rng, 0.3, 2.7, 40, 0.4, math.pi / 6)
    th = np.zeros(physical.PARAM_DIM)
    off = SL["waves"].start
    th[off:off + comps.size] = comps.ravel()
    cs = np.empty(4 * 40)
    ux, uy, step = math.cos(0.7), math.sin(0.7), 0.05
    waves.wave_line_start(th, off, 40, 1.3, 0.2, -0.1, ux, uy, step, cs)
    line, point = np.empty(7), np.empty(7)
    for j in range(16):
        if j:
            waves.wave_line_advance(40, cs)
        z = -0.3 + 0.01 * j
        waves.wave_line_point_into(th, off, 40, z, cs, line)
        waves.wave_point_into(th, off, 40, 1.3, 0.2 + j * step * ux, -0.1 + j * step * uy, z,
                              point)
        np.testing.assert_allclose(line, point, rtol=0, atol=1e-13)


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
    assert wrench[2] == pytest.approx(RHO * G * (1.007 * 7.0 / RHO + 2 * HULL.bay_volume),
                                      rel=1e-12)
    with pytest.raises(TypeError, match="hull=3 must be a HullParams"):
        gym.make("HAUQTakeoff-v0", scenario="physical", hull=3)
    with pytest.raises(ValueError, match="n_strips=1 is outside"):
        gym.make("HAUQTakeoff-v0", scenario="physical", hull={"n_strips": 1})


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


def _sea(seed: int = 2) -> np.ndarray:
    comps = waves.sample_components(np.random.default_rng(seed), 0.5, 3.0, 40, 0.4, math.pi / 6)
    th = np.zeros(physical.PARAM_DIM)
    th[SL["waves"].start:SL["waves"].start + comps.size] = comps.ravel()
    return th


def test_linearized_waves_are_exact_at_their_point_and_second_order_away():
    """The per-step record gives the full evaluation's numbers at its own point and time
    (the step's first stage), and an error that falls as the square of the offset."""
    th, off = _sea(), SL["waves"].start
    t, px, py, pz = 1.3, 0.2, -0.1, -0.15
    cs = np.empty(4 * 40)
    waves.wave_line_start(th, off, 40, t, px, py, 1.0, 0.0, 0.05, cs)
    rec, lin, full = np.empty(waves.EXPANSION_COLUMNS), np.empty(7), np.empty(7)
    waves.wave_line_expansion_into(th, off, 40, t, px, py, pz, cs, rec, 0)
    waves.wave_expanded_into(rec, 0, t, px, py, pz, lin, 0)
    waves.wave_line_point_into(th, off, 40, pz, cs, full)
    assert np.array_equal(lin, full)
    elev = np.empty(waves.ELEVATION_COLUMNS)
    waves.elevation_expansion_into(th, off, 40, t, px, py, elev, 0)
    assert waves.expanded_elevation(elev, 0, t, px, py) == waves.wave_elevation_at(
        th, off, 40, t, px, py)

    def errors(scale):
        # a control step's motion at 2 m/s, scaled: 10 ms, 2 cm across, 1 cm down
        dt, dx, dy, dz = 0.01 * scale, 0.015 * scale, 0.013 * scale, -0.01 * scale
        waves.wave_expanded_into(rec, 0, t + dt, px + dx, py + dy, pz + dz, lin, 0)
        waves.wave_point_into(th, off, 40, t + dt, px + dx, py + dy, pz + dz, full)
        eta = waves.expanded_elevation(elev, 0, t + dt, px + dx, py + dy)
        return np.abs(lin - full), abs(eta - full[0])

    big, big_eta = errors(1.0)
    small, small_eta = errors(0.5)
    assert np.all(big < 5e-3 * np.abs(full).max()) and big_eta < 1e-4
    ratio = big / small
    assert np.all((ratio > 3.0) & (ratio < 5.0)), ratio  # second order: 4
    assert 3.0 < big_eta / small_eta < 5.0


def test_linearized_waves_follow_the_full_evaluation_in_closed_loop():
    """Over sea-state-2 take-offs flown by PID, the default linearised waves stay within
    0.1 mm of the full evaluation at every RK4 stage (measured 3e-5 m over 10 episodes,
    the 2 ms RK4 sub-step's own error against 1 ms being 4.5e-5 m), end the same
    episodes at the same steps, and calm water is untouched (no waves to linearise)."""
    from baselines import NominalModel
    from baselines.pid import PIDController
    from hauq_env.evaluation import run_episodes

    runs = {}
    for scenario in ("physical-sea-state-2", "physical-calm"):
        for lin in (False, True):
            def make(i, s=scenario, on=lin):
                return gym.make("HAUQTakeoff-v0", scenario=s, hull=HullParams(linearized_waves=on))
            policy = PIDController(NominalModel.from_env(make(0)))
            runs[scenario, lin] = run_episodes(policy, make, list(range(4)))
    for full, lin in zip(runs["physical-sea-state-2", False], runs["physical-sea-state-2", True],
                         strict=True):
        assert len(full.position) == len(lin.position)
        worst = np.abs(full.position - lin.position).max()
        assert 0.0 < worst < 1e-4
    for full, lin in zip(runs["physical-calm", False], runs["physical-calm", True], strict=True):
        assert np.array_equal(full.position, lin.position)


def test_hulls_of_many_strips_evaluate_the_waves_in_full():
    from hauq_env.sim.physical.layout import MAX_LINEARIZED_STRIPS

    def positions(lin):
        env = gym.make("HAUQTakeoff-v0", scenario="physical-sea-state-2",
                       hull=HullParams(n_strips=MAX_LINEARIZED_STRIPS + 2, linearized_waves=lin))
        env.reset(seed=1)
        return np.array([env.step(np.full(4, 0.2, np.float32))[0] for _ in range(40)])

    assert np.array_equal(positions(True), positions(False))
