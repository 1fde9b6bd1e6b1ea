"""The paper's disturbance-observer-based robust adaptive take-off controller.

Every piece of Section 2, with the corrections listed in ``docs/paper-model.md``
(each checked in ``tests/test_dob.py``); equation numbers are the paper's.

Position loop, eq. (15)-(18) and (36), rewritten for world z up (docs/paper-model.md,
which flips the gravity feed-forward to ``+g e3``) and with a feasible reference
``p_r(t)`` (docs/paper-model.md; the errors are taken to the reference, whose
derivatives enter ``eta2*`` and its derivative)::

    e1 = p - p_r,  eta2* = p_r' - K1 e1,  e2 = p' - eta2*
    d(eta2*)/dt = p_r'' - K1 (p' - p_r')
    u = (M + M_D^max) (-(K2 + 1/(2 eps1^2) + 1/(2 eps2^2)) e2 - e1 + g e3 + d(eta2*)/dt)
        - Omega_hat^T Phi(eta)                                           (18), (36)
    Omega_hat' = Gamma (Phi e2^T - K3 Omega_hat)      (18) + a diagonal gain Gamma

Thrust and attitude command from ``u`` (after (36)), with guards (docs/paper-model.md);
a critically damped command filter gives ``Theta_d, Theta_d', Theta_d''``.

Attitude loop, eq. (40)-(48), with ``zeta2*' = -a1 zeta2`` and the robust gain
``eps3`` (docs/paper-model.md)::

    zeta1 = Theta - Theta_d,  zeta2 = Theta' - Theta_d',  zeta2* = -a1 zeta1,
    e_z = zeta2 - zeta2*
    v = -zeta1 - Xi_hat^T W + Theta_d'' - a1 zeta2 - (a2 + 1/(2 eps3^2)) e_z - Delta_hat
    tau = J R_Theta^-1 (v - R_Theta' omega) + omega x J omega                   (48)
    Xi_hat' = Gamma_a (W e_z^T - a3 Xi_hat)                                    (48)

The nominal Euler acceleration is the exact rigid-body one,
``Theta'' = R_Theta' omega + R_Theta J^-1 (tau - omega x J omega)``, rather than the
small-angle form of (12); whatever the nominal model leaves out is in the lumped
disturbance ``Delta`` that the observer estimates.

Disturbance observer, eq. (43): a 4th-order extended-state observer of the Euler
rates per axis (its error dynamics are those of (44)-(47); observing ``Theta'``
instead of ``e_z`` differs only by terms the controller knows), implemented as a
discrete predictor-corrector: predict with the torque actually applied (read from
the observation's previous action, i.e. after clipping), correct with the newly
measured rates. Gains: all four error poles at ``-omega_o`` (``(A, B, C, D) =
(4 w, 6 w^2, 4 w^3, w^4)``), mapped to ``exp(-omega_o dt)`` in discrete time. The
printed gains (74) are available (``printed_observer_gains=True``): they are
unstable (docs/paper-model.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from itertools import combinations_with_replacement
from typing import Any

import numpy as np

from baselines.common import (
    CommandFilter,
    Controller,
    NominalModel,
    Observation,
    euler_from_rotmat,
    euler_rate_matrix,
    euler_rate_matrix_dot,
    wrap_angle,
)
from hauq_env.params import check_range
from hauq_env.sim.mixer import action_to_force, mixer_matrix

__all__ = [
    "DOBGains",
    "DOBController",
    "PHYSICAL_DOB_GAINS",
    "PRINTED_OBSERVER_GAINS",
    "bandwidth_gains",
    "observer_matrix",
    "discrete_observer",
    "clean_basis",
    "literal_basis",
    "make_dob",
]

#: The observer gains (A, B, C, D) printed in eq. (74) (diagonal, equal per axis).
PRINTED_OBSERVER_GAINS = (1.0, 1.0, 100.0, 0.001)


def bandwidth_gains(omega: float) -> tuple[float, float, float, float]:
    """``(A, B, C, D)`` placing all four observer error poles at ``-omega`` [rad/s]."""
    return 4 * omega, 6 * omega**2, 4 * omega**3, omega**4


def observer_matrix(a: float, b: float, c: float, d: float) -> np.ndarray:
    """The error matrix of eq. (46) for scalar gains (one axis), ``(4, 4)``."""
    return np.array(
        [
            [-a, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [(c - b * a) * a - d, b * a - c, -b, 0.0],
        ]
    )


def discrete_observer(gains: tuple[float, float, float, float], dt: float):
    """Discrete predictor-corrector form of the 4th-order observer.

    The model per axis is the chain ``y' = u + Delta, Delta' = z1, z1' = z2, z2' = 0``
    (``y`` the measured Euler rate, ``u`` the known model acceleration), discretised
    exactly; the corrector gain ``K`` places the eigenvalues of ``(I - K H) Phi`` at
    ``exp(lambda_i dt)``, the images of the roots of ``s^4 + A s^3 + B s^2 + C s + D``
    (the characteristic polynomial of (46)), by Ackermann's formula.

    Returns:
        ``(Phi (4, 4), G (4,), K (4,), poles (4,) complex)``; predict
        ``x- = Phi x + G u``, correct ``x = x- + K (y - x-[0])``.
    """
    phi = np.array(
        [
            [1.0, dt, dt**2 / 2, dt**3 / 6],
            [0.0, 1.0, dt, dt**2 / 2],
            [0.0, 0.0, 1.0, dt],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )
    g = np.array([dt, 0.0, 0.0, 0.0])
    roots = np.roots([1.0, *gains])
    poles = np.exp(roots * dt)
    coeffs = np.real(np.poly(poles))  # characteristic polynomial of (I - K H) Phi
    h_phi = phi[0]  # H Phi with H = [1, 0, 0, 0]
    obs = np.vstack([h_phi @ np.linalg.matrix_power(phi, k) for k in range(4)])
    p_phi = sum(c * np.linalg.matrix_power(phi, 4 - k) for k, c in enumerate(coeffs))
    k_gain = p_phi @ np.linalg.solve(obs, np.array([0.0, 0.0, 0.0, 1.0]))
    # (I - K H) Phi = Phi - K (H Phi): Ackermann on the pair (Phi, H Phi).
    return phi, g, k_gain, poles


def clean_basis(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Constant, linear and all quadratic monomials of ``(x, y)`` (docs/paper-model.md).

    Args:
        x, y: ``(n, 3)`` each.

    Returns:
        ``(n, 28)``: 1, the 6 coordinates, the 21 products ``v_i v_j`` (i <= j).
    """
    v = np.concatenate([x, y], axis=1)
    quad = [v[:, i] * v[:, j] for i, j in combinations_with_replacement(range(6), 2)]
    return np.column_stack([np.ones(len(v)), v, *quad])


