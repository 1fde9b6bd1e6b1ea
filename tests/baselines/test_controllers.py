"""The reference controllers close the loop, and every item of docs/paper-model.md
about the controller is checked here rather than taken on trust."""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

from baselines import POLICIES, DOBController, DOBGains, NominalModel, make_policy, policy_spec
from baselines.common import MinimumJerkReference, attitude_command, euler_from_rotmat
from baselines.dob import (
    PRINTED_OBSERVER_GAINS,
    bandwidth_gains,
    clean_basis,
    discrete_observer,
    literal_basis,
    observer_matrix,
)
from hauq_env.evaluation import metrics, run_episodes
from hauq_env.params import VehicleParams
from hauq_env.sim.mixer import allocate, mixer_matrix
from hauq_env.sim.rotations import quat_from_euler, quat_to_rotmat

MODEL = NominalModel.from_vehicle(VehicleParams(), 0.01)


def _run(policy, scenario: str, seeds, **kwargs):
    return run_episodes(policy, lambda i: gym.make("HAUQTakeoff-v0", scenario=scenario,
                                                   **kwargs), list(seeds))


@pytest.mark.parametrize("name", ["dob", "pid"])
@pytest.mark.parametrize(("scenario", "seeds"), [("paper", range(3)),
                                                 ("randomized", range(20))])
def test_controllers_take_off_and_hold_the_target(name, scenario, seeds):
    for traj in _run(make_policy(name, MODEL), scenario, seeds):
        m = metrics.episode_metrics(traj)
        assert m["crashed"] == 0.0
        assert m["success"] == 1.0, traj.scenario_params
        assert m["settle_time_s"] < 2.5
        assert m["steady_state_error_m"] < 0.02


def test_sanity_floors_fail():
    (zero,) = _run(make_policy("zero", MODEL), "paper", [0])
    assert zero.terminated and metrics.episode_metrics(zero)["success"] == 0.0
    rnd = _run(make_policy("random", MODEL, seed=1), "paper", range(3))
    assert all(metrics.episode_metrics(t)["success"] == 0.0 for t in rnd)


def _buildable() -> list[str]:
    """Every policy that builds without arguments: learned ones need a shipped model (TQC
    and CrossQ ship none; tests/cli/test_train.py checks theirs on trained runs)."""
    from agents.algorithms import ALGORITHMS

    models = Path(__file__).resolve().parents[2] / "models"
    names = [n for n in POLICIES if not policy_spec(n).learned or (models / n).is_dir()]
    # a JAX model loads JAX into the process: run last (tests/conftest.py)
    return [pytest.param(n, marks=pytest.mark.jax)
            if n in ALGORITHMS and ALGORITHMS[n].backend.name == "jax" else n for n in names]


@pytest.mark.parametrize("name", _buildable())
def test_policies_follow_the_sb3_protocol_single_and_batched(name):
    env = gym.make("HAUQTakeoff-v0", scenario="paper")
    obs, _ = env.reset(seed=0)
    policy = make_policy(name, MODEL)
    a, state = policy.predict(obs, state=None, episode_start=np.array([True]),
                              deterministic=True)
    assert a.shape == (4,) and a.dtype == np.float32 and state is None
    assert env.action_space.contains(a)
    b, _ = policy.predict(np.stack([obs, obs]), episode_start=np.array([True, True]))
    assert b.shape == (2, 4)


def test_the_shipped_policies_build_and_unknown_ones_are_refused():
    names = {getattr(n, "values", (n,))[0] for n in _buildable()}
    assert {"dob", "pid", "ppo", "sac", "sac_jax"} <= names
    with pytest.raises(ValueError, match="unknown policy 'dqn'; registered: dob"):
        make_policy("dqn", MODEL)
    with pytest.raises(ValueError, match=r"observation has shape \(5,\)"):
        make_policy("dob", MODEL).predict(np.zeros(5))


def test_controllers_are_deterministic_and_reset_on_episode_start():
    env = gym.make("HAUQTakeoff-v0", scenario="paper")
    obs, _ = env.reset(seed=0)
    dob = make_policy("dob", MODEL)
    first, _ = dob.predict(obs, episode_start=np.array([True]))
    for _ in range(20):
        obs2, *_ = env.step(dob.predict(obs, episode_start=np.array([False]))[0])
    again, _ = dob.predict(obs, episode_start=np.array([True]))
    np.testing.assert_array_equal(first, again)


