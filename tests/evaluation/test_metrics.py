"""Metrics on synthetic trajectories with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hauq_env.evaluation import metrics
from hauq_env.evaluation.metrics import Trajectory

DT = 0.001


def _traj(z: np.ndarray, *, xy=None, forces=None, terminated=False, truncated=True,
          start=(0.0, 0.0, -0.5), target=(0.0, 0.0, 0.5), estimate=None) -> Trajectory:
    n = len(z)
    pos = np.zeros((n, 3))
    pos[:, 2] = z
    if xy is not None:
        pos[:, :2] = xy
    return Trajectory(
        time=DT * np.arange(1, n + 1), position=pos, velocity=np.zeros((n, 3)),
        attitude=np.zeros((n, 3)), body_rates=np.zeros((n, 3)),
        rotor_forces=np.full((n, 4), 20.0) if forces is None else forces,
        water_mass=np.zeros(n), disturbance=np.zeros((n, 6)), start=np.array(start),
        target=np.array(target), terminated=terminated, truncated=truncated, dt=DT,
        max_rotor_force=44.1, disturbance_estimate=estimate,
    )


def _first_order(tau: float, n: int = 5000) -> np.ndarray:
    t = DT * np.arange(1, n + 1)
    return -0.5 + 1.0 * (1.0 - np.exp(-t / tau))


def test_first_order_step_has_known_settle_and_rise_time_and_no_overshoot():
    tau = 0.3
    m = metrics.episode_metrics(_traj(_first_order(tau)))
    assert m["settle_time_s"] == pytest.approx(tau * math.log(50), abs=2 * DT)  # 2 % band
    assert m["rise_time_s"] == pytest.approx(tau * math.log(9), abs=DT)
    assert m["overshoot_pct"] == 0.0
    assert m["success"] == 1.0 and m["crashed"] == 0.0
    assert m["steady_state_error_m"] == pytest.approx(
        np.mean(np.exp(-DT * np.arange(4001, 5001) / tau)), rel=1e-3)


@pytest.mark.parametrize("zeta", [0.2, 0.5, 0.7])
def test_second_order_step_has_the_textbook_overshoot(zeta):
    wn = 8.0
    t = DT * np.arange(1, 5001)
    wd = wn * math.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2)
                                       * np.sin(wd * t))
    m = metrics.episode_metrics(_traj(-0.5 + y))
    expected = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    assert m["overshoot_pct"] == pytest.approx(expected, rel=1e-3)


def test_never_settling_gives_nan_not_zero():
    t = DT * np.arange(1, 5001)
    z = 0.5 + 0.05 * np.sin(2 * np.pi * t)  # keeps leaving the 2 cm band
    m = metrics.episode_metrics(_traj(z))
    assert math.isnan(m["settle_time_s"]) and m["success"] == 0.0
    # Entering the band in the last 0.3 s is not settling (MIN_DWELL_S = 0.5 s).
    late = np.full(5000, 0.6)
    late[-300:] = 0.5
    assert math.isnan(metrics.episode_metrics(_traj(late))["settle_time_s"])
    late[-600:] = 0.5
    assert metrics.episode_metrics(_traj(late))["settle_time_s"] == pytest.approx(4.401)
    never_rises = metrics.episode_metrics(_traj(np.full(5000, -0.5)))
    assert math.isnan(never_rises["rise_time_s"]) and math.isnan(never_rises["settle_time_s"])


def test_crash_is_no_success_even_inside_the_band():
    m = metrics.episode_metrics(_traj(np.full(300, 0.5), terminated=True, truncated=False))
    assert m["crashed"] == 1.0 and m["success"] == 0.0 and math.isnan(m["settle_time_s"])


def test_the_band_needs_the_3d_error_too():
    z = _first_order(0.1)
    xy = np.zeros((len(z), 2))
    xy[:, 0] = 0.08  # 8 cm to the side: z is in its band, the 3-D error is not
    m = metrics.episode_metrics(_traj(z, xy=xy))
    assert math.isnan(m["settle_time_s"])
    assert m["max_lateral_drift_m"] == pytest.approx(0.08)


def test_effort_saturation_and_drift():
    n = 1000
    forces = np.full((n, 4), 10.0)
    forces[: n // 4, 2] = 0.0  # rotor 3 at its lower limit a quarter of the time
    forces[: n // 2, 1] = 44.1  # rotor 2 at its upper limit half of the time
    m = metrics.episode_metrics(_traj(np.full(n, 0.5), forces=forces))
    assert m["max_rotor_saturation_frac"] == pytest.approx(0.5)
    assert m["control_effort"] == pytest.approx(np.sum(forces**2) * DT)
    # Drift is measured from the straight start->target path at the same height.
    z = np.linspace(-0.5, 0.5, n)
    xy = np.column_stack([np.full(n, 0.1), np.zeros(n)])
    slanted = _traj(z, xy=xy, start=(0.0, 0.0, -0.5), target=(0.2, 0.0, 0.5))
    drift = metrics.lateral_drift(slanted.position, slanted.start, slanted.target)
    assert drift[n // 2] == pytest.approx(0.0, abs=1e-3)  # halfway: the path is at x = 0.1
    assert drift[0] == pytest.approx(0.1) and drift[-1] == pytest.approx(0.1)


def test_observer_error_against_the_true_torque():
    n = 200
    est = np.zeros((n, 3))
    traj = _traj(np.full(n, 0.5), estimate=est)
    traj.disturbance[:, 3] = 0.3
    traj.disturbance[:, 5] = np.where(np.arange(n) % 2 == 0, 0.1, -0.1)
    m = metrics.episode_metrics(traj)
    assert m["observer_error_rms_x"] == pytest.approx(0.3)
    assert m["observer_error_rms_y"] == 0.0
    assert m["observer_error_rms_z"] == pytest.approx(0.1)
    assert "observer_error_rms_x" not in metrics.episode_metrics(_traj(np.full(n, 0.5)))


def test_gust_metrics_and_rejection_ratio():
    n = 5000
    t = DT * np.arange(1, n + 1)
    base = _traj(np.full(n, 0.5))
    z = np.full(n, 0.5)
    bump = (t >= 3.0) & (t < 3.4)
    z[bump] += 0.1 * np.sin(np.pi * (t[bump] - 3.0) / 0.4)  # 10 cm excursion, back at 3.4 s
    g = metrics.gust_metrics(_traj(z), base, 3.0)
    assert g["gust_peak_deviation_m"] == pytest.approx(0.1, abs=1e-4)
    # Back inside the 2 cm band when the sine falls below 0.02 again.
    back = 0.4 - 0.4 / np.pi * math.asin(0.2)
    assert g["gust_recovery_time_s"] == pytest.approx(back, abs=2 * DT)
    assert g["gust_crashed"] == 0.0
    crash = metrics.gust_metrics(_traj(z[:3500], terminated=True, truncated=False), base, 3.0)
    assert crash["gust_crashed"] == 1.0 and math.isnan(crash["gust_recovery_time_s"])
    noisy = _traj(0.5 + 0.01 * np.sign(np.sin(40 * t)))
    quiet = _traj(0.5 + 0.005 * np.sign(np.sin(40 * t)))
    assert metrics.rejection_ratio(noisy, quiet) == pytest.approx(2.0, rel=1e-6)
    crashed = _traj(np.full(100, 0.5), terminated=True, truncated=False)
    assert math.isnan(metrics.rejection_ratio(crashed, quiet))