def literal_basis(x: np.ndarray, y: np.ndarray, position_scale: float) -> np.ndarray:
    """The basis of eq. (71) as printed (Phi: 24 entries, W: 27 with the duplicate-free
    tail; see docs/paper-model.md), ``x`` divided by ``position_scale`` (the paper's 1000).

    Returns:
        ``(n, 27)``: the printed list ``[x^2 (3), y^2 (3), x1x2, x1x3, x2y1, x2y2, x2y3,
        x1y1, x1y2, x1y3, x2y1, x2y2, x2y3, x3y1, x3y2, x3y3, y1y2, y1y3, y2y3, x1x2,
        x1x3, x2x3, 1]`` (duplicates included).
    """
    a = x / position_scale
    b = y
    cols = [a[:, 0] ** 2, a[:, 1] ** 2, a[:, 2] ** 2, b[:, 0] ** 2, b[:, 1] ** 2, b[:, 2] ** 2,
            a[:, 0] * a[:, 1], a[:, 0] * a[:, 2]]
    cols += [a[:, 1] * b[:, k] for k in range(3)]
    cols += [a[:, 0] * b[:, k] for k in range(3)]
    cols += [a[:, 1] * b[:, k] for k in range(3)]
    cols += [a[:, 2] * b[:, k] for k in range(3)]
    cols += [b[:, 0] * b[:, 1], b[:, 0] * b[:, 2], b[:, 1] * b[:, 2]]
    cols += [a[:, 0] * a[:, 1], a[:, 0] * a[:, 2], a[:, 1] * a[:, 2], np.ones(len(a))]
    return np.column_stack(cols)