# --- deviation (docs/paper-model.md): the sign convention ----------------------------------------


def test_printed_gravity_sign_loses_the_vehicle():
    """Feeding forward -G g (the printed z-down law) in the z-up plant: the demanded
    vertical force is negative, the vehicle never climbs and crashes."""
    printed = dataclasses.replace(MODEL, gravity=-MODEL.gravity)
    (traj,) = _run(DOBController(printed), "paper", [0])
    assert traj.terminated and traj.time[-1] < 1.0
    assert traj.position[:, 2].max() < traj.start[2] + 0.05


# --- deviation (docs/paper-model.md): position law, thrust extraction, gain bound, offset --------


def test_attitude_command_extraction_inverts_the_thrust_direction():
    rng = np.random.default_rng(0)
    euler = np.column_stack([rng.uniform(-0.4, 0.4, 50), rng.uniform(-0.4, 0.4, 50),
                             rng.uniform(-3, 3, 50)])
    thrust = rng.uniform(20, 150, 50)
    u = thrust[:, None] * quat_to_rotmat(quat_from_euler(euler))[:, :, 2]
    t, cmd = attitude_command(u, euler[:, 2], max_tilt=1.0, min_thrust=1.0, max_thrust=1e3)
    np.testing.assert_allclose(t, thrust, rtol=1e-12)
    np.testing.assert_allclose(cmd, euler, atol=1e-10)
    # Guards: a downward demand is lifted to the minimum, a steep one clamped in tilt.
    t, cmd = attitude_command(np.array([[0.0, 0.0, -50.0], [100.0, 0.0, 10.0]]), np.zeros(2),
                              max_tilt=0.5, min_thrust=14.0, max_thrust=176.4)
    assert t[0] == pytest.approx(14.0) and np.all(cmd[0] == 0.0)
    r = quat_to_rotmat(quat_from_euler(cmd))
    assert math.acos(r[1, 2, 2]) == pytest.approx(0.5, abs=1e-9)


def test_theorem_1_gain_bound_as_redone():
    """K_e = K1 - (1 - K1^2)(1 - (M + Mmax)/(M + M_D))/2 > 0 for every M_D in [0, Mmax]
    holds for K1 < M/Mmax + sqrt(1 + (M/Mmax)^2) = 7.14, not the printed 1.074."""
    m, mmax = 7.0, 2.0

    def worst_ke(k1):
        md = np.linspace(0.0, mmax, 201)
        return np.min(k1 - 0.5 * (1 - k1**2) * (1 - (m + mmax) / (m + md)))

    bound = m / mmax + math.sqrt(1 + (m / mmax) ** 2)
    assert bound == pytest.approx(7.14, abs=0.005)
    assert worst_ke(bound - 1e-3) > 0 > worst_ke(bound + 1e-3)
    printed = mmax / (4 * m) + math.sqrt(1 + (mmax / (4 * m)) ** 2)
    assert printed == pytest.approx(1.074, abs=1e-3)
    assert worst_ke(printed + 1.0) > 0  # the printed bound is not where stability ends
    assert DOBGains().k1 < bound


def test_k1_of_one_has_not_settled_after_five_seconds():
    (traj,) = _run(DOBController(MODEL, DOBGains(k1=1.0)), "paper", [0])
    assert math.isnan(metrics.episode_metrics(traj)["settle_time_s"])


def test_full_mass_scaling_leaves_the_predicted_offset_without_a_bias_estimate():
    """(1 - M/(M + Mmax)) g / (K1 K2' + 1) once the water is gone; the bias estimate removes
    it."""
    quiet = {"velocity_coupling_scale": 0.0, "rate_coupling_scale": 0.0,
             "force_noise_std": 0.0, "rate_noise_std": 0.0, "wave_amplitude": 0.0}
    g = DOBGains(use_adaptation=False)
    k2 = g.k2 + 0.5 / g.eps1**2 + 0.5 / g.eps2**2
    predicted = (1 - 7.0 / 9.0) * 9.8 / (g.k1 * k2 + 1)
    (traj,) = _run(DOBController(MODEL, g), "paper", [0], **quiet)
    assert traj.position[-1, 2] - 0.5 == pytest.approx(predicted, rel=0.03)
    (adapted,) = _run(DOBController(MODEL), "paper", [0], **quiet)
    assert abs(adapted.position[-1, 2] - 0.5) < 0.2 * predicted


