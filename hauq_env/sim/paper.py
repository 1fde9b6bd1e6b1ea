"""The paper's uncertain take-off model: state derivative and RK4 integration.

Pure functions over batched arrays (leading axis ``n_envs``); no gym import.
They are compiled with numba (one compiled kernel serves the single env, the
vector env and the tests; ``NUMBA_DISABLE_JIT=1`` runs the same code as plain
Python).

Conventions (docs/paper-model.md): world z up, gravity ``-g e3``, thrust
``+T R e3``, body rates in the body frame, attitude as a unit quaternion
``(w, x, y, z)`` renormalised after every RK4 sub-step.

Model, the paper's eq. (3)/(12) rewritten z-up, with the scenario terms of
eq. (69)-(73)::

    m(t)     = M + m0 b^t                                   water drains, eq. (69)
    m(t) p'' = T R e3 - m(t) g e3 + A_P + R Delta_1 + f_p(t)
    A_P      = A_v p' + a_w [sin, cos, cos](w_w t + phi_w) + sigma_f n_f     eq. (70)
    J_t(t) w' = -w x J_t w + (L + L_Delta(t)) F + B_w + Delta_2
    J_t(t)   = J + j0 b^t 1 1^T                             eq. (69)
    L_Delta  = e0 b^t [[1, 1, -1, -1], [1, 1, -1, -1], [0, 0, 0, 0]]     eq. (69)
    B_w      = J R_Theta^-1 (D Theta' + sigma_r n_r),  Theta' = R_Theta w    eq. (70)
    Delta_1  = a_g d_f sin(w_g t + phi_g),  Delta_2 = a_t d_t cos(w_g t + phi_g)   eq. (73)
    f_p(t)   = a_p d_p (1 - cos(2 pi (t - t_p) / T_p)) / 2  on [t_p, t_p + T_p], else 0
    tau_c    = T (-c_y, c_x, 0),  c(t) = c0 b^t   (centre-of-mass offset, body x-y)

``f_p`` is the 1-cosine gust pulse of the disturbance-rejection protocol
(MIL-F-8785C discrete gust, pulse form); it is not in the paper and is off
unless a scenario sets ``gust_pulse_amplitude``. ``tau_c`` is the moment of the
thrust about a centre of mass moved by uneven water (not in the paper, whose
``L_Delta`` of (69) only scales the rotor arms); it is zero unless a scenario
sets ``com_offset_per_kg``.

``n_f, n_r`` are standard normal draws supplied by the caller (from the env's
``np_random``), held constant over a control step: their effect does not
depend on the physics sub-step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.sim.integrator import compile_integrators
from hauq_env.sim.jit import INLINE_OPTIONS, JIT_OPTIONS
from hauq_env.sim.layout import Layout
from hauq_env.sim.mixer import wrench_into
from hauq_env.sim.model import PhysicsModel, StepKernels
from hauq_env.sim.rotations import quat_derivative_into, rotmat_into
from hauq_env.sim.state import POS, POS0, QUAT, QUAT0, RATE, RATE0, RIGID_BODY_DIM, VEL, VEL0

__all__ = [
    "STATE_DIM",
    "POS",
    "VEL",
    "QUAT",
    "RATE",
    "PARAM_DIM",
    "PARAM_SLICES",
    "NOISE_DIM",
    "DIST_DIM",
    "state_derivative",
    "integrate",
    "set_drain_base",
    "lumped_disturbance",
    "water_mass",
    "PAPER",
    "PaperModel",
]

STATE_DIM = RIGID_BODY_DIM
_POS, _VEL, _QUAT, _RATE = POS0, VEL0, QUAT0, RATE0

#: Per-env model parameter vector ``theta`` (shape ``(n, PARAM_DIM)``), one declaration
#: for the kernels' column constants and the samplers' named writes.
PARAMS = Layout(
    ("dry_mass", 1),  # M [kg]
    ("gravity", 1),  # g [m/s^2]
    ("arm_length", 1),  # l [m]
    ("yaw_coefficient", 1),  # C [m]
    ("inertia", 9),  # J [kg m^2], row-major
    ("water_mass0", 1),  # m0 [kg]
    ("drain_base", 1),  # b [-], water mass m0 b^t
    ("inertia_delta0", 1),  # j0 [kg m^2]
    ("arm_delta0", 1),  # e0 [m]
    ("velocity_coupling", 9),  # A_v [N s/m], row-major
    ("rate_coupling", 3),  # D [1/s]
    ("wave_amplitude", 1),  # a_w [N]
    ("wave_frequency", 1),  # w_w [rad/s]
    ("wave_phase", 1),  # phi_w [rad]
    ("gust_force_amplitude", 1),  # a_g [N]
    ("gust_force_direction", 3),  # d_f [-], body frame
    ("gust_torque_amplitude", 1),  # a_t [N m]
    ("gust_torque_direction", 3),  # d_t [-], body frame
    ("gust_frequency", 1),  # w_g [rad/s]
    ("gust_phase", 1),  # phi_g [rad]
    ("force_noise_std", 1),  # sigma_f [N]
    ("rate_noise_std", 1),  # sigma_r [rad/s^2]
    ("log_drain_base", 1),  # ln b, kept consistent by set_drain_base
    ("gust_pulse_amplitude", 1),  # a_p [N], peak of the pulse
    ("gust_pulse_direction", 3),  # d_p [-], world frame
    ("gust_pulse_start", 1),  # t_p [s]
    ("gust_pulse_duration", 1),  # T_p [s]
    ("com_offset0", 2),  # c0 [m], body (x, y), decaying like the water
)
PARAM_DIM = PARAMS.size
#: Name -> slice of the model parameter vector ``theta``.
PARAM_SLICES: dict[str, slice] = PARAMS.slices
_M, _G, _ARM, _YAWC, _J = (PARAMS.offset(k) for k in (
    "dry_mass", "gravity", "arm_length", "yaw_coefficient", "inertia"))
_W0, _B, _JD0, _LD0 = (PARAMS.offset(k) for k in (
    "water_mass0", "drain_base", "inertia_delta0", "arm_delta0"))
_AV, _DW = PARAMS.offset("velocity_coupling"), PARAMS.offset("rate_coupling")
_WAVE_A, _WAVE_W, _WAVE_P = (PARAMS.offset(k) for k in (
    "wave_amplitude", "wave_frequency", "wave_phase"))
_GF_A, _GF_D, _GT_A, _GT_D, _G_W, _G_P = (PARAMS.offset(k) for k in (
    "gust_force_amplitude", "gust_force_direction", "gust_torque_amplitude",
    "gust_torque_direction", "gust_frequency", "gust_phase"))
_SIG_F, _SIG_R = PARAMS.offset("force_noise_std"), PARAMS.offset("rate_noise_std")
_LOGB = PARAMS.offset("log_drain_base")
_GP_A, _GP_D, _GP_T0, _GP_T = (PARAMS.offset(k) for k in (
    "gust_pulse_amplitude", "gust_pulse_direction", "gust_pulse_start",
    "gust_pulse_duration"))
_COM = PARAMS.offset("com_offset0")

#: Standard normal draws per env and control step: 3 force, 3 rate noise.
NOISE_DIM = 6
#: Lumped disturbance: world force [N] (3), body torque [N m] (3).
DIST_DIM = 6

# Minimum |cos(pitch)| used in the Euler-rate map of B_w (gimbal-lock guard).
_COS_PITCH_MIN = 1e-6


@njit(**INLINE_OPTIONS)
def _disturbance_into(
    t: float,
    decay: float,
    x: np.ndarray,
    forces: np.ndarray,
    th: np.ndarray,
    nz: np.ndarray,
    r: np.ndarray,
    out: np.ndarray,
) -> None:
    """Unknown terms of one env: ``out[:3]`` = A_P + R Delta_1 + f_p (world, N),
    ``out[3:]`` = B_w + Delta_2 + L_Delta F + tau_c (body, N m). ``r`` is R(q); ``decay`` is
    b^t."""
    vx, vy, vz = x[_VEL], x[_VEL + 1], x[_VEL + 2]
    # A_P: velocity coupling + wave term + held noise (world frame).
    arg_w = th[_WAVE_W] * t + th[_WAVE_P]
    arg_g = th[_G_W] * t + th[_G_P]
    wave = th[_WAVE_A] * math.sin(arg_w)
    wave_c = th[_WAVE_A] * math.cos(arg_w)
    gs = th[_GF_A] * math.sin(arg_g)
    gc = th[_GT_A] * math.cos(arg_g)
    d1x, d1y, d1z = gs * th[_GF_D], gs * th[_GF_D + 1], gs * th[_GF_D + 2]
    pulse = 0.0
    tau_p = t - th[_GP_T0]
    if th[_GP_A] != 0.0 and 0.0 <= tau_p <= th[_GP_T]:
        pulse = 0.5 * th[_GP_A] * (1.0 - math.cos(2.0 * math.pi * tau_p / th[_GP_T]))
    for k in range(3):
        a = th[_AV + 3 * k] * vx + th[_AV + 3 * k + 1] * vy + th[_AV + 3 * k + 2] * vz
        a += wave if k == 0 else wave_c
        a += th[_SIG_F] * nz[k] + pulse * th[_GP_D + k]
        out[k] = a + r[k, 0] * d1x + r[k, 1] * d1y + r[k, 2] * d1z
    # B_w = J R_Theta^-1 (D Theta' + sigma_r n_r), Theta' = R_Theta w (ZYX Euler rates).
    sth = -r[2, 0]
    cth = math.sqrt(r[2, 1] * r[2, 1] + r[2, 2] * r[2, 2])
    inv_cth = 1.0 / max(cth, _COS_PITCH_MIN)
    sph, cph = r[2, 1] * inv_cth, r[2, 2] * inv_cth
    tth = sth * inv_cth
    wx, wy, wz = x[_RATE], x[_RATE + 1], x[_RATE + 2]
    e0 = wx + sph * tth * wy + cph * tth * wz
    e1 = cph * wy - sph * wz
    e2 = (sph * wy + cph * wz) * inv_cth
    u0 = th[_DW] * e0 + th[_SIG_R] * nz[3]
    u1 = th[_DW + 1] * e1 + th[_SIG_R] * nz[4]
    u2 = th[_DW + 2] * e2 + th[_SIG_R] * nz[5]
    # R_Theta^-1 maps Euler rates to body rates.
    b0 = u0 - sth * u2
    b1 = cph * u1 + sph * cth * u2
    b2 = -sph * u1 + cph * cth * u2
    # L_Delta F, eq. (69): both rows use the pattern [1, 1, -1, -1].
    ld = th[_LD0] * decay * (forces[0] + forces[1] - forces[2] - forces[3])
    # Centre-of-mass offset c(t) = c0 b^t: the thrust's moment about the moved centre,
    # -c x (T e3) = T (-c_y, c_x, 0).
    thrust = forces[0] + forces[1] + forces[2] + forces[3]
    cx, cy = th[_COM] * decay * thrust, th[_COM + 1] * decay * thrust
    out[3] = th[_J] * b0 + th[_J + 1] * b1 + th[_J + 2] * b2 + ld + gc * th[_GT_D] - cy
    out[4] = th[_J + 3] * b0 + th[_J + 4] * b1 + th[_J + 5] * b2 + ld + gc * th[_GT_D + 1] + cx
    out[5] = th[_J + 6] * b0 + th[_J + 7] * b1 + th[_J + 8] * b2 + gc * th[_GT_D + 2]


@njit(**INLINE_OPTIONS)
def _derivative_into(
    t: float,
    x: np.ndarray,
    forces: np.ndarray,
    th: np.ndarray,
    nz: np.ndarray,
    r: np.ndarray,
    wr: np.ndarray,
    dist: np.ndarray,
    dx: np.ndarray,
) -> None:
    """State derivative of one env into ``dx`` (13,); ``r, wr, dist`` are scratch."""
    rotmat_into(x[_QUAT:_QUAT + 4], r)
    decay = math.exp(th[_LOGB] * t)
    _disturbance_into(t, decay, x, forces, th, nz, r, dist)
    wrench_into(forces, th[_ARM], th[_YAWC], wr)
    inv_mass = 1.0 / (th[_M] + th[_W0] * decay)
    thrust = wr[0]
    for k in range(3):
        dx[_POS + k] = x[_VEL + k]
        dx[_VEL + k] = (thrust * r[k, 2] + dist[k]) * inv_mass
    dx[_VEL + 2] -= th[_G]
    quat_derivative_into(x[_QUAT:_QUAT + 4], x[_RATE:_RATE + 3], dx[_QUAT:_QUAT + 4])
    # Total inertia J + j0 b^t 1 1^T and gyroscopic term.
    jd = th[_JD0] * decay
    a00, a01, a02 = th[_J] + jd, th[_J + 1] + jd, th[_J + 2] + jd
    a10, a11, a12 = th[_J + 3] + jd, th[_J + 4] + jd, th[_J + 5] + jd
    a20, a21, a22 = th[_J + 6] + jd, th[_J + 7] + jd, th[_J + 8] + jd
    wx, wy, wz = x[_RATE], x[_RATE + 1], x[_RATE + 2]
    hx = a00 * wx + a01 * wy + a02 * wz
    hy = a10 * wx + a11 * wy + a12 * wz
    hz = a20 * wx + a21 * wy + a22 * wz
    t0 = wr[1] + dist[3] - (wy * hz - wz * hy)
    t1 = wr[2] + dist[4] - (wz * hx - wx * hz)
    t2 = wr[3] + dist[5] - (wx * hy - wy * hx)
    # Solve J_t w' = tau by cofactors (J_t is symmetric positive definite).
    c00 = a11 * a22 - a12 * a21
    c01 = a02 * a21 - a01 * a22
    c02 = a01 * a12 - a02 * a11
    c11 = a00 * a22 - a02 * a20
    c12 = a02 * a10 - a00 * a12
    c22 = a00 * a11 - a01 * a10
    det = a00 * c00 + a01 * (a12 * a20 - a10 * a22) + a02 * (a10 * a21 - a11 * a20)
    inv_det = 1.0 / det
    c10 = a12 * a20 - a10 * a22
    c20 = a10 * a21 - a11 * a20
    c21 = a01 * a20 - a00 * a21
    dx[_RATE] = (c00 * t0 + c01 * t1 + c02 * t2) * inv_det
    dx[_RATE + 1] = (c10 * t0 + c11 * t1 + c12 * t2) * inv_det
    dx[_RATE + 2] = (c20 * t0 + c21 * t1 + c22 * t2) * inv_det


@njit(**INLINE_OPTIONS)
def _lumped_disturbance_into(t: float, x: np.ndarray, forces: np.ndarray, th: np.ndarray,
                             nz: np.ndarray, r: np.ndarray, wr: np.ndarray, dist: np.ndarray,
                             dx: np.ndarray, out: np.ndarray) -> None:
    """:func:`lumped_disturbance` of one env into ``out`` (6,); ``r, wr, dist, dx``
    scratch."""
    _derivative_into(t, x, forces, th, nz, r, wr, dist, dx)
    for k in range(3):
        out[k] = dist[k]
    wx, wy, wz = x[_RATE], x[_RATE + 1], x[_RATE + 2]
    ax, ay, az = dx[_RATE], dx[_RATE + 1], dx[_RATE + 2]
    for k in range(3):
        jw = th[_J + 3 * k] * wx + th[_J + 3 * k + 1] * wy + th[_J + 3 * k + 2] * wz
        ja = th[_J + 3 * k] * ax + th[_J + 3 * k + 1] * ay + th[_J + 3 * k + 2] * az
        dist[k] = jw  # J w, reused below for the gyroscopic term
        out[3 + k] = ja
    hx, hy, hz = dist[0], dist[1], dist[2]
    out[3] -= wr[1] - (wy * hz - wz * hy)
    out[4] -= wr[2] - (wz * hx - wx * hz)
    out[5] -= wr[3] - (wx * hy - wy * hx)


@njit(**JIT_OPTIONS)
def lumped_disturbance(
    t: np.ndarray, x: np.ndarray, forces: np.ndarray, theta: np.ndarray, noise: np.ndarray
) -> np.ndarray:
    """The true lumped disturbance at ``(t, x)``: what a disturbance observer estimates.

    Args: as :func:`state_derivative`.

    Returns:
        ``(n, 6)``: the unknown force ``A_P + R Delta_1 + f_p`` (world frame, N),
        and the body torque relative to the nominal dry rigid body,
        ``J w' - (L F - w x J w)`` (body frame, N m): ``B_w + Delta_2 + L_Delta F``
        plus the effect of the inertia change ``J_Delta``.
    """
    n, d = x.shape
    out = np.empty((n, DIST_DIM))
    dx = np.empty(d)
    r = np.empty((3, 3))
    wr = np.empty(4)
    dist = np.empty(DIST_DIM)
    for i in range(n):
        _lumped_disturbance_into(t[i], x[i], forces[i], theta[i], noise[i], r, wr, dist, dx,
                                 out[i])
    return out


@njit(**INLINE_OPTIONS)
def _no_after_step_into(t: float, x: np.ndarray, th: np.ndarray, nz: np.ndarray, dt: float,
                        r: np.ndarray) -> int:
    """Nothing changes between steps and nothing terminates."""
    return 0


@njit(**INLINE_OPTIONS)
def _exact_sense_into(obs: np.ndarray, th: np.ndarray, nz: np.ndarray, high: np.ndarray,
                      rm: np.ndarray) -> None:
    """Exact observations: no sensor noise."""


_KERNELS = compile_integrators(_derivative_into, DIST_DIM, __file__)
#: Serial kernel ``(t, x, forces, theta, noise, h, n_steps) -> x`` (the reference).
integrate = _KERNELS.integrate
#: Batched derivative ``(t, x, forces, theta, noise) -> (n, STATE_DIM)``.
state_derivative = _KERNELS.state_derivative
#: The per-env kernels of the env's fused control step.
STEP_KERNELS = StepKernels(_KERNELS.advance_into, _lumped_disturbance_into,
                           _no_after_step_into, _exact_sense_into, DIST_DIM)


def set_drain_base(theta: np.ndarray, drain_base: np.ndarray | float) -> None:
    """Write the drainage base b (and its logarithm) into ``theta`` in place."""
    theta[:, _B] = drain_base
    theta[:, _LOGB] = np.log(theta[:, _B])


def water_mass(t: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Water aboard, ``m0 b^t`` [kg], shape ``(n,)``."""
    return theta[:, _W0] * np.exp(theta[:, _LOGB] * t)


class PaperModel(PhysicsModel):
    """The paper's lumped model behind the :class:`PhysicsModel` interface."""

    name = "paper"
    state_dim = STATE_DIM
    noise_dim = NOISE_DIM
    noisy_observation = False
    global_name = "PAPER"
    step_kernels = STEP_KERNELS

    def water_mass(self, t, x, theta):
        return water_mass(t, theta)

    def sense(self, obs, theta, noise, high):
        return None  # exact observations

    def rotor_forces(self, x, commanded):
        return commanded  # ideal rotors: the commanded forces


#: The paper model.
PAPER = PaperModel()