@dataclass(frozen=True)
class DOBGains:
    """Gains and options of :class:`DOBController` (the paper gives none of K1-K3,
    eps1-eps3, a1-a3; the observer gains it prints are unstable).

    Attributes:
        k1: K1 [1/s]; Theorem 1's bound is redone in docs/paper-model.md (< 7.14 for
            M = 7, M_D^max = 2); K1 = 1 settles too slowly.
        k2: K2 [1/s].
        eps1, eps2: robust gains [-] (they add ``1/(2 eps^2)`` to K2).
        k3: sigma-modification leak of Omega_hat [1/s].
        gamma_position: adaptation gain Gamma of Omega_hat (added; unit gain barely moves).
        gamma_bias: the gain of Omega_hat's constant basis element (Gamma is diagonal):
            the bias estimate that removes the steady offset left by the
            ``M + M_D^max`` scaling once the water is gone (docs/paper-model.md); a high
            gain on every element excites the quadratic terms after a gust.
        a1, a2: attitude gains [1/s]; eps3: robust gain [-].
        a3: sigma-modification leak of Xi_hat [1/s].
        gamma_attitude: adaptation gain of Xi_hat.
        observer_bandwidth: omega_o [rad/s], all observer poles at ``-omega_o``.
        filter_bandwidth: command filter bandwidth [rad/s].
        reference_duration: minimum-jerk climb time [s]; 0 reproduces the paper's step.
        max_tilt: largest commanded tilt [rad].
        min_thrust_frac: smallest vertical force as a share of the dry weight.
        use_observer: False switches the observer off (Delta_hat = 0; ablation).
        use_adaptation: False freezes Omega_hat and Xi_hat at 0 (ablation).
        printed_observer_gains: use (74)'s (A, B, C, D) = (1, 1, 100, 0.001).
        literal_basis: use (71)'s basis with positions divided by 1000.
        actuator_time_constant: tau of a first-order rotor lag the observer predicts
            with [s] (0: ideal rotors, as the paper assumes). The observer then uses the
            step-averaged force of the lagged rotors, not the command.
    """

    k1: float = 6.0
    k2: float = 12.0
    eps1: float = 1.0
    eps2: float = 1.0
    k3: float = 0.001
    gamma_position: float = 5.0
    gamma_bias: float = 100.0
    a1: float = 20.0
    a2: float = 20.0
    eps3: float = 1.0
    a3: float = 0.05
    gamma_attitude: float = 1.0
    observer_bandwidth: float = 30.0
    filter_bandwidth: float = 30.0
    reference_duration: float = 1.5
    max_tilt: float = 0.5
    min_thrust_frac: float = 0.2
    use_observer: bool = True
    use_adaptation: bool = True
    printed_observer_gains: bool = False
    literal_basis: bool = False
    actuator_time_constant: float = 0.0

    def __post_init__(self) -> None:
        for name in ("k1", "k2", "a1", "a2", "observer_bandwidth", "filter_bandwidth",
                     "eps1", "eps2", "eps3"):
            check_range(name, getattr(self, name), 0.0, 1e4, low_inclusive=False)
        for name in ("k3", "a3", "gamma_position", "gamma_bias", "gamma_attitude"):
            check_range(name, getattr(self, name), 0.0, 1e4)
        check_range("reference_duration", self.reference_duration, 0.0, 60.0)
        check_range("max_tilt", self.max_tilt, 0.0, 1.4, low_inclusive=False)
        check_range("min_thrust_frac", self.min_thrust_frac, 0.0, 1.0, low_inclusive=False)
        check_range("actuator_time_constant", self.actuator_time_constant, 0.0, 1.0)

    @property
    def observer_gains(self) -> tuple[float, float, float, float]:
        """(A, B, C, D) in use."""
        if self.printed_observer_gains:
            return PRINTED_OBSERVER_GAINS
        return bandwidth_gains(self.observer_bandwidth)