# --- deviation (docs/paper-model.md): the step set-point -----------------------------------------


def test_step_reference_demands_far_beyond_the_rotors_and_a_feasible_reference_does_not():
    g = DOBGains()
    k2 = g.k2 + 0.5 / g.eps1**2 + 0.5 / g.eps2**2
    # Force the law asks for at t = 0 with a 1 m step error: (M + Mmax)(K1 K2' + 1) [N].
    demand = MODEL.full_mass * ((g.k1 * k2 + 1) * 1.0 + MODEL.gravity)
    assert demand > 4 * 4 * MODEL.max_rotor_force  # about 800 N against 176 N
    step = _run(DOBController(MODEL, DOBGains(reference_duration=0.0)), "paper", range(3))
    smooth = _run(DOBController(MODEL), "paper", range(3))
    ms = [metrics.episode_metrics(t) for t in step]
    mm = [metrics.episode_metrics(t) for t in smooth]
    assert min(m["max_rotor_saturation_frac"] for m in ms) > 0.2
    assert min(m["overshoot_pct"] for m in ms) > 20.0
    assert max(m["max_rotor_saturation_frac"] for m in mm) == 0.0
    assert max(m["overshoot_pct"] for m in mm) < 3.0
    ref = MinimumJerkReference(1.5)
    r, dr, ddr = ref(np.array([[0.0, 0.0, -1.0]]), np.array([0.75]))
    assert r[0, 2] == pytest.approx(-0.5) and ddr[0, 2] == pytest.approx(0.0, abs=1e-12)


# --- deviation (docs/paper-model.md): the mixer --------------------------------------------------


def test_controller_mixer_inverts_exactly():
    mix = mixer_matrix(MODEL.arm_length, MODEL.yaw_coefficient)
    rng = np.random.default_rng(0)
    wrench = np.column_stack([rng.uniform(60, 110, 30), rng.uniform(-3, 3, (30, 3))])
    f = allocate(wrench, MODEL.arm_length, MODEL.yaw_coefficient, MODEL.max_rotor_force)
    np.testing.assert_allclose(f @ mix.T, wrench, atol=1e-10)


# --- deviation (docs/paper-model.md): the observer -----------------------------------------------


def test_printed_observer_gains_are_unstable_and_no_ordering_is_usable():
    a = observer_matrix(*PRINTED_OBSERVER_GAINS)
    eig = np.linalg.eigvals(a)
    assert np.max(eig.real) > 1.9
    np.testing.assert_allclose(sorted(eig[eig.real > 0], key=lambda z: z.imag),
                               [1.96 - 4.06j, 1.96 + 4.06j], atol=0.01)
    # Characteristic polynomial of (46) is s^4 + A s^3 + B s^2 + C s + D.
    np.testing.assert_allclose(np.poly(a), [1.0, *PRINTED_OBSERVER_GAINS], atol=1e-9)
    a_, b_, c_, _ = PRINTED_OBSERVER_GAINS
    assert a_ * b_ - c_ < 0  # Routh
    p = solve_continuous_lyapunov(a.T, -10.0 * np.eye(4))
    assert np.min(np.linalg.eigvalsh((p + p.T) / 2)) < 0  # no P > 0 solves (49)
    # no reordering is usable: two do stabilise it, (A, B, C, D) =
    # (100, 1, 1, 0.001) and (1, 100, 1, 0.001), but with their slowest poles within
    # 0.01 1/s of the axis (time constants of minutes): no ordering is usable.
    stable = []
    for perm in set(itertools.permutations(PRINTED_OBSERVER_GAINS)):
        eig = np.linalg.eigvals(observer_matrix(*perm))
        if np.max(eig.real) < 0:
            stable.append(perm)
            assert np.max(eig.real) > -0.01
    assert sorted(stable) == [(1.0, 100.0, 1.0, 0.001), (100.0, 1.0, 1.0, 0.001)]


