"""Physics against first principles and an independent integrator (scipy's DOP853)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hauq_env.params import VehicleParams
from hauq_env.sim import paper
from hauq_env.sim.mixer import allocate, mixer_matrix
from hauq_env.sim.paper import PARAM_SLICES, POS, QUAT, RATE, VEL
from hauq_env.sim.rotations import euler_from_quat, quat_from_euler, quat_to_rotmat
from tests.conftest import QUIET, draw_theta, zero_noise

G = 9.8


def _no_disturbance(theta: np.ndarray) -> np.ndarray:
    """Copy of theta with every unknown term off (water and inertia/arm change kept)."""
    th = theta.copy()
    for key in ("velocity_coupling", "rate_coupling", "wave_amplitude", "gust_force_amplitude",
                "gust_torque_amplitude", "force_noise_std", "rate_noise_std", "arm_delta0"):
        th[:, PARAM_SLICES[key]] = 0.0
    return th


@pytest.mark.parametrize("t", [0.0, 0.1, 0.37, 2.0])
def test_hover_thrust_of_current_mass_gives_zero_acceleration(t):
    theta, state, _ = draw_theta("paper")
    theta = _no_disturbance(theta)
    state[:, VEL] = (0.3, -0.2, 0.5)  # any velocity: no drag in this model
    m = VehicleParams().dry_mass + paper.water_mass(np.array([t]), theta)[0]
    forces = np.full((1, 4), m * G / 4.0)
    dx = paper.state_derivative(np.array([t]), state, forces, theta, zero_noise())
    np.testing.assert_allclose(dx[0, VEL], 0.0, atol=1e-12)
    np.testing.assert_allclose(dx[0, RATE], 0.0, atol=1e-12)
    np.testing.assert_allclose(dx[0, POS], state[0, VEL])
    # 1 % less thrust: the vehicle sinks at 1 % of g.
    dx = paper.state_derivative(np.array([t]), state, 0.99 * forces, theta, zero_noise())
    assert dx[0, VEL.start + 2] == pytest.approx(-0.01 * G, rel=1e-9)


def test_zero_thrust_is_free_fall():
    theta, state, _ = draw_theta("paper")
    theta = _no_disturbance(theta)
    state[:, QUAT] = quat_from_euler(np.array([[0.3, -0.2, 1.0]]))  # attitude is irrelevant
    forces = np.zeros((1, 4))
    dx = paper.state_derivative(np.array([0.05]), state, forces, theta, zero_noise())
    np.testing.assert_allclose(dx[0, VEL], (0.0, 0.0, -G), atol=1e-14)
    # RK4 is exact for constant acceleration: z = z0 - g t^2 / 2.
    out = paper.integrate(np.zeros(1), state, forces, theta, zero_noise(), 0.001, 500)
    assert out[0, POS.start + 2] == pytest.approx(state[0, POS.start + 2] - 0.5 * G * 0.25,
                                                  abs=1e-12)


def test_water_mass_follows_exponential_drainage():
    theta, _, _ = draw_theta("paper")
    t = np.linspace(0.0, 3.0, 31)
    th = np.repeat(theta, t.size, axis=0)
    np.testing.assert_allclose(paper.water_mass(t, th), 2.0 * 0.005**t, rtol=1e-13)


def test_water_mass_changes_the_dynamics_exactly_as_m0_b_pow_t():
    """Free vertical motion under constant thrust matches the closed form of 1/(M + m0 b^t)."""
    theta, state, _ = draw_theta("paper")
    theta = _no_disturbance(theta)
    theta[:, PARAM_SLICES["inertia_delta0"]] = 0.0
    f = 30.0
    forces = np.full((1, 4), f)
    h, n = 1e-3, 600
    out = paper.integrate(np.zeros(1), state, forces, theta, zero_noise(), h, n)
    # Independent quadrature of v(t) = int (4 f / (M + m0 b^t) - g) dt, then z.
    ts = np.linspace(0.0, n * h, 60001)
    acc = 4 * f / (7.0 + 2.0 * 0.005**ts) - G
    v = np.concatenate([[0.0], np.cumsum((acc[1:] + acc[:-1]) / 2 * np.diff(ts))])
    z = np.concatenate([[0.0], np.cumsum((v[1:] + v[:-1]) / 2 * np.diff(ts))])
    assert out[0, VEL.start + 2] == pytest.approx(v[-1], abs=1e-6)
    assert out[0, POS.start + 2] - state[0, POS.start + 2] == pytest.approx(z[-1], abs=1e-6)


def _manoeuvre_forces(k: int, t: float, f_hover: float) -> np.ndarray:
    phase = np.array([0.0, 1.3, 2.1, 4.0])
    return (f_hover + 4.0 * np.sin(2 * np.pi * 1.5 * t + phase) + 0.5 * k % 3).reshape(1, 4)


def _solve_ivp_interval(t0, x0, forces, theta, noise, dt):
    def rhs(t, x):
        return paper.state_derivative(np.array([t]), x.reshape(1, -1), forces, theta,
                                         noise)[0]

    sol = solve_ivp(rhs, (t0, t0 + dt), x0, method="DOP853", rtol=1e-12, atol=1e-12)
    assert sol.success
    return sol.y[:, -1]


def test_rk4_matches_dop853_on_a_full_manoeuvre(quiet_paper_theta):
    """The paper's model with all its terms (noise held at fixed draws), forces changing every
    10 ms: RK4 at 1 ms against DOP853 at rtol 1e-12, restarted at each control instant."""
    theta, state, _ = quiet_paper_theta
    theta = theta.copy()
    theta[:, PARAM_SLICES["force_noise_std"]] = 0.5
    theta[:, PARAM_SLICES["rate_noise_std"]] = 0.05
    rng = np.random.default_rng(5)
    x_rk = state.copy()
    x_ref = state[0].copy()
    dt = 0.01
    worst = 0.0
    for k in range(100):
        t = k * dt
        forces = _manoeuvre_forces(k, t, 22.05)
        noise = rng.standard_normal((1, paper.NOISE_DIM))
        x_rk = paper.integrate(np.array([t]), x_rk, forces, theta, noise, 0.001, 10)
        x_ref = _solve_ivp_interval(t, x_ref, forces, theta, noise, dt)
        x_ref[QUAT] /= np.linalg.norm(x_ref[QUAT])
        worst = max(worst, float(np.abs(x_rk[0] - x_ref).max()))
    # A non-trivial manoeuvre: it moved and turned.
    assert np.linalg.norm(x_ref[POS] - state[0, POS]) > 0.1
    assert np.abs(euler_from_quat(x_ref[QUAT][None])[0]).max() > 0.05
    assert worst < 1e-8


def test_rk4_converges_at_fourth_order(quiet_paper_theta):
    theta, state, _ = quiet_paper_theta
    state = state.copy()
    state[:, RATE] = (0.8, -0.5, 0.3)
    state[:, VEL] = (0.2, 0.1, 0.4)
    forces = np.array([[30.0, 18.0, 25.0, 21.0]])
    t_end = 0.4
    ref = _solve_ivp_interval(0.0, state[0], forces, theta, zero_noise(), t_end)
    ref[QUAT] /= np.linalg.norm(ref[QUAT])
    errors = []
    for n in (10, 20, 40, 80):
        out = paper.integrate(np.zeros(1), state, forces, theta, zero_noise(), t_end / n, n)
        errors.append(np.abs(out[0] - ref).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.7) & (orders < 4.3)), (errors, orders)


def test_noise_held_over_the_control_step_does_not_depend_on_the_substep(quiet_paper_theta):
    theta, state, _ = quiet_paper_theta
    theta = theta.copy()
    theta[:, PARAM_SLICES["force_noise_std"]] = math.sqrt(2.0)
    noise = np.random.default_rng(1).standard_normal((1, paper.NOISE_DIM))
    forces = np.full((1, 4), 22.05)
    fine = paper.integrate(np.zeros(1), state, forces, theta, noise, 0.0005, 20)
    coarse = paper.integrate(np.zeros(1), state, forces, theta, noise, 0.002, 5)
    other = paper.integrate(np.zeros(1), state, forces, theta, -noise, 0.001, 10)
    assert np.abs(fine - coarse).max() < 1e-10
    assert np.abs(fine - other).max() > 1e-6  # the noise does act


def test_quaternion_stays_unit_and_rotation_is_right_handed():
    theta, state, _ = draw_theta("paper", **QUIET)
    forces = np.array([[40.0, 5.0, 35.0, 10.0]])
    out = paper.integrate(np.zeros(1), state, forces, theta, zero_noise(), 0.001, 300)
    assert np.linalg.norm(out[0, QUAT]) == pytest.approx(1.0, abs=1e-14)
    r = quat_to_rotmat(out[:, QUAT])[0]
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)


# --- mixer ---------------------------------------------------------------------------------


def test_paper_mixer_is_rank_deficient_and_ours_is_invertible():
    """docs/paper-model.md: [1; L] as printed has rank 3 (roll row = l/C yaw row)."""
    arm, c = 0.5, 1.0
    paper_l = np.array([[-arm, arm, -arm, arm], [arm, arm, -arm, -arm], [-c, c, -c, c]])
    assert np.linalg.matrix_rank(np.vstack([np.ones(4), paper_l])) == 3
    mix = mixer_matrix(arm, c)
    assert np.linalg.matrix_rank(mix) == 4
    np.testing.assert_array_equal(mix[0], np.ones(4))


@pytest.mark.parametrize("axis", [1, 2, 3])
def test_mixer_reproduces_a_pure_torque_demand(axis):
    vp = VehicleParams()
    wrench = np.array([4 * 22.05, 0.0, 0.0, 0.0])
    wrench[axis] = 2.5
    forces = allocate(wrench, vp.arm_length, vp.yaw_coefficient, vp.max_rotor_force)
    np.testing.assert_allclose(mixer_matrix(vp.arm_length, vp.yaw_coefficient) @ forces, wrench,
                               atol=1e-12)
    # ... and the dynamics turn it into J^-1 tau (level, at rest, no water or disturbance).
    theta, state, _ = draw_theta("nominal")
    dx = paper.state_derivative(np.zeros(1), state, forces[None], theta, zero_noise())
    expected = np.linalg.solve(vp.inertia_matrix, wrench[1:])
    np.testing.assert_allclose(dx[0, RATE], expected, atol=1e-12)
    assert np.count_nonzero(np.abs(dx[0, RATE]) > 1e-9) == 1


def test_mixer_saturation_keeps_thrust_and_roll_pitch_over_yaw():
    vp = VehicleParams()
    arm, c, fmax = vp.arm_length, vp.yaw_coefficient, vp.max_rotor_force
    mix = mixer_matrix(arm, c)
    demand = np.array([80.0, 3.0, -2.0, 200.0])  # yaw far beyond what the rotors can give
    f = allocate(demand, arm, c, fmax)
    got = mix @ f
    assert np.all((f >= 0) & (f <= fmax))
    np.testing.assert_allclose(got[:3], demand[:3], atol=1e-9)
    assert 0 < got[3] < demand[3]
    # Roll/pitch beyond the rotor range: scaled, direction kept, forces in range.
    f = allocate(np.array([80.0, 60.0, 0.0, 0.0]), arm, c, fmax)
    got = mix @ f
    assert np.all((f >= -1e-12) & (f <= fmax + 1e-12))
    assert got[1] == pytest.approx(fmax * 2 * arm)  # the most roll torque the rotors can give
    batch = allocate(np.array([demand, [80.0, 0, 0, 0]]), arm, c, fmax)
    assert batch.shape == (2, 4)


# --- the paper's terms --------------------------------------------------------------------


def test_lumped_disturbance_holds_the_paper_terms(quiet_paper_theta):
    theta, state, _ = quiet_paper_theta
    state = state.copy()
    v = np.array([0.1, -0.4, 1.2])
    state[:, VEL] = v
    t = 0.3
    forces = np.array([[20.0, 21.0, 22.0, 23.0]])
    d = paper.lumped_disturbance(np.array([t]), state, forces, theta, zero_noise())[0]
    a_v = np.array([[0.25, 1, 3], [1, 5, 1], [1, 1, 0.1]])
    wave = 0.25 * np.array([np.sin(0.75 * np.pi * t), np.cos(0.75 * np.pi * t),
                            np.cos(0.75 * np.pi * t)])
    gust = 0.0005 * np.sin(0.25 * np.pi * t) * np.ones(3)  # body frame = world at level
    np.testing.assert_allclose(d[:3], a_v @ v + wave + gust, rtol=1e-12)
    # Torque relative to the nominal dry body, at rest: J J_t^-1 (L F + d) - L F, where
    # d = L_Delta F (eq. 69) + Delta_2 (B_w is zero at rest) and J_t = J + J_Delta(t).
    ld = 0.02 * 0.005**t * (20 + 21 - 22 - 23)
    gust_t = 0.0005 * np.cos(0.25 * np.pi * t)
    d_unknown = np.array([ld + gust_t, ld + gust_t, gust_t])
    lf = (mixer_matrix(0.5, 1.0) @ forces[0])[1:]
    j = VehicleParams().inertia_matrix
    jt = j + 0.01 * 0.005**t * np.ones((3, 3))
    np.testing.assert_allclose(d[3:], j @ np.linalg.solve(jt, lf + d_unknown) - lf, rtol=1e-10)
    # Without the inertia change it is exactly the unknown torque.
    th = theta.copy()
    th[:, PARAM_SLICES["inertia_delta0"]] = 0.0
    d = paper.lumped_disturbance(np.array([t]), state, forces, th, zero_noise())[0]
    np.testing.assert_allclose(d[3:], d_unknown, rtol=1e-10)


def test_gust_pulse_is_a_one_minus_cosine_force():
    theta, state, _ = draw_theta("nominal", gust_pulse_amplitude=6.0,
                                 gust_pulse_direction=(0.0, 1.0, 0.0), gust_pulse_start=1.0,
                                 gust_pulse_duration=0.4)
    forces = np.zeros((1, 4))
    for t, expected in [(0.99, 0.0), (1.0, 0.0), (1.1, 3.0), (1.2, 6.0), (1.3, 3.0),
                        (1.4, 0.0), (1.41, 0.0)]:
        d = paper.lumped_disturbance(np.array([t]), state, forces, theta, zero_noise())[0]
        np.testing.assert_allclose(d[:3], [0.0, expected, 0.0], atol=1e-12)
    # Its impulse is a_p T_p / 2, so the velocity it adds to a free-falling body is that / m.
    out = paper.integrate(np.array([0.9]), state, forces, theta, zero_noise(), 0.001, 600)
    assert out[0, VEL.start + 1] == pytest.approx(6.0 * 0.4 / 2 / 7.0, rel=1e-9)


def test_rate_coupling_is_the_papers_euler_rate_term(quiet_paper_theta):
    """eq. (70): R_Theta J^-1 B_w = diag(0.35, 0.10, 0.50) Theta_dot (+ noise)."""
    theta, state, _ = quiet_paper_theta
    state = state.copy()
    euler = np.array([0.2, -0.3, 0.5])
    state[:, QUAT] = quat_from_euler(euler[None])
    w = np.array([0.4, -0.7, 0.2])
    state[:, RATE] = w
    th = _no_disturbance(theta)
    th[:, PARAM_SLICES["rate_coupling"]] = (0.35, 0.10, 0.50)
    th[:, PARAM_SLICES["inertia_delta0"]] = 0.0  # torque relative to J is then B_w alone
    d = paper.lumped_disturbance(np.zeros(1), state, np.zeros((1, 4)), th, zero_noise())[0]
    phi, tht = euler[0], euler[1]
    # Body rates -> Euler rates (ZYX) and back, written out independently here.
    e = np.array([[1, np.sin(phi) * np.tan(tht), np.cos(phi) * np.tan(tht)],
                  [0, np.cos(phi), -np.sin(phi)],
                  [0, np.sin(phi) / np.cos(tht), np.cos(phi) / np.cos(tht)]])
    j = VehicleParams().inertia_matrix
    expected = j @ np.linalg.solve(e, np.diag([0.35, 0.10, 0.50]) @ (e @ w))
    np.testing.assert_allclose(d[3:], expected, rtol=1e-10)


def test_inertia_change_enters_the_rotational_dynamics(quiet_paper_theta):
    theta, state, _ = quiet_paper_theta
    th = _no_disturbance(theta)
    state = state.copy()
    w = np.array([0.5, -0.3, 0.8])
    state[:, RATE] = w
    t = 0.1
    forces = allocate(np.array([88.0, 1.0, -0.5, 0.3]), 0.5, 1.0, 44.1)[None]
    dx = paper.state_derivative(np.array([t]), state, forces, th, zero_noise())
    jt = VehicleParams().inertia_matrix + 0.01 * 0.005**t * np.ones((3, 3))
    tau = np.array([1.0, -0.5, 0.3]) - np.cross(w, jt @ w)
    np.testing.assert_allclose(dx[0, RATE], np.linalg.solve(jt, tau), rtol=1e-10)


def test_centre_of_mass_offset_gives_the_moment_of_the_thrust():
    theta, state, _ = draw_theta("nominal", water_mass0=1.5, drain_base=0.2,
                                 com_offset_per_kg=(0.02, -0.01, 0.0))
    forces = np.full((1, 4), 20.0)
    t = 0.5
    d = paper.lumped_disturbance(np.array([t]), state, forces, theta, zero_noise())[0]
    c = np.array([0.02, -0.01]) * 1.5 * 0.2**t  # c0 b^t
    np.testing.assert_allclose(d[3:], [-c[1] * 80.0, c[0] * 80.0, 0.0], rtol=1e-12)


def test_off_diagonal_velocity_coupling_can_be_removed():
    theta, state, _ = draw_theta("paper", velocity_coupling_offdiag_scale=0.0, **QUIET)
    np.testing.assert_array_equal(theta[0, PARAM_SLICES["velocity_coupling"]],
                                  [0.25, 0, 0, 0, 5.0, 0, 0, 0, 0.1])
    full, _, _ = draw_theta("paper")
    np.testing.assert_array_equal(full[0, PARAM_SLICES["velocity_coupling"]],
                                  [0.25, 1, 3, 1, 5, 1, 1, 1, 0.1])