#: ``dob-physical``: the paper's controller redesigned for the physical mode
#: (``docs/controllers.md``), the smallest change found that flies it; each change is a design
#: decision from nominal knowledge (the rotor-lag range, the inertia range), none reads
#: the simulator (``benchmarks/physical_dob.py`` undoes them one at a time):
#:
#: - the observer predicts with a 35 ms first-order rotor lag (the middle of the mode's
#:   20-50 ms; with ideal rotors in its model the loop is unstable for every lag);
#: - attitude poles lowered to a1 = a2 = 5 rad/s and the observer raised to 50 rad/s:
#:   :func:`baselines.loop_analysis.pitch_decay_rate` finds the paper's gains unstable
#:   at any lag of 20-50 ms, these stable for true/nominal inertia 1-5 (the submerged
#:   hull's pitch inertia is ~3.7x the dry one) and every lag of the range;
#: - position gains K1 = 3, K2 = 6 (the position loop must stay below the slower
#:   attitude loop), and a 10x smaller leak k3 = 1e-4 (the steady height offset of the
#:   bias estimate is about k3 Omega_hat / K1: ~7 mm with the paper's leak).
PHYSICAL_DOB_GAINS = DOBGains(actuator_time_constant=0.035, a1=5.0, a2=5.0,
                              observer_bandwidth=50.0, k1=3.0, k2=6.0, k3=1e-4)


