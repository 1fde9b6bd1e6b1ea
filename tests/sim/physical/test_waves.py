"""The JONSWAP sea: significant height, Airy kinematics, dispersion, the waves linearised over a
control step."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from hauq_env.sim import physical
from hauq_env.sim.physical import waves
from hauq_env.sim.physical.params import HullParams
from tests.sim.physical.common import HULL, SL, G, _deep, _episode, _noise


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


def test_a_neutral_flooded_hull_moves_with_a_long_wave():
    """Froude-Krylov on the whole volume the water surrounds: a fully submerged hull with
    full bays whose mass is the water it displaces (beta = 1: the sealed part neutral, the
    bays' water moving with the hull) is accelerated by a long wave as the water around it
    is (Morison: (rho V + m_a) a_w = (M + m_a) a gives a = a_w). Pushing the sealed volume
    alone would give (rho V_s + m_a) / (rho V + m_a) = 0.89 of it."""
    theta, state = _episode(buoyancy_ratio=1.0, fill_fraction=1.0)
    amplitude, omega = 0.2, 2.0 * math.pi / 10.0  # a 10 s swell, 156 m long
    k = omega * omega / G
    off = SL["waves"].start
    theta[0, off:off + waves.WAVE_COLUMNS] = (amplitude, omega, k, 1.0, 0.0, 0.0)
    theta[0, SL["n_waves"]], theta[0, SL["crest_bound"]] = 1, amplitude
    theta[0, SL["linearized_waves"]] = 0.0
    x = _deep(theta, state, z=-3.0)  # a crest above the hull at t = 0
    z_axis = -3.0 - HULL.axis_depth
    decay = math.exp(k * (z_axis - amplitude))  # Wheeler-stretched depth below the crest
    x[0, physical.VEL] = (amplitude * omega * decay, 0.0, 0.0)  # moving with the water
    x[0, physical.ROTORS] = 0.0
    d = physical.state_derivative(np.zeros(1), x, np.zeros((1, 4)), theta, _noise())[0]
    a_water = -amplitude * omega ** 2 * decay  # dw/dt at the crest
    assert d[physical.VEL][2] == pytest.approx(a_water, rel=2e-3)
