"""Wind: Dryden turbulence, 1-cosine gusts and the wind-gust grid."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hauq_env.scenarios import make_scenario
from hauq_env.sim import physical
from hauq_env.sim.physical.gusts import W20, dryden_parameters
from tests.sim.physical.common import HULL, SL, _episode, _noise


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


def test_wind_gust_protocol_pushes_through_the_air_drag():
    """evaluate_policy with the 5 m/s 1-cosine wind gust: a measurable, survivable push."""
    from baselines import NominalModel, make_policy
    from hauq_env.evaluation import GUST_PROTOCOLS, evaluate_policy

    model = NominalModel.from_scenario("physical-calm")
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

    model = NominalModel.from_scenario("physical-calm")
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