@pytest.mark.parametrize("omega", [10.0, 30.0])
def test_bandwidth_gains_are_hurwitz_with_a_lyapunov_certificate(omega):
    a = observer_matrix(*bandwidth_gains(omega))
    np.testing.assert_allclose(np.poly(a), np.poly(np.full(4, -omega)), rtol=1e-9)
    assert np.max(np.linalg.eigvals(a).real) < 0
    p = solve_continuous_lyapunov(a.T, -10.0 * np.eye(4))
    assert np.min(np.linalg.eigvalsh((p + p.T) / 2)) > 0
    np.testing.assert_allclose(a.T @ p + p @ a, -10.0 * np.eye(4), atol=1e-6 * np.abs(p).max())


def test_discrete_observer_places_the_poles_and_tracks_a_disturbance():
    dt, omega = 0.01, 30.0
    phi, g, k, poles = discrete_observer(bandwidth_gains(omega), dt)
    closed = (np.eye(4) - np.outer(k, [1.0, 0, 0, 0])) @ phi
    np.testing.assert_allclose(np.sort(np.abs(np.linalg.eigvals(closed))),
                               np.full(4, math.exp(-omega * dt)), atol=2e-3)
    # A ramp disturbance on y' = u + d: the estimate converges to d.
    x, y, est = np.zeros(4), 0.0, []
    for i in range(300):
        d = 0.5 + 2.0 * i * dt
        u = math.sin(i * dt)
        y += dt * u + dt * (0.5 + 2.0 * (i + 0.5) * dt)
        x = phi @ x + g * u
        x = x + k * (y - x[0])
        est.append((x[1], 0.5 + 2.0 * (i + 1) * dt))
    assert abs(est[-1][0] - est[-1][1]) < 1e-3 * max(1.0, abs(d))
    _, _, _, printed = discrete_observer(PRINTED_OBSERVER_GAINS, dt)
    assert np.max(np.abs(printed)) > 1.0  # unstable in discrete time too


def test_observer_estimates_the_true_lumped_torque_and_printed_gains_diverge():
    (good,) = _run(DOBController(MODEL), "uneven-drainage", [3])
    (none,) = _run(DOBController(MODEL, DOBGains(use_observer=False)), "uneven-drainage", [3])
    mg, mn = metrics.episode_metrics(good), metrics.episode_metrics(none)
    truth_rms = np.sqrt(np.mean(good.disturbance[:, 3:5] ** 2))
    assert truth_rms > 0.1  # the centre-of-mass offset makes a real torque
    assert max(mg["observer_error_rms_x"], mg["observer_error_rms_y"]) < 0.5 * truth_rms
    assert mn["observer_error_rms_x"] > 2 * mg["observer_error_rms_x"]
    (bad,) = _run(DOBController(MODEL, DOBGains(printed_observer_gains=True)), "paper", [0],
                  max_episode_steps=1500)
    assert bad.terminated  # the estimate grows until control is lost
    late = bad.time > 4.0
    assert np.abs(bad.disturbance_estimate[late]).max() > 50 * np.abs(
        bad.disturbance[late, 3:]).max()


# --- deviation (docs/paper-model.md): the basis functions ----------------------------------------


def test_literal_basis_duplicates_and_cannot_represent_linear_velocity_terms():
    rng = np.random.default_rng(0)
    x, v = rng.normal(size=(400, 3)), rng.normal(size=(400, 3))
    lit = literal_basis(x, v, 1000.0)
    assert lit.shape[1] == 27
    assert np.linalg.matrix_rank(lit) == 22  # 27 entries, 22 distinct
    a_v = np.array([[0.25, 1, 3], [1, 5, 1], [1, 1, 0.1]])
    target = v @ a_v.T  # the velocity coupling of (70)
    for basis, ok in ((lit, False), (clean_basis(x, v), True)):
        coef, *_ = np.linalg.lstsq(basis, target, rcond=None)
        resid = np.abs(basis @ coef - target).max()
        assert (resid < 1e-9) == ok
    assert clean_basis(x, v).shape[1] == 28 and np.linalg.matrix_rank(clean_basis(x, v)) == 28


def test_euler_from_rotmat_matches_the_env():
    e = np.array([[0.3, -0.2, 2.5], [-0.1, 0.4, -3.0]])
    np.testing.assert_allclose(euler_from_rotmat(quat_to_rotmat(quat_from_euler(e))), e,
                               atol=1e-12)
