"""The attitude-loop analysis (baselines.loop_analysis) and the DOB redesign for the
physical mode it justifies (``dob-physical``)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hauq_env
from baselines import POLICIES, NominalModel
from baselines.loop_analysis import pitch_decay_rate
from hauq_env.evaluation import metrics, run_episodes

MODEL = NominalModel.from_scenario("physical")
J = float(MODEL.inertia[1, 1])


def test_decay_rate_of_the_pid_attitude_cascade_is_its_exact_discrete_pole():
    """With (almost) ideal rotors the PID's pitch loop is the discrete PD loop
    theta'' = k_rate (-k_att theta - theta') with the torque held over dt; the fitted
    rate equals log|lambda| / dt of its closed-loop matrix."""
    gains = POLICIES["pid"](MODEL).gains
    k_att, k_rate, dt = gains.k_att[1], gains.k_rate[1], MODEL.control_dt
    a = np.array([[1.0, dt], [0.0, 1.0]])
    b = np.array([dt * dt / 2.0, dt])
    lam = np.linalg.eigvals(a - np.outer(b, [k_rate * k_att, k_rate]))
    exact = np.log(np.abs(lam)).max() / dt
    rate = pitch_decay_rate(POLICIES["pid"], MODEL, J, 1e-4)
    assert rate == pytest.approx(exact, rel=0.02)
    # Four times the inertia: the same loop is slower (rate closer to 0), still stable.
    assert exact < pitch_decay_rate(POLICIES["pid"], MODEL, 4 * J, 1e-4) < 0.0


def test_paper_gains_are_unstable_with_rotor_lag_and_the_redesign_is_not():
    """The reason for dob-physical: the paper-tuned attitude loop grows at every rotor
    lag of the physical mode; the redesign decays for true/nominal pitch inertia up to
    4.7 (beyond the submerged hull's ~3.7) at the range's ends."""
    for lag in (0.02, 0.05):
        assert pitch_decay_rate(POLICIES["dob"], MODEL, J, lag) > 3.0
        for ratio in (1.0, 4.7):
            assert pitch_decay_rate(POLICIES["dob-physical"], MODEL, ratio * J, lag) < -0.3


@pytest.mark.parametrize("scenario", ["physical", "physical-asymmetric-drainage"])
def test_dob_physical_flies_the_physical_take_offs(scenario):
    """Seeded take-offs with noise, lag, drainage and gusts: dob-physical settles where
    the paper-tuned DOB crashes."""
    def make(i):
        return gym.make(hauq_env.ENV_ID, scenario=scenario)

    seeds = list(range(100, 106))
    fly = run_episodes(POLICIES["dob-physical"](MODEL), make, seeds)
    rows = [metrics.episode_metrics(t) for t in fly]
    assert sum(r["success"] for r in rows) >= 5
    assert np.nanmedian([r["steady_state_error_m"] for r in rows]) < 0.02
    # Its lumped-torque estimate is scored on the same basis as info["disturbance"]
    # (ideal rotors): in roll and pitch the error is a small part of the true torque.
    for t in fly:
        err = np.sqrt(np.mean((t.disturbance_estimate - t.disturbance[:, 3:]) ** 2, axis=0))
        true = np.sqrt(np.mean(t.disturbance[:, 3:] ** 2, axis=0))
        assert (err[:2] < 0.25 * true[:2]).all()
    paper = run_episodes(POLICIES["dob"](MODEL), make, seeds)
    assert sum(t.terminated for t in paper) >= 5


def test_bad_arguments_name_the_parameter():
    with pytest.raises(ValueError, match="inertia"):
        pitch_decay_rate(POLICIES["pid"], MODEL, 0.0, 0.03)
    with pytest.raises(ValueError, match="time_constant"):
        pitch_decay_rate(POLICIES["pid"], MODEL, J, -1.0)
    with pytest.raises(ValueError, match="initial_tilt"):
        pitch_decay_rate(POLICIES["pid"], MODEL, J, 0.03, initial_tilt=0.1)
