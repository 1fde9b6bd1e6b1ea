"""L1-adaptive augmentation of the cascaded PID (:mod:`baselines.pid`).

The architecture of L1 adaptive control (Hovakimyan and Cao, *L1 Adaptive Control
Theory*, SIAM 2010) as it augments a multirotor's baseline controller in the
translational and rotational channels (Wu et al., "L1 Quad: L1 adaptive augmentation of
geometric control for agile quadrotors with performance guarantees", 2023): a state
predictor, a piecewise-constant adaptation law at the control rate and a low-pass filter
whose output is added, with a minus sign, to the baseline's force and torque. The PID is
unchanged; the augmentation removes the part of the dynamics the nominal model does not
have (drained mass, moved centre of mass, waves, gusts, rotor lag) up to the filter's
bandwidth.

Translational channel (world frame, nominal mass ``m = M + M_Delta^max``, the PID's)::

    v' = R e3 T / m - g e3 + sigma / m                      (plant, sigma unknown)
    v_hat[k] = v[k-1] + e^(-a T) (v_hat[k-1] - v[k-1]) + T (R e3 T_a / m - g e3)[k-1]
               + T sigma_hat[k-1] / m                       (predictor)
    sigma_hat[k] = -(m / T) e^(-a T) (v_hat[k] - v[k])      (piecewise-constant law)
    u_ad[k] = -LPF(sigma_hat)[k]                             (first order, cut-off w_c)

with ``T_a`` the thrust the rotors applied over the last step (read from the
observation's previous action, after clipping), ``a`` the predictor pole and ``T`` the
control period. The rotational channel is the same on the body rates with the nominal
inertia ``J`` and ``J w' = tau_a - w x J w + sigma_tau``. Substituting the predictor in
the law gives the closed form the tests check: ``sigma_hat[k] = e^(-a T) sigma[k-1]``,
where ``sigma[k-1] = m ((v[k] - v[k-1]) / T - (R e3 T_a / m - g e3)[k-1])`` is the
disturbance of the last step as the measured velocities show it. At the control rate the
law is therefore a scaled one-step estimate; the filter sets what is compensated (and how
much sensor noise passes): the lower ``w_c``, the slower and the quieter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from baselines.common import NominalModel, Observation
from baselines.pid import PIDController, PIDGains
from hauq_env.params import check_range
from hauq_env.sim.mixer import action_to_force, mixer_matrix

__all__ = ["L1Gains", "L1AdaptivePID", "make_l1", "PHYSICAL_L1_GAINS"]


@dataclass(frozen=True)
class L1Gains:
    """Gains of the L1 augmentation (and the PID it augments). The defaults are those chosen
    for the paper model on training seeds (``benchmarks/l1_gains.py``, docs/controllers.md):
    the force channel at 80 rad/s, the torque channel off (it changed nothing there).

    Attributes:
        pid: the baseline's gains.
        force_pole: predictor pole ``a`` of the translational channel [rad/s].
        force_cutoff: low-pass cut-off ``w_c`` of the force [rad/s]; 0 switches the
            channel off.
        torque_pole: predictor pole of the rotational channel [rad/s].
        torque_cutoff: low-pass cut-off of the torque [rad/s]; 0 switches it off.
        force_limit: bound of the added force per axis, as a share of the nominal weight
            ``m g``.
        torque_limit: bound of the added torque per axis [N m].
        actuator_time_constant: tau of a first-order rotor lag the predictors model [s]
            (0: ideal rotors, the paper model's); they then predict with the modelled
            step-averaged rotor force, not the command (as ``dob-physical`` does).
        engage_after: time since the episode's start before which the filters take no
            input [s] (0: at once). The predictors model a rigid body in air; a hull
            leaving the water (buoyancy, added mass, a pitch inertia up to 3.7 times the
            dry one in the physical mode) is not one, and adapting to it destabilises the
            climb. The reference climb's duration (``pid.reference_duration``) covers it.
        force_period, torque_period: adaptation sampling period ``T_s`` of each law, in
            control steps (the predictors run every step): a longer one divides the
            measurement noise in the estimate by it, at a delay of about ``T_s / 2``.
    """

    pid: PIDGains = field(default_factory=PIDGains)
    force_pole: float = 1.0
    force_cutoff: float = 80.0
    torque_pole: float = 1.0
    torque_cutoff: float = 0.0
    force_limit: float = 0.5
    torque_limit: float = 3.0
    actuator_time_constant: float = 0.0
    engage_after: float = 0.0
    force_period: int = 1
    torque_period: int = 1

    def __post_init__(self) -> None:
        for name in ("force_pole", "torque_pole", "force_cutoff", "torque_cutoff"):
            check_range(name, getattr(self, name), 0.0, 1e4)
        check_range("force_limit", self.force_limit, 0.0, 2.0)
        check_range("torque_limit", self.torque_limit, 0.0, 100.0)
        check_range("actuator_time_constant", self.actuator_time_constant, 0.0, 1.0)
        check_range("engage_after", self.engage_after, 0.0, 60.0)
        for name in ("force_period", "torque_period"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 1000:
                raise ValueError(f"{name}={value!r} must be a whole number of control steps "
                                 "in [1, 1000]")


#: Gains for the physical mode's scenarios (``l1-pid-physical``), chosen on training seeds
#: by ``benchmarks/l1_gains.py`` (docs/controllers.md): the predictors model the 35 ms
#: rotor lag in the middle of the mode's 20-50 ms, the filters start after the 1.5 s climb
#: (the hull is out of the water by then), and the force filter is 16 times slower than
#: the paper model's: the 2 cm/s velocity noise enters the estimate at m / T times its size.
PHYSICAL_L1_GAINS = L1Gains(force_cutoff=5.0, torque_cutoff=30.0, actuator_time_constant=0.035,
                            engage_after=1.5)


class L1AdaptivePID(PIDController):
    """The cascaded PID with the L1 augmentation of both channels.

    Args:
        model: nominal parameters.
        gains: :class:`L1Gains`.
    """

    def __init__(self, model: NominalModel, gains: L1Gains | None = None) -> None:
        self.l1 = gains or L1Gains()
        super().__init__(model, self.l1.pid)
        dt = model.control_dt
        g = self.l1
        self._decay_f = math.exp(-g.force_pole * dt)
        self._decay_t = math.exp(-g.torque_pole * dt)
        # the law at T_s = N T: sigma_hat = -(m / Phi_N) e^(-a N T) v_tilde, with
        # Phi_N = T sum_j e^(-a j T) (the predictor's Euler steps over the period)
        self._law_f = (math.exp(-g.force_pole * dt * g.force_period)
                       / (dt * sum(self._decay_f ** j for j in range(g.force_period))))
        self._law_t = (math.exp(-g.torque_pole * dt * g.torque_period)
                       / (dt * sum(self._decay_t ** j for j in range(g.torque_period))))
        self._alpha_f = 1.0 - math.exp(-self.l1.force_cutoff * dt)
        self._alpha_t = 1.0 - math.exp(-self.l1.torque_cutoff * dt)
        self._mix = mixer_matrix(model.arm_length, model.yaw_coefficient)
        self._j = np.asarray(model.inertia, dtype=np.float64)
        self._j_inv = np.linalg.inv(self._j)
        tau = self.l1.actuator_time_constant
        # first-order rotor lag over one step: end value and step average of the force
        self._lag_end = 1.0 if tau == 0.0 else 1.0 - math.exp(-dt / tau)
        self._lag_avg = 1.0 if tau == 0.0 else 1.0 - tau / dt * self._lag_end

    def _allocate(self, n: int) -> None:
        super()._allocate(n)
        self._v_hat = np.zeros((n, 3))
        self._w_hat = np.zeros((n, 3))
        self._sigma_f = np.zeros((n, 3))  # sigma_hat, world force [N]
        self._sigma_t = np.zeros((n, 3))  # sigma_hat, body torque [N m]
        self._lpf_f = np.zeros((n, 3))
        self._lpf_t = np.zeros((n, 3))
        self._prev_v = np.zeros((n, 3))
        self._prev_w = np.zeros((n, 3))
        self._prev_r = np.zeros((n, 3, 3))
        self._f_hat = np.zeros((n, 4))  # modelled rotor forces [N]

    def _start(self, rows: np.ndarray, obs: Observation) -> None:
        super()._start(rows, obs)
        for a in (self._sigma_f, self._sigma_t, self._lpf_f, self._lpf_t, self._f_hat):
            a[rows] = 0.0
        # the predictors start at the measured state (k = 0: no step to learn from)
        self._v_hat[rows] = obs.velocity[rows]
        self._w_hat[rows] = obs.rates[rows]

    def _forces(self, obs: Observation) -> np.ndarray:
        self._adapt(obs)
        self._prev_v, self._prev_w = obs.velocity.copy(), obs.rates.copy()
        self._prev_r = obs.rotmat.copy()
        return super()._forces(obs)

    def _adapt(self, obs: Observation) -> None:
        """One step of both predictors, laws and filters (envs past their first step)."""
        m, dt = self.model, self.model.control_dt
        go = self._k > 0
        if not go.any():
            return
        command = action_to_force(obs.prev_action, m.max_rotor_force)
        f0 = self._f_hat
        wrench = (f0 + self._lag_avg * (command - f0)) @ self._mix.T  # step-averaged
        f_end = f0 + self._lag_end * (command - f0)
        mass = m.full_mass
        acc = self._prev_r[:, :, 2] * (wrench[:, :1] / mass)  # R e3 T_a / m
        acc[:, 2] -= m.gravity
        v_hat = (self._prev_v + self._decay_f * (self._v_hat - self._prev_v)
                 + dt * (acc + self._sigma_f / mass))
        w = self._prev_w
        jw = w @ self._j.T
        wdot = (wrench[:, 1:] - np.cross(w, jw)) @ self._j_inv.T
        w_hat = (w + self._decay_t * (self._w_hat - w)
                 + dt * (wdot + self._sigma_t @ self._j_inv.T))
        rows = np.flatnonzero(go)
        self._f_hat[rows] = f_end[rows]
        self._v_hat[rows], self._w_hat[rows] = v_hat[rows], w_hat[rows]
        due = rows[self._k[rows] % self.l1.force_period == 0]
        self._sigma_f[due] = -(mass * self._law_f) * (v_hat[due] - obs.velocity[due])
        due = rows[self._k[rows] % self.l1.torque_period == 0]
        self._sigma_t[due] = -self._law_t * ((w_hat[due] - obs.rates[due]) @ self._j.T)
        rows = rows[self._k[rows] * dt >= self.l1.engage_after]  # the filters' input
        self._lpf_f[rows] += self._alpha_f * (self._sigma_f[rows] - self._lpf_f[rows])
        self._lpf_t[rows] += self._alpha_t * (self._sigma_t[rows] - self._lpf_t[rows])

    def _extra_force(self, obs: Observation) -> np.ndarray | None:
        if self.l1.force_cutoff == 0.0:
            return None
        bound = self.l1.force_limit * self.model.full_mass * self.model.gravity
        return -np.clip(self._lpf_f, -bound, bound)

    def _extra_torque(self, obs: Observation) -> np.ndarray | None:
        if self.l1.torque_cutoff == 0.0:
            return None
        return -np.clip(self._lpf_t, -self.l1.torque_limit, self.l1.torque_limit)

    def diagnostics(self) -> dict[str, np.ndarray]:
        """``attitude_command`` (n, 3) [rad]; ``disturbance_estimate`` (n, 3): the
        filtered lumped body torque [N m] the controller compensates (the DOB's
        diagnostic, relative to the nominal dry rigid body like ``info["disturbance"]``);
        ``force_estimate`` (n, 3): the filtered world force [N]; ``sigma_force`` and
        ``sigma_torque``: the unfiltered estimates of the last step."""
        return {"attitude_command": self._cmd.copy(),
                "disturbance_estimate": self._lpf_t.copy(),
                "force_estimate": self._lpf_f.copy(),
                "sigma_force": self._sigma_f.copy(), "sigma_torque": self._sigma_t.copy()}


def make_l1(model: NominalModel, *, physical: bool = False, **changes: Any) -> L1AdaptivePID:
    """The registry's factory: :class:`L1Gains` with ``changes`` (its fields), or
    ``physical=True`` for :data:`PHYSICAL_L1_GAINS` with them."""
    base = PHYSICAL_L1_GAINS if physical else L1Gains()
    return L1AdaptivePID(model, replace(base, **changes))
