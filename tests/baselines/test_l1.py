"""The L1-adaptive PID (``baselines/l1.py``): its estimates against their closed form and
the true lumped disturbance, its take-off against the closed-form reference, and its
flights on both models."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

from baselines import POLICIES, NominalModel, make_policy
from baselines.common import MinimumJerkReference
from baselines.l1 import PHYSICAL_L1_GAINS, L1AdaptivePID, L1Gains
from baselines.pid import PIDController
from hauq_env.envs import task
from hauq_env.evaluation import metrics, run_episodes_vector
from hauq_env.sim.mixer import action_to_force, mixer_matrix


def _model(scenario: str) -> NominalModel:
    return NominalModel.from_scenario(scenario)


def _fly(policy, scenario: str, seed: int = 0, steps: int = 500):
    """Observations, infos and the policy's diagnostics of one episode."""
    env = gym.make("HAUQTakeoff-v0", scenario=scenario)
    obs, info = env.reset(seed=seed)
    out = {"obs": [obs.astype(np.float64)], "info": [info], "diag": []}
    start = np.array([True])
    for _ in range(steps):
        action, _ = policy.predict(obs, episode_start=start)
        start = np.array([False])
        out["diag"].append({k: v[0].copy() for k, v in policy.diagnostics().items()})
        obs, _, term, trunc, info = env.step(action)
        out["obs"].append(obs.astype(np.float64))
        out["info"].append(info)
        if term or trunc:
            break
    return out


@pytest.mark.parametrize("period", [1, 4])
def test_the_estimates_are_the_periods_disturbance_scaled_by_the_predictor_pole(period):
    """Substituting the predictor in the law: sigma_hat = e^(-a N T) times the period's
    sigma[j] weighted e^(-a (N - 1 - j) T) / sum of the weights, with sigma[j] what the
    measured velocities (body rates) show of step j (N = 1: the last step's alone)."""
    model = _model("uneven-drainage")
    af, at = 3.0, 7.0
    gains = L1Gains(force_pole=af, torque_pole=at, force_period=period, torque_period=period)
    run = _fly(L1AdaptivePID(model, gains), "uneven-drainage", steps=300)
    dt, m, j = model.control_dt, model.full_mass, np.asarray(model.inertia)
    mix = mixer_matrix(model.arm_length, model.yaw_coefficient)
    o = run["obs"]

    def step_sigma(k):  # the disturbance of the step from observation k - 1 to k
        prev, now = o[k - 1], o[k]
        wrench = action_to_force(now[None, task.OBS_PREV_ACTION], model.max_rotor_force) @ mix.T
        r = prev[task.OBS_ROTMAT].reshape(3, 3)
        acc = r[:, 2] * wrench[0, 0] / m - np.array([0.0, 0.0, model.gravity])
        sigma_f = m * ((now[task.OBS_VEL] - prev[task.OBS_VEL]) / dt - acc)
        w = prev[task.OBS_RATE]
        sigma_t = (j @ (now[task.OBS_RATE] - w)) / dt - (wrench[0, 1:] - np.cross(w, j @ w))
        return sigma_f, sigma_t

    def closed_form(k, a, channel):  # the law's value at observation k (an update)
        weights = np.array([math.exp(-a * (period - 1 - i) * dt) for i in range(period)])
        sig = np.array([step_sigma(k - period + 1 + i)[channel] for i in range(period)])
        return math.exp(-a * period * dt) * (weights @ sig) / weights.sum()

    worst_f = worst_t = 0.0
    updates = [k for k in range(period, len(run["diag"])) if k % period == 0]
    assert len(updates) > 50
    for k in updates:
        d = run["diag"][k]
        worst_f = max(worst_f, np.abs(d["sigma_force"] - closed_form(k, af, 0)).max())
        worst_t = max(worst_t, np.abs(d["sigma_torque"] - closed_form(k, at, 1)).max())
        if period > 1:  # held between updates
            np.testing.assert_array_equal(run["diag"][k + 1]["sigma_force"], d["sigma_force"])
    assert worst_f < 1e-8 and worst_t < 1e-8


def test_the_torque_estimate_follows_the_true_lumped_torque():
    """On the paper model with a centre of mass moved by uneven drainage, the unfiltered
    torque estimate is the true lumped torque (``info["disturbance"]``) of the last step,
    to the step's change of it."""
    model = _model("uneven-drainage")
    run = _fly(L1AdaptivePID(model, L1Gains(torque_pole=0.0)), "uneven-drainage", steps=300)
    # diag[k]: the estimate at observation k, of the step from observation k - 1 to k,
    # whose true torque is about the mean of its ends (info[k - 1], info[k]; the reset
    # info[0] has none)
    steps = range(2, len(run["diag"]))
    est = np.array([run["diag"][k]["sigma_torque"] for k in steps])
    true = np.array([(run["info"][k - 1]["disturbance"][3:] + run["info"][k]["disturbance"][3:])
                     / 2 for k in steps])
    scale = np.abs(true).max()
    assert scale > 0.5  # a real torque to estimate [N m]
    assert np.abs(est - true).max() < 0.05 * scale


def test_the_take_off_follows_the_closed_form_reference():
    """On the paper model's nominal case the augmented loop flies the minimum-jerk climb
    (a quintic, closed form) within 1 cm; the PID alone leaves several centimetres."""
    model = _model("nominal")
    errors = {}
    for name, policy in (("l1", L1AdaptivePID(model)), ("pid", PIDController(model))):
        run = _fly(policy, "nominal")
        e0 = run["obs"][0][task.OBS_POS_ERROR]
        ref = MinimumJerkReference(policy.gains.reference_duration)
        t = np.arange(1, len(run["obs"])) * model.control_dt
        r_e, _, _ = ref(np.tile(e0, (t.size, 1)), t)
        pos = np.array([o[task.OBS_POS_ERROR] for o in run["obs"][1:]])
        errors[name] = np.abs(pos - r_e).max()
    assert errors["l1"] < 0.01
    assert errors["pid"] > 3 * errors["l1"]


@pytest.mark.parametrize(("name", "scenario"), [("l1-pid", "randomized"),
                                                ("l1-pid", "uneven-drainage"),
                                                ("l1-pid-physical", "physical"),
                                                ("l1-pid-physical", "physical-gusty")])
def test_it_takes_off_and_holds_the_target(name, scenario):
    model = _model(scenario)
    for traj in run_episodes_vector(make_policy(name, model), list(range(10)), scenario):
        m = metrics.episode_metrics(traj)
        assert m["success"] == 1.0 and m["crashed"] == 0.0, traj.scenario_params


def test_registry_and_gain_checks():
    assert {"l1-pid", "l1-pid-physical"} <= set(POLICIES)
    assert make_policy("l1-pid-physical", _model("physical")).l1 == PHYSICAL_L1_GAINS
    with pytest.raises(ValueError, match="force_cutoff"):
        L1Gains(force_cutoff=-1.0)
    with pytest.raises(ValueError, match="actuator_time_constant"):
        L1Gains(actuator_time_constant=2.0)
