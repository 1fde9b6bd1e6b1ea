"""Cascaded PID: position (PID) -> attitude (P) -> body rates (P), with gravity and
nominal-mass feed-forward, anti-windup, and the DOB controller's reference option.

The baseline a user of gym-pybullet-drones would expect (its ``DSLPIDControl`` is
the same cascade). Outer loop: ``a = p_ref'' - Kp e - Kd e' - Ki int(e)`` and
``u = m_ff (a + g e3)`` with ``m_ff = M + M_Delta^max`` (the vehicle as it starts);
the integral absorbs the mass lost by drainage. ``u`` gives thrust and
roll/pitch commands (:func:`baselines.common.attitude_command`); the attitude
loop commands body rates ``omega_d = E^-1 K_att (Theta_cmd - Theta)`` and the rate
loop the torque ``tau = J K_rate (omega_d - omega) + omega x J omega``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baselines.common import (
    Controller,
    NominalModel,
    Observation,
    euler_from_rotmat,
    euler_rate_matrix,
    wrap_angle,
)
from hauq_env.params import check_range

__all__ = ["PIDGains", "PIDController"]


@dataclass(frozen=True)
class PIDGains:
    """Gains of the cascaded PID (per axis x, y, z or roll, pitch, yaw).

    The position gains put the closed-loop poles of ``s^3 + kd s^2 + kp s + ki`` at
    -3 (x, y) and -4 rad/s (z), triple.

    Attributes:
        kp: position gains [1/s^2].
        kd: velocity gains [1/s].
        ki: integral gains [1/s^3].
        integral_limit: bound of ``Ki int(e)`` per axis [m/s^2] (anti-windup).
        k_att: attitude gains [1/s].
        k_rate: rate gains [1/s].
        max_tilt: largest commanded tilt [rad].
        min_thrust_frac: smallest commanded vertical force as a share of the dry weight.
        reference_duration: minimum-jerk climb time [s]; 0 = step set-point.
    """

    kp: tuple[float, float, float] = (27.0, 27.0, 48.0)
    kd: tuple[float, float, float] = (9.0, 9.0, 12.0)
    ki: tuple[float, float, float] = (27.0, 27.0, 64.0)
    integral_limit: float = 6.0
    k_att: tuple[float, float, float] = (10.0, 10.0, 5.0)
    k_rate: tuple[float, float, float] = (25.0, 25.0, 12.0)
    max_tilt: float = 0.5
    min_thrust_frac: float = 0.2
    reference_duration: float = 1.5

    def __post_init__(self) -> None:
        for name in ("kp", "kd", "ki", "k_att", "k_rate"):
            for k, v in enumerate(getattr(self, name)):
                check_range(f"{name}[{k}]", v, 0.0, 1e4)
        check_range("integral_limit", self.integral_limit, 0.0, 100.0)
        check_range("max_tilt", self.max_tilt, 0.0, 1.4, low_inclusive=False)
        check_range("min_thrust_frac", self.min_thrust_frac, 0.0, 1.0, low_inclusive=False)
        check_range("reference_duration", self.reference_duration, 0.0, 60.0)


class PIDController(Controller):
    """Cascaded PID on the env's observation and the nominal model.

    Args:
        model: nominal parameters.
        gains: :class:`PIDGains`.
    """

    def __init__(self, model: NominalModel, gains: PIDGains | None = None) -> None:
        self.gains = gains or PIDGains()
        super().__init__(model, self.gains.reference_duration)
        self._kp, self._kd, self._ki = (np.asarray(v) for v in (self.gains.kp, self.gains.kd,
                                                                 self.gains.ki))
        self._katt, self._krate = np.asarray(self.gains.k_att), np.asarray(self.gains.k_rate)

    def _allocate(self, n: int) -> None:
        super()._allocate(n)
        self._integral = np.zeros((n, 3))

    def _start(self, rows: np.ndarray, obs: Observation) -> None:
        super()._start(rows, obs)
        self._integral[rows] = 0.0

    def _forces(self, obs: Observation) -> np.ndarray:
        m, g = self.model, self.gains
        dt = m.control_dt
        r, dr, ddr = self._reference()
        e = obs.pos_error - r
        de = obs.velocity - dr
        acc = ddr - self._kp * e - self._kd * de - self._ki * self._integral
        acc[:, 2] += m.gravity
        u = m.full_mass * acc
        extra = self._extra_force(obs)
        if extra is not None:
            u = u + extra
        thrust, cmd = self._thrust_attitude(u, g.max_tilt, g.min_thrust_frac)
        # Anti-windup: integrate only while the thrust is not at a limit, and bound it.
        free = (thrust < 4.0 * m.max_rotor_force) & (u[:, 2] > g.min_thrust_frac * m.dry_mass
                                                     * m.gravity)
        self._integral[free] += e[free] * dt
        bound = g.integral_limit / np.maximum(self._ki, 1e-12)
        self._integral = np.clip(self._integral, -bound, bound)
        euler = euler_from_rotmat(obs.rotmat)
        err = wrap_angle(cmd - euler)
        euler_rate_d = self._katt * err
        omega_d = np.linalg.solve(euler_rate_matrix(euler), euler_rate_d[..., None])[..., 0]
        j = m.inertia
        w = obs.rates
        torque = (self._krate * (omega_d - w)) @ j.T + np.cross(w, w @ j.T)
        extra = self._extra_torque(obs)
        if extra is not None:
            torque = torque + extra
        self._cmd = cmd
        self._k += 1
        return self._allocate_forces(thrust, torque)

    def _extra_force(self, obs: Observation) -> np.ndarray | None:
        """A force added to the outer loop's ``u`` (n, 3) [N, world], or ``None`` (the
        hook of an augmenting controller, :mod:`baselines.l1`)."""
        return None

    def _extra_torque(self, obs: Observation) -> np.ndarray | None:
        """A torque added to the rate loop's (n, 3) [N m, body], or ``None``."""
        return None

    def diagnostics(self) -> dict[str, np.ndarray]:
        return {"attitude_command": self._cmd.copy()}
