"""What the reference controllers share: the nominal model they may know, the policy
protocol, observation parsing, Euler kinematics, the reference trajectory, the
command filter, thrust/attitude extraction and the force -> action map.

Controllers see only the env's observation (see ``hauq_env.envs.task``) and a
:class:`NominalModel`; never the simulator's state or ``info``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg

from hauq_env.envs import task
from hauq_env.params import VehicleParams, check_range
from hauq_env.sim.mixer import allocate, force_to_action

__all__ = [
    "NominalModel",
    "Controller",
    "Observation",
    "parse_observation",
    "euler_from_rotmat",
    "euler_rate_matrix",
    "euler_rate_matrix_dot",
    "MinimumJerkReference",
    "CommandFilter",
    "attitude_command",
    "wrap_angle",
]


@dataclass(frozen=True)
class NominalModel:
    """The nominal parameters a controller may use.

    Attributes:
        dry_mass: M [kg].
        max_water_mass: M_Delta^max [kg].
        inertia: nominal (dry) inertia J, ``(3, 3)`` [kg m^2].
        arm_length: l [m].
        yaw_coefficient: C [m].
        max_rotor_force: F_max [N] (the lower limit is 0).
        gravity: g [m/s^2].
        control_dt: control period [s].
    """

    dry_mass: float
    max_water_mass: float
    inertia: np.ndarray
    arm_length: float
    yaw_coefficient: float
    max_rotor_force: float
    gravity: float
    control_dt: float

    @classmethod
    def from_vehicle(cls, vehicle: VehicleParams, control_dt: float = 0.01) -> NominalModel:
        """The nominal model of a vehicle parameter set."""
        check_range("control_dt", control_dt, 0.0, 1.0, low_inclusive=False)
        return cls(
            dry_mass=vehicle.dry_mass,
            max_water_mass=vehicle.max_water_mass,
            inertia=vehicle.inertia_matrix.copy(),
            arm_length=vehicle.arm_length,
            yaw_coefficient=vehicle.yaw_coefficient,
            max_rotor_force=vehicle.max_rotor_force,
            gravity=vehicle.gravity,
            control_dt=control_dt,
        )

    @classmethod
    def from_metadata(cls, metadata: dict[str, Any]) -> NominalModel:
        """The nominal model an env's ``metadata`` publishes (its nominal ``vehicle`` and
        ``control_dt``: :func:`hauq_env.envs.simulation.nominal_metadata`)."""
        return cls.from_vehicle(metadata["vehicle"], metadata["control_dt"])

    @classmethod
    def from_env(cls, env: Any) -> NominalModel:
        """The nominal model of an env (single or vector, wrapped or not), from what it
        publishes in its ``metadata``: never its state or the episode's draw."""
        return cls.from_metadata(env.metadata)

    @classmethod
    def from_scenario(cls, scenario: str | Any) -> NominalModel:
        """The nominal model of an env made with ``scenario`` (a name or config) and
        default arguments, without building the env."""
        from hauq_env.envs.simulation import scenario_metadata

        return cls.from_metadata(scenario_metadata(scenario))

    @property
    def full_mass(self) -> float:
        """M + M_Delta^max [kg]."""
        return self.dry_mass + self.max_water_mass


@dataclass
class Observation:
    """An observation batch split into named parts (``n`` envs)."""

    pos_error: np.ndarray  # (n, 3) p - p_target [m]
    velocity: np.ndarray  # (n, 3) [m/s]
    rotmat: np.ndarray  # (n, 3, 3) body -> world
    rates: np.ndarray  # (n, 3) body rates [rad/s]
    prev_action: np.ndarray  # (n, 4) clipped action applied over the last step


def parse_observation(obs: np.ndarray) -> Observation:
    """Split ``(n, OBS_DIM)`` observations into their named parts (float64)."""
    o = np.asarray(obs, dtype=np.float64)
    return Observation(
        pos_error=o[:, task.OBS_POS_ERROR],
        velocity=o[:, task.OBS_VEL],
        rotmat=o[:, task.OBS_ROTMAT].reshape(-1, 3, 3),
        rates=o[:, task.OBS_RATE],
        prev_action=o[:, task.OBS_PREV_ACTION],
    )