class DOBController(Controller):
    """The paper's DOB robust adaptive controller (see the module docstring).

    Args:
        model: nominal parameters.
        gains: :class:`DOBGains`.
    """

    def __init__(self, model: NominalModel, gains: DOBGains | None = None) -> None:
        self.gains = g = gains or DOBGains()
        super().__init__(model, g.reference_duration)
        dt = model.control_dt
        self._filter = CommandFilter(g.filter_bandwidth, dt)
        self._phi, self._g, self._kobs, self.observer_poles = discrete_observer(
            g.observer_gains, dt)
        self._basis_dim = 27 if g.literal_basis else 28
        # Exact discrete sigma-modification: X' = Gamma (input - k X) held over dt.
        gammas = np.full(self._basis_dim, g.gamma_position)
        gammas[26 if g.literal_basis else 0] = g.gamma_bias  # the constant element
        leak_gain = [_leak(gm, g.k3, dt) for gm in gammas]
        self._leak_p = np.array([lg[0] for lg in leak_gain])[None, :, None]
        self._gain_p = np.array([lg[1] for lg in leak_gain])[None, :, None]
        self._leak_a, self._gain_a = _leak(g.gamma_attitude, g.a3, dt)
        self._k2_total = g.k2 + 0.5 / g.eps1**2 + 0.5 / g.eps2**2
        self._a2_total = g.a2 + 0.5 / g.eps3**2
        self._j = model.inertia
        self._j_inv = np.linalg.inv(model.inertia)
        self._mix = mixer_matrix(model.arm_length, model.yaw_coefficient)
        tau = g.actuator_time_constant
        # First-order rotor lag over one step: end value and step average of the force.
        self._lag_end = 1.0 if tau == 0.0 else 1.0 - math.exp(-dt / tau)
        self._lag_avg = 1.0 if tau == 0.0 else 1.0 - tau / dt * self._lag_end

    def _basis(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        if self.gains.literal_basis:
            return literal_basis(x, y, 1000.0)
        return clean_basis(x, y)

    def _allocate(self, n: int) -> None:
        super()._allocate(n)
        self._filt = np.zeros((n, 3, 2))
        self._omega_hat = np.zeros((n, self._basis_dim, 3))
        self._xi_hat = np.zeros((n, self._basis_dim, 3))
        self._xobs = np.zeros((n, 3, 4))  # per axis: (Theta', Delta, z1, z2)
        self._prev_w = np.zeros((n, 3))
        self._prev_euler = np.zeros((n, 3))
        self._prev_b_hat = np.zeros((n, 3))
        self._dist_hat = np.zeros((n, 3))
        self._lag_torque = np.zeros((n, 3))
        self._f_hat = np.zeros((n, 4))

    def _start(self, rows: np.ndarray, obs: Observation) -> None:
        super()._start(rows, obs)
        euler = euler_from_rotmat(obs.rotmat[rows])
        self._filt[rows] = 0.0
        self._filt[rows, :, 0] = euler
        self._omega_hat[rows] = 0.0
        self._xi_hat[rows] = 0.0
        self._xobs[rows] = 0.0
        rate = np.einsum("nij,nj->ni", euler_rate_matrix(euler), obs.rates[rows])
        self._xobs[rows, :, 0] = rate
        self._dist_hat[rows] = 0.0
        self._lag_torque[rows] = 0.0
        self._f_hat[rows] = 0.0

    def _nominal_euler_acc(self, euler, w, forces_torque, e_mat, e_rate):
        """Exact rigid-body Euler acceleration for body torque ``forces_torque`` (n, 3)."""
        j, j_inv = self._j, self._j_inv
        wdot = (forces_torque - np.cross(w, w @ j.T)) @ j_inv.T
        edot = euler_rate_matrix_dot(euler, e_rate)
        return np.einsum("nij,nj->ni", e_mat, wdot) + np.einsum("nij,nj->ni", edot, w)

    def _forces(self, obs: Observation) -> np.ndarray:
        """One control step: observer, position law, command filter, attitude law,
        allocation (rotor forces [N], ``(n, 4)``)."""
        euler = euler_from_rotmat(obs.rotmat)
        e_mat = euler_rate_matrix(euler)
        w = obs.rates
        e_rate = np.einsum("nij,nj->ni", e_mat, w)
        delta_hat = self._observe(obs, e_rate)
        thrust, cmd = self._position_law(obs)
        theta_d, d_theta_d, dd_theta_d = self._filter_command(cmd)
        torque, b_hat = self._attitude_law(euler, e_mat, e_rate, w, theta_d, d_theta_d,
                                           dd_theta_d, delta_hat)
        forces = self._allocate_forces(thrust, torque)
        if self.gains.use_observer and self.gains.actuator_time_constant > 0.0:
            self._lag_torque = self._applied_torque(self._f_hat - forces)  # model - command
        self._prev_euler, self._prev_w, self._prev_b_hat = euler, w.copy(), b_hat
        # Lumped torque estimate (body frame, N m), for scoring against the truth, which
        # is relative to ideal rotors at the step's start: the torque the modelled lag
        # takes from this command is part of it.
        lumped = b_hat + delta_hat
        self._dist_hat = (np.linalg.solve(e_mat, lumped[..., None])[..., 0] @ self._j.T
                          + self._lag_torque)
        self._cmd = cmd
        self._k += 1
        return forces

    def _observe(self, obs: Observation, e_rate: np.ndarray) -> np.ndarray:
        """Disturbance observer (43): predict with the applied torque, correct with the
        measured Euler rates; returns the estimate ``delta_hat`` ``(n, 3)``."""
        m, g = self.model, self.gains
        if not g.use_observer:
            return np.zeros((obs.pos_error.shape[0], 3))
        have = self._k > 0  # rows that have taken a step since their episode start
        if have.any():
            # Known model acceleration over the last step: the torque actually applied
            # (the observation's previous action, after the env's clipping) at the
            # state the step started from, plus the adaptive estimate used then.
            command = action_to_force(obs.prev_action[have], m.max_rotor_force)
            f0 = self._f_hat[have]
            applied = f0 + self._lag_avg * (command - f0)
            self._f_hat[have] = f0 + self._lag_end * (command - f0)
            pe, pw = self._prev_euler[have], self._prev_w[have]
            pe_mat = euler_rate_matrix(pe)
            u_known = self._nominal_euler_acc(
                pe, pw, self._applied_torque(applied), pe_mat,
                np.einsum("nij,nj->ni", pe_mat, pw)) + self._prev_b_hat[have]
            x_pred = self._xobs[have] @ self._phi.T + u_known[..., None] * self._g
            innov = e_rate[have] - x_pred[..., 0]
            self._xobs[have] = x_pred + innov[..., None] * self._kobs
        return self._xobs[..., 1]

    def _position_law(self, obs: Observation) -> tuple[np.ndarray, np.ndarray]:
        """Position loop (18)/(36), z up, to the reference, with its adaptive law;
        returns the collective thrust [N] and the attitude command [rad]."""
        m, g = self.model, self.gains
        r, dr, ddr = self._reference()
        e1 = obs.pos_error - r
        eta2_star = dr - g.k1 * e1
        e2 = obs.velocity - eta2_star
        deta2_star = ddr - g.k1 * (obs.velocity - dr)
        phi = self._basis(e1, obs.velocity)
        a_hat = np.einsum("nb,nbk->nk", phi, self._omega_hat)
        acc = -self._k2_total * e2 - e1 + deta2_star
        acc[:, 2] += m.gravity
        u = m.full_mass * acc - a_hat
        thrust, cmd = self._thrust_attitude(u, g.max_tilt, g.min_thrust_frac)
        if g.use_adaptation:
            self._omega_hat = (self._leak_p * self._omega_hat
                               + self._gain_p * phi[:, :, None] * e2[:, None, :])
        return thrust, cmd

    def _filter_command(self, cmd: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Command filter: ``Theta_d, Theta_d', Theta_d''`` (yaw unwrapped)."""
        cmd_cont = cmd.copy()
        cmd_cont[:, 2] = self._filt[:, 2, 0] + wrap_angle(cmd[:, 2] - self._filt[:, 2, 0])
        self._filt, dd_theta_d = self._filter.step(self._filt, cmd_cont)
        return self._filt[..., 0], self._filt[..., 1], dd_theta_d

    def _attitude_law(self, euler: np.ndarray, e_mat: np.ndarray, e_rate: np.ndarray,
                      w: np.ndarray, theta_d: np.ndarray, d_theta_d: np.ndarray,
                      dd_theta_d: np.ndarray, delta_hat: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Attitude law (48) with its adaptive law; returns the body torque [N m] and the
        adaptive estimate ``b_hat``."""
        g = self.gains
        zeta1 = wrap_angle(euler - theta_d)
        zeta2 = e_rate - d_theta_d
        e_z = zeta2 + g.a1 * zeta1
        wb = self._basis(zeta1, zeta2)
        b_hat = np.einsum("nb,nbk->nk", wb, self._xi_hat)
        v = (-zeta1 - b_hat + dd_theta_d - g.a1 * zeta2 - self._a2_total * e_z - delta_hat)
        edot = euler_rate_matrix_dot(euler, e_rate)
        wdot_d = np.linalg.solve(e_mat, (v - np.einsum("nij,nj->ni", edot, w))[..., None])[..., 0]
        torque = wdot_d @ self._j.T + np.cross(w, w @ self._j.T)
        if g.use_adaptation:
            self._xi_hat = (self._leak_a * self._xi_hat
                            + self._gain_a * wb[:, :, None] * e_z[:, None, :])
        return torque, b_hat

    def _applied_torque(self, forces: np.ndarray) -> np.ndarray:
        """Body torque [N m] of rotor forces (n, 4) through the nominal mixer."""
        return forces @ self._mix[1:].T

    def diagnostics(self) -> dict[str, np.ndarray]:
        """``attitude_command`` (n, 3) [rad] and ``disturbance_estimate`` (n, 3): the
        lumped body torque the controller compensated in its last step [N m], relative
        to ideal rotors like the env's ``info["disturbance"]`` (with a rotor-lag model,
        the torque its modelled lag takes from the command is included)."""
        return {"attitude_command": self._cmd.copy(),
                "disturbance_estimate": self._dist_hat.copy()}


def _leak(gamma: float, k: float, dt: float) -> tuple[float, float]:
    """Exact discretisation of ``X' = gamma (input - k X)`` with the input held over dt."""
    if gamma == 0.0:
        return 1.0, 0.0
    if k == 0.0:
        return 1.0, gamma * dt
    leak = math.exp(-gamma * k * dt)
    return leak, (1.0 - leak) / k


def make_dob(model: NominalModel, *, physical: bool = False, **changes: Any) -> DOBController:
    """The registry's factory: the paper-tuned controller with ``changes`` to its gains
    (:class:`DOBGains` fields), or ``physical=True`` for :data:`PHYSICAL_DOB_GAINS`."""
    if physical:
        return DOBController(model, replace(PHYSICAL_DOB_GAINS, **changes))
    return DOBController(model, DOBGains(**changes))