def euler_from_rotmat(r: np.ndarray) -> np.ndarray:
    """ZYX Euler angles (roll, pitch, yaw) [rad] of ``(n, 3, 3)`` rotations, ``(n, 3)``."""
    roll = np.arctan2(r[:, 2, 1], r[:, 2, 2])
    pitch = -np.arcsin(np.clip(r[:, 2, 0], -1.0, 1.0))
    yaw = np.arctan2(r[:, 1, 0], r[:, 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def euler_rate_matrix(euler: np.ndarray) -> np.ndarray:
    """``E(Theta)`` with ``Theta_dot = E omega`` (the paper's ``R_Theta``), ``(n, 3, 3)``."""
    sp, cp = np.sin(euler[:, 0]), np.cos(euler[:, 0])
    ct = np.cos(euler[:, 1])
    ct = np.where(np.abs(ct) < 1e-6, np.copysign(1e-6, ct), ct)
    tt = np.sin(euler[:, 1]) / ct
    e = np.zeros((euler.shape[0], 3, 3))
    e[:, 0, 0] = 1.0
    e[:, 0, 1], e[:, 0, 2] = sp * tt, cp * tt
    e[:, 1, 1], e[:, 1, 2] = cp, -sp
    e[:, 2, 1], e[:, 2, 2] = sp / ct, cp / ct
    return e


def euler_rate_matrix_dot(euler: np.ndarray, euler_rate: np.ndarray) -> np.ndarray:
    """Time derivative of :func:`euler_rate_matrix` along ``euler_rate``, ``(n, 3, 3)``."""
    sp, cp = np.sin(euler[:, 0]), np.cos(euler[:, 0])
    st, ct = np.sin(euler[:, 1]), np.cos(euler[:, 1])
    ct = np.where(np.abs(ct) < 1e-6, np.copysign(1e-6, ct), ct)
    tt, c2 = st / ct, ct * ct
    dphi, dth = euler_rate[:, 0], euler_rate[:, 1]
    d = np.zeros((euler.shape[0], 3, 3))
    d[:, 0, 1] = cp * tt * dphi + sp / c2 * dth
    d[:, 0, 2] = -sp * tt * dphi + cp / c2 * dth
    d[:, 1, 1] = -sp * dphi
    d[:, 1, 2] = -cp * dphi
    d[:, 2, 1] = cp / ct * dphi + sp * st / c2 * dth
    d[:, 2, 2] = -sp / ct * dphi + cp * st / c2 * dth
    return d


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class MinimumJerkReference:
    """A feasible climb from the start to the target (the paper's "slowly climbing").

    In the error coordinates of the observation: the reference error goes from the
    first observed position error ``e0`` to 0 along a minimum-jerk (quintic) profile
    of the given duration, with zero velocity and acceleration at both ends.
    ``duration = 0`` is the paper's literal step set-point (the target at once).

    Args:
        duration: climb time [s] (>= 0).
    """

    def __init__(self, duration: float) -> None:
        check_range("reference_duration", duration, 0.0, 60.0)
        self.duration = float(duration)

    def __call__(self, e0: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                np.ndarray]:
        """Reference position error, velocity, acceleration at times ``t`` (n,), each ``(n, 3)``."""
        if self.duration == 0.0:
            z = np.zeros_like(e0)
            return z, z.copy(), z.copy()
        tau = np.clip(t / self.duration, 0.0, 1.0)[:, None]
        s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / self.duration
        dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / self.duration**2
        return e0 * (1.0 - s), -e0 * ds, -e0 * dds


class CommandFilter:
    """Critically damped second-order filter per axis: ``Theta_d'' = w^2 (u - Theta_d) -
    2 w Theta_d'``, discretised exactly (zero-order hold) at the control period.

    Produces ``Theta_d, Theta_d', Theta_d''`` from the raw attitude command (the
    paper uses them in (48) without saying where they come from).

    Args:
        bandwidth: w [rad/s] (> 0).
        dt: control period [s].
    """

    def __init__(self, bandwidth: float, dt: float) -> None:
        check_range("filter_bandwidth", bandwidth, 0.0, 1e4, low_inclusive=False)
        w = float(bandwidth)
        a = np.array([[0.0, 1.0], [-w * w, -2.0 * w]])
        b = np.array([[0.0], [w * w]])
        m = scipy.linalg.expm(np.block([[a, b], [np.zeros((1, 3))]]) * dt)
        self._ad, self._bd = m[:2, :2], m[:2, 2]
        self._a, self._b = a, b[:, 0]

    def step(self, state: np.ndarray, command: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``state`` (n, 3, 2) = (value, rate) by one period toward ``command`` (n, 3).

        Returns:
            The new state and the acceleration ``Theta_d''`` (n, 3) at the new state.
        """
        new = state @ self._ad.T + command[..., None] * self._bd
        acc = new @ self._a[1] + command * self._b[1]
        return new, acc


def attitude_command(
    u: np.ndarray, yaw: np.ndarray, max_tilt: float, min_thrust: float, max_thrust: float
) -> tuple[np.ndarray, np.ndarray]:
    """Collective thrust and roll/pitch commands from a desired force (docs/paper-model.md).

    With ``u = T R(phi, theta, psi) e3``: ``phi = asin((ux s_psi - uy c_psi) / T)``,
    ``theta = atan2(ux c_psi + uy s_psi, uz)``. Guards: ``uz >= min_thrust`` (the
    attitude command would flip otherwise), the tilt of ``u`` at most ``max_tilt``
    (horizontal part scaled down), ``T <= max_thrust``.

    Args:
        u: ``(n, 3)`` desired force, world frame [N].
        yaw: ``(n,)`` desired yaw [rad].
        max_tilt: [rad]. min_thrust, max_thrust: [N].

    Returns:
        ``T`` (n,) [N] and ``(phi, theta, psi)`` commands (n, 3) [rad].
    """
    u = np.array(u, dtype=np.float64)
    u[:, 2] = np.maximum(u[:, 2], min_thrust)
    horiz = np.hypot(u[:, 0], u[:, 1])
    limit = u[:, 2] * math.tan(max_tilt)
    scale = np.where(horiz > limit, limit / np.maximum(horiz, 1e-12), 1.0)
    u[:, :2] *= scale[:, None]
    thrust = np.linalg.norm(u, axis=1)
    cy, sy = np.cos(yaw), np.sin(yaw)
    roll = np.arcsin(np.clip((u[:, 0] * sy - u[:, 1] * cy) / thrust, -1.0, 1.0))
    pitch = np.arctan2(u[:, 0] * cy + u[:, 1] * sy, u[:, 2])
    return np.minimum(thrust, max_thrust), np.stack([roll, pitch, yaw], axis=-1)


class Controller:
    """Base of the reference controllers: stable-baselines3's prediction protocol.

    ``predict(observation, state=None, episode_start=None, deterministic=True)``
    takes one observation ``(OBS_DIM,)`` or a batch ``(n, OBS_DIM)`` and returns
    ``(action, state)``; the controller's own memory (reference clock, filters,
    observer, adaptive weights) is kept per env inside the object, so ``state`` is
    returned unchanged. A new episode starts for the rows where ``episode_start``
    is true (as SB3's ``evaluate_policy`` passes it), after :meth:`reset`, and
    whenever the batch size changes.
    """

    def __init__(self, model: NominalModel, reference_duration: float) -> None:
        self.model = model
        self._ref = MinimumJerkReference(reference_duration)
        self._n = 0

    def reset(self) -> None:
        """Forget everything: the next call starts new episodes in every env."""
        self._n = 0

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs = np.atleast_2d(obs)
        if obs.ndim != 2 or obs.shape[1] != task.OBS_DIM:
            raise ValueError(
                f"observation has shape {np.shape(observation)}; expected ({task.OBS_DIM},) "
                f"or (n, {task.OBS_DIM})"
            )
        if not np.isfinite(obs).all():
            raise ValueError("observation contains NaN or inf")
        n = obs.shape[0]
        if n != self._n:
            self._allocate(n)
            self._n = n
            starts = np.ones(n, dtype=bool)
        else:
            starts = np.zeros(n, dtype=bool)
        if episode_start is not None:
            es = np.asarray(episode_start, dtype=bool).reshape(-1)
            if es.shape != (n,):
                raise ValueError(f"episode_start has shape {es.shape}; expected ({n},)")
            starts |= es
        parsed = parse_observation(obs)
        if starts.any():
            self._start(starts, parsed)
        forces = self._forces(parsed)
        action = force_to_action(forces, self.model.max_rotor_force).astype(np.float32)
        return (action[0] if single else action), state

    def diagnostics(self) -> dict[str, np.ndarray]:
        """Per-env internals of the last ``predict`` for logging (may be empty)."""
        return {}

    # --- subclass hooks (extend with super()) ------------------------------------------
    def _allocate(self, n: int) -> None:
        """Per-env memory for a batch of ``n``: step counter, start error, yaw to hold."""
        self._k = np.zeros(n, dtype=np.int64)
        self._e0 = np.zeros((n, 3))
        self._yaw_d = np.zeros(n)
        self._cmd = np.zeros((n, 3))

    def _start(self, rows: np.ndarray, obs: Observation) -> None:
        """New episodes in ``rows``: the reference starts at the observed position error,
        the yaw seen at the start is held."""
        self._k[rows] = 0
        self._e0[rows] = obs.pos_error[rows]
        self._yaw_d[rows] = euler_from_rotmat(obs.rotmat[rows])[:, 2]

    def _forces(self, obs: Observation) -> np.ndarray:
        raise NotImplementedError

    def _reference(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The reference error, velocity, acceleration of every env at its own clock."""
        return self._ref(self._e0, self._k * self.model.control_dt)

    def _thrust_attitude(self, u: np.ndarray, max_tilt: float,
                         min_thrust_frac: float) -> tuple[np.ndarray, np.ndarray]:
        """:func:`attitude_command` with the nominal limits and the held yaw."""
        m = self.model
        return attitude_command(u, self._yaw_d, max_tilt, min_thrust_frac * m.dry_mass * m.gravity,
                                4.0 * m.max_rotor_force)

    def _allocate_forces(self, thrust: np.ndarray, torque: np.ndarray) -> np.ndarray:
        m = self.model
        wrench = np.concatenate([thrust[:, None], torque], axis=1)
        return allocate(wrench, m.arm_length, m.yaw_coefficient, m.max_rotor_force)
