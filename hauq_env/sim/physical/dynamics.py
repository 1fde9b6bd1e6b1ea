"""Physical mode: first-principles water exit (``docs/physical-mode.md``).

The derivative assembled from its parts, the integrators compiled against it, the
between-step updates and the :data:`PHYSICAL` model object. Pure functions over batched
arrays, compiled with numba, integrated by the one RK4 code of
:mod:`hauq_env.sim.integrator`. Rigid body (Fossen's form about a body reference point
``O``, the dry centre of mass) with:

- buoyancy of ``n_strips`` hull strips cut by the local wave surface, drag, damping,
  strip-wise added mass and wave forcing (:mod:`~hauq_env.sim.physical.strips`, on the
  circle segments of :mod:`~hauq_env.sim.physical.hull`);
- two free-flooding bays whose water is dead weight only above the outside
  waterline, drained (or refilled) by Torricelli's law through holes of their
  own area, moving the centre of mass ``c`` and changing the inertia about ``O``
  (:mod:`~hauq_env.sim.physical.bays`);
- the 6 x 6 mass matrix solved at every derivative evaluation, with the Coriolis/Munk
  term of the added mass (Fossen eq. 6.43); air drag relative to the wind;
- rotors with first-order lag, a yaw moment ``kappa F``, thrust lost when a rotor dips
  into the water (:mod:`~hauq_env.sim.physical.rotors`);
- Dryden turbulence and a 1-cosine wind gust (:mod:`~hauq_env.sim.physical.gusts`),
  JONSWAP waves (:mod:`~hauq_env.sim.physical.waves`), the force pulse of the rejection
  protocol; sensor noise on the observation (:mod:`~hauq_env.sim.physical.sensors`).
Layouts of state, parameters, noise and scratch: :mod:`~hauq_env.sim.physical.layout`.

Equations, with ``nu = [v_b; w]`` (body velocity of ``O`` and body rates)::

    [M_RB(c) + M_A(s)] nu' = tau_ext - C_RB(nu) nu - C_A(nu_r) nu_r + tau_FK
    M_RB = [[m I, -m S(c)], [m S(c), J_O]]
    C(nu) nu for a symmetric M (Fossen Thm 3.2 / eq. 6.43): with
        a = M11 nu1 + M12 nu2, b = M21 nu1 + M22 nu2:   -C nu = [a x nu2; a x nu1 + b x nu2]
    p' = v_w,  v_w' = R (v_b' + w x v_b),  q' = q (x) (0, w) / 2
    V_k' = -Q_k,  Q_k = C_d A_h,k sqrt(2 g) h / (h^2 + eps^2)^(1/4),
    h = c_theta (y_in - max(y_ext, -r_i))  (vertical head above the hole or outside water)
    F_i' = (F_cmd,i - F_i) / tau_(up|down)

The state extends the paper model's 13 (same layout, world position and
velocity of ``O``) with the bay volumes, the rotor forces, the Dryden state and
the rotor-immersion timer; the last two change only between control steps
(:func:`after_step`).

The exit term ``-m_A' nu_r`` of the changing added mass is optional
(``HullParams.added_mass_rate``, off by default as the spec recommends). Not
modelled (documented in ``docs/physical-mode.md``): the jet thrust of the draining water,
``c'`` terms of the moving water, the acceleration-dependent ``g_eff`` of the
drainage, sensor latency and dropouts.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.sim.integrator import compile_integrators
from hauq_env.sim.jit import INLINE_OPTIONS, JIT_OPTIONS
from hauq_env.sim.mixer import wrench_into
from hauq_env.sim.model import PhysicsModel, StepKernels
from hauq_env.sim.physical.bays import bays_into, mass_into
from hauq_env.sim.physical.gusts import (
    dryden_coefficient,
    dryden_step,
    one_minus_cosine,
    one_minus_cosine_step,
)
from hauq_env.sim.physical.hull import section_normal
from hauq_env.sim.physical.layout import (
    BAYS,
    IMMERSION_TIMER,
    MAX_STRIPS,
    NOISE_DIM,
    PARAM_DIM,
    PARAM_SLICES,
    PARAMS,
    ROTORS,
    SCRATCH,
    SCRATCH_DIM,
    SENSOR_NOISE,
    STATE,
    STATE_DIM,
    TURBULENCE,
)
from hauq_env.sim.physical.rotors import rotor_under_water, rotors_into
from hauq_env.sim.physical.sensors import sense, sense_into
from hauq_env.sim.physical.strips import hull_clear, strips_into
from hauq_env.sim.physical.wave_cache import begin_step_into, full_evaluation_into
from hauq_env.sim.physical.waves import MAX_COMPONENTS
from hauq_env.sim.rotations import cross, quat_derivative_into, rotmat_into
from hauq_env.sim.state import POS, POS0, QUAT, QUAT0, RATE, RATE0, VEL, VEL0
from hauq_env.sim.termination import ROTOR_IMMERSED

__all__ = [
    "STATE",
    "STATE_DIM",
    "POS",
    "VEL",
    "QUAT",
    "RATE",
    "BAYS",
    "ROTORS",
    "TURBULENCE",
    "IMMERSION_TIMER",
    "PARAMS",
    "PARAM_DIM",
    "PARAM_SLICES",
    "NOISE_DIM",
    "SENSOR_NOISE",
    "state_derivative",
    "integrate",
    "lumped_disturbance",
    "mass_properties",
    "mass_matrix",
    "hydrostatics",
    "after_step",
    "sense",
    "water_mass",
    "ROTOR_IMMERSED_CODE",
    "PHYSICAL",
    "PhysicalModel",
]

_POS, _VEL, _QUAT, _RATE = POS0, VEL0, QUAT0, RATE0
_BAY, _ROT, _TURB, _IMM = BAYS.start, ROTORS.start, TURBULENCE.start, IMMERSION_TIMER.start
_M, _G, _ARM, _KAPPA_NOM, _J, _RHO, _CMIN = (PARAMS.offset(k) for k in (
    "dry_mass", "gravity", "arm_length", "nominal_yaw_coefficient", "inertia",
    "water_density", "min_section_cos"))
_CDA_AIR, _RHO_AIR = PARAMS.offset("air_drag_area"), PARAMS.offset("air_density")
_UMEAN, _WAXIS, _TSIG, _TLEN = (PARAMS.offset(k) for k in (
    "mean_wind", "wind_axis", "turbulence_sigma", "turbulence_length"))
_WG_V, _WG_D, _WG_T0, _WG_T, _WG_STEP = (PARAMS.offset(k) for k in (
    "wind_gust_speed", "wind_gust_direction", "wind_gust_start", "wind_gust_duration",
    "wind_gust_step"))
_GP_A, _GP_D, _GP_T0, _GP_T = (PARAMS.offset(k) for k in (
    "gust_pulse_amplitude", "gust_pulse_direction", "gust_pulse_start", "gust_pulse_duration"))
_TIMM = PARAMS.offset("max_immersion_time")
_S_MA, _S_AUG, _S_WAVE, _S_MP, _S_NU, _S_AV, _S_CS, _S_W = (SCRATCH.offset(k) for k in (
    "added_mass", "augmented", "wave", "mass_properties", "nu_dot", "added_momentum",
    "phases", "wrench"))
_S_SW = SCRATCH.offset("strip_waves")
_S_LW, _S_LW_END = SCRATCH["linearized_waves"].start, SCRATCH["linearized_waves"].stop

#: Termination code of a rotor that stayed under the surface too long.
ROTOR_IMMERSED_CODE = ROTOR_IMMERSED


@njit(**INLINE_OPTIONS)
def _solve6_into(aug: np.ndarray, out: np.ndarray) -> None:
    """Solve the 6 x 7 augmented system ``aug`` (row-major, SPD left block) in place."""
    for k in range(6):
        piv = aug[7 * k + k]
        inv = 1.0 / piv
        for i in range(k + 1, 6):
            f = aug[7 * i + k] * inv
            if f != 0.0:
                for j in range(k, 7):
                    aug[7 * i + j] -= f * aug[7 * k + j]
    for i in range(5, -1, -1):
        s = aug[7 * i + 6]
        for j in range(i + 1, 6):
            s -= aug[7 * i + j] * out[j]
        out[i] = s / aug[7 * i + i]


@njit(**INLINE_OPTIONS)
def _coriolis_into(m: float, cx: float, cy: float, cz: float, jo: np.ndarray, vbx: float,
                   vby: float, vbz: float, wx: float, wy: float, wz: float, wet: bool,
                   uwbx: float, uwby: float, uwbz: float, ma: np.ndarray, av: np.ndarray,
                   acc: np.ndarray) -> None:
    """Add ``-C_RB(nu) nu`` and, in the water, ``-C_A(nu_r) nu_r`` (Fossen eq. 6.43, with
    ``nu_r`` relative to the water velocity ``uwb``) to the body wrench ``acc``."""
    ax_, ay_, az_ = cross(wx, wy, wz, cx, cy, cz)
    ax_, ay_, az_ = m * (vbx + ax_), m * (vby + ay_), m * (vbz + az_)
    hx, hy, hz = cross(cx, cy, cz, vbx, vby, vbz)
    bx_ = m * hx + jo[0] * wx + jo[1] * wy + jo[2] * wz
    by_ = m * hy + jo[3] * wx + jo[4] * wy + jo[5] * wz
    bz_ = m * hz + jo[6] * wx + jo[7] * wy + jo[8] * wz
    c0, c1, c2 = cross(ax_, ay_, az_, wx, wy, wz)
    acc[0] += c0
    acc[1] += c1
    acc[2] += c2
    c0, c1, c2 = cross(ax_, ay_, az_, vbx, vby, vbz)
    d0, d1, d2 = cross(bx_, by_, bz_, wx, wy, wz)
    acc[3] += c0 + d0
    acc[4] += c1 + d1
    acc[5] += c2 + d2
    if wet:
        nr = (vbx - uwbx, vby - uwby, vbz - uwbz, wx, wy, wz)
        for a in range(6):
            s = 0.0
            for b in range(6):
                s += ma[6 * a + b] * nr[b]
            av[a] = s
        c0, c1, c2 = cross(av[0], av[1], av[2], wx, wy, wz)
        acc[0] += c0
        acc[1] += c1
        acc[2] += c2
        c0, c1, c2 = cross(av[0], av[1], av[2], nr[0], nr[1], nr[2])
        d0, d1, d2 = cross(av[3], av[4], av[5], wx, wy, wz)
        acc[3] += c0 + d0
        acc[4] += c1 + d1
        acc[5] += c2 + d2


@njit(**INLINE_OPTIONS)
def _assemble_into(aug: np.ndarray, ma: np.ndarray, m: float, cx: float, cy: float,
                   cz: float, jo: np.ndarray, acc: np.ndarray) -> None:
    """The augmented system ``[M_RB(c) + M_A | tau]`` (6 x 7, row-major) into ``aug``."""
    for a in range(6):
        for b in range(6):
            aug[7 * a + b] = ma[6 * a + b]
    for a in range(3):
        aug[7 * a + a] += m
    # -m S(c) (upper right), m S(c) (lower left)
    aug[7 * 0 + 4] += m * cz
    aug[7 * 0 + 5] -= m * cy
    aug[7 * 1 + 3] -= m * cz
    aug[7 * 1 + 5] += m * cx
    aug[7 * 2 + 3] += m * cy
    aug[7 * 2 + 4] -= m * cx
    aug[7 * 3 + 1] -= m * cz
    aug[7 * 3 + 2] += m * cy
    aug[7 * 4 + 0] += m * cz
    aug[7 * 4 + 2] -= m * cx
    aug[7 * 5 + 0] -= m * cy
    aug[7 * 5 + 1] += m * cx
    for a in range(3):
        for b in range(3):
            aug[7 * (3 + a) + 3 + b] += jo[3 * a + b]
    aug[6], aug[13], aug[20] = acc[0], acc[1], acc[2]
    aug[27], aug[34], aug[41] = acc[3], acc[4], acc[5]


# Not inlined at numba-IR level (unlike the small helpers): the RK4 loop calls it four
# times and the other kernels once each; inlining copies of this large function made the
# first compilation take minutes for no measurable speed.
@njit(**JIT_OPTIONS)
def _derivative_into(
    t: float,
    x: np.ndarray,
    forces: np.ndarray,
    th: np.ndarray,
    nz_: np.ndarray,
    r: np.ndarray,
    wr: np.ndarray,
    sc: np.ndarray,
    dx: np.ndarray,
) -> None:
    """State derivative of one env into ``dx`` (STATE_DIM,); ``r, wr, sc`` scratch.

    ``forces`` are the commanded rotor forces (the motor lag acts on them). The body
    wrench about O is accumulated in ``sc`` in a fixed order: hull strips, bays, gravity,
    air drag and the force pulse, rotors, Coriolis terms; then the 6 x 6 system is solved.
    """
    rotmat_into(x[_QUAT:_QUAT + 4], r)
    g, rho = th[_G], th[_RHO]
    e3x, e3y, e3z = r[2, 0], r[2, 1], r[2, 2]  # world up in the body frame
    vwx, vwy, vwz = x[_VEL], x[_VEL + 1], x[_VEL + 2]
    vbx = r[0, 0] * vwx + r[1, 0] * vwy + r[2, 0] * vwz
    vby = r[0, 1] * vwx + r[1, 1] * vwy + r[2, 1] * vwz
    vbz = r[0, 2] * vwx + r[1, 2] * vwy + r[2, 2] * vwz
    wx, wy, wz = x[_RATE], x[_RATE + 1], x[_RATE + 2]
    ny, nz, cth = section_normal(r, th[_CMIN])

    # Mass properties (moving centre of mass, inertia about O) and the bays' levels.
    mp = sc[_S_MP:_S_MP + 15]
    mass_into(th, x, r, mp)
    m = mp[0]
    cx, cy, cz = mp[1], mp[2], mp[3]
    jo = mp[4:13]
    ma = sc[_S_MA:_S_MA + 36]
    for a in range(36):
        ma[a] = 0.0
    acc = sc[_S_W:_S_W + 6]  # body force on O [N], body moment about O [N m]
    for a in range(6):
        acc[a] = 0.0

    # Hull strips in the water, then the bays' buoyancy and drainage.
    lw = sc[_S_LW:_S_LW_END]
    wet = not hull_clear(th, x, r)
    uwbx = uwby = uwbz = 0.0  # submersion-weighted water velocity (body)
    if wet:
        uwbx, uwby, uwbz = strips_into(t, x, th, r, rho, g, vbx, vby, vbz, wx, wy, wz, ny,
                                       nz, cth, ma, sc[_S_SW:_S_SW + 7 * MAX_STRIPS],
                                       sc[_S_CS:_S_CS + 4 * MAX_COMPONENTS], lw, acc)
    bays_into(t, x, th, r, rho, g, ny, nz, cth, mp[13], mp[14], wet, lw, acc, dx)

    # Gravity at the centre of mass.
    gx, gy, gz = -m * g * e3x, -m * g * e3y, -m * g * e3z
    acc[0] += gx
    acc[1] += gy
    acc[2] += gz
    t0, t1, t2 = cross(cx, cy, cz, gx, gy, gz)
    acc[3] += t0
    acc[4] += t1
    acc[5] += t2

    # Air drag relative to the wind, and the force pulse of the rejection protocol (world).
    ca, sa = th[_WAXIS], th[_WAXIS + 1]
    tu, tv, tw = x[_TURB], x[_TURB + 1], x[_TURB + 2]
    if th[_WG_STEP] > 0.0:
        gust = one_minus_cosine_step(t, th[_WG_T0], th[_WG_T], th[_WG_V])
    else:
        gust = one_minus_cosine(t, th[_WG_T0], th[_WG_T], th[_WG_V])
    windx = th[_UMEAN] + ca * tu - sa * tv + gust * th[_WG_D]
    windy = th[_UMEAN + 1] + sa * tu + ca * tv + gust * th[_WG_D + 1]
    windz = tw + gust * th[_WG_D + 2]
    rvx, rvy, rvz = vwx - windx, vwy - windy, vwz - windz
    kair = -0.5 * th[_RHO_AIR] * th[_CDA_AIR] * math.sqrt(rvx * rvx + rvy * rvy + rvz * rvz)
    pulse = one_minus_cosine(t, th[_GP_T0], th[_GP_T], th[_GP_A])
    ewx = kair * rvx + pulse * th[_GP_D]
    ewy = kair * rvy + pulse * th[_GP_D + 1]
    ewz = kair * rvz + pulse * th[_GP_D + 2]
    acc[0] += r[0, 0] * ewx + r[1, 0] * ewy + r[2, 0] * ewz
    acc[1] += r[0, 1] * ewx + r[1, 1] * ewy + r[2, 1] * ewz
    acc[2] += r[0, 2] * ewx + r[1, 2] * ewy + r[2, 2] * ewz

    # Rotors: lagged forces, immersion loss, X mixer (thrust along b3).
    rotors_into(t, x, th, r, forces, wr, lw, dx)
    acc[2] += wr[0]
    acc[3] += wr[1]
    acc[4] += wr[2]
    acc[5] += wr[3]

    # Coriolis terms: rigid body with nu, added mass with nu_r.
    _coriolis_into(m, cx, cy, cz, jo, vbx, vby, vbz, wx, wy, wz, wet, uwbx, uwby, uwbz, ma,
                   sc[_S_AV:_S_AV + 6], acc)

    # Assemble [M_RB + M_A | tau] and solve for nu'.
    aug = sc[_S_AUG:_S_AUG + 42]
    _assemble_into(aug, ma, m, cx, cy, cz, jo, acc)
    nu = sc[_S_NU:_S_NU + 6]
    _solve6_into(aug, nu)

    # Kinematics.
    ax_, ay_, az_ = cross(wx, wy, wz, vbx, vby, vbz)
    ax_, ay_, az_ = nu[0] + ax_, nu[1] + ay_, nu[2] + az_
    for k in range(3):
        dx[_POS + k] = x[_VEL + k]
        dx[_VEL + k] = r[k, 0] * ax_ + r[k, 1] * ay_ + r[k, 2] * az_
        dx[_RATE + k] = nu[3 + k]
    quat_derivative_into(x[_QUAT:_QUAT + 4], x[_RATE:_RATE + 3], dx[_QUAT:_QUAT + 4])
    for k in range(3):
        dx[_TURB + k] = 0.0
    dx[_IMM] = 0.0


@njit(**INLINE_OPTIONS)
def _begin_step_into(t: float, x: np.ndarray, th: np.ndarray, sc: np.ndarray) -> None:
    """Once per env and control step, before its RK4 stages: the linearised waves."""
    begin_step_into(t, x, th, sc[_S_LW:_S_LW_END])


# The one RK4 code (hauq_env.sim.integrator) compiled against this derivative.
_KERNELS = compile_integrators(_derivative_into, SCRATCH_DIM, __file__, prefix="physical_",
                               begin_step_into=_begin_step_into)
integrate = _KERNELS.integrate
#: Batched derivative ``(t, x, forces, theta, noise) -> (n, STATE_DIM)``.
state_derivative = _KERNELS.state_derivative


@njit(**INLINE_OPTIONS)
def _lumped_disturbance_into(t: float, x: np.ndarray, forces: np.ndarray, th: np.ndarray,
                             nz_: np.ndarray, r: np.ndarray, wr: np.ndarray, sc: np.ndarray,
                             dx: np.ndarray, out: np.ndarray) -> None:
    """:func:`lumped_disturbance` of one env into ``out`` (6,); ``r, wr, sc, dx`` scratch
    (the waves are summed in full, whatever ``sc`` held)."""
    full_evaluation_into(sc[_S_LW:_S_LW_END])
    _derivative_into(t, x, forces, th, nz_, r, wr, sc, dx)
    rotmat_into(x[_QUAT:_QUAT + 4], r)
    wrench_into(forces, th[_ARM], th[_KAPPA_NOM], wr)
    for k in range(3):
        out[k] = th[_M] * dx[_VEL + k] - wr[0] * r[k, 2]
    out[2] += th[_M] * th[_G]
    wx, wy, wz = x[_RATE], x[_RATE + 1], x[_RATE + 2]
    jw = np.empty(3)
    for k in range(3):
        jw[k] = th[_J + 3 * k] * wx + th[_J + 3 * k + 1] * wy + th[_J + 3 * k + 2] * wz
        out[3 + k] = (th[_J + 3 * k] * dx[_RATE] + th[_J + 3 * k + 1] * dx[_RATE + 1]
                      + th[_J + 3 * k + 2] * dx[_RATE + 2])
    out[3] -= wr[1] - (wy * jw[2] - wz * jw[1])
    out[4] -= wr[2] - (wz * jw[0] - wx * jw[2])
    out[5] -= wr[3] - (wx * jw[1] - wy * jw[0])


@njit(**JIT_OPTIONS)
def lumped_disturbance(t: np.ndarray, x: np.ndarray, forces: np.ndarray, theta: np.ndarray,
                       noise: np.ndarray) -> np.ndarray:
    """What a disturbance observer with the nominal dry model would estimate.

    Returns:
        ``(n, 6)``: world force ``M (p'' + g e3) - R e3 sum(F_cmd)`` [N] and body
        torque ``J w' - (L F_cmd - w x J w)`` [N m], with the nominal dry mass,
        inertia, arm and yaw coefficient and the commanded rotor forces: buoyancy,
        water, drag, added mass, wind, motor lag and immersion all end up here.
    """
    n = x.shape[0]
    out = np.empty((n, 6))
    dx = np.empty(x.shape[1])
    r = np.empty((3, 3))
    wr = np.empty(4)
    sc = np.zeros(SCRATCH_DIM)
    for i in range(n):
        _lumped_disturbance_into(t[i], x[i], forces[i], theta[i], noise[i], r, wr, sc, dx,
                                 out[i])
    return out


@njit(**JIT_OPTIONS)
def mass_properties(x: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``(n, 13)``: total mass [kg], centre of mass c relative to O (body) [m],
    inertia about O (row-major) [kg m^2]."""
    n = x.shape[0]
    out = np.empty((n, 15))
    r = np.empty((3, 3))
    for i in range(n):
        rotmat_into(x[i, _QUAT:_QUAT + 4], r)
        mass_into(theta[i], x[i], r, out[i])
    return out[:, :13].copy()


@njit(**JIT_OPTIONS)
def mass_matrix(t: np.ndarray, x: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``(n, 6, 6)``: M_RB(c) + M_A(s) as assembled by the derivative (for tests)."""
    n = x.shape[0]
    out = np.empty((n, 6, 6))
    dx = np.empty(x.shape[1])
    r = np.empty((3, 3))
    wr = np.empty(4)
    sc = np.zeros(SCRATCH_DIM)  # zero: full wave evaluation
    f = np.zeros(4)
    nz = np.zeros(NOISE_DIM)
    for i in range(n):
        th = theta[i]
        _derivative_into(t[i], x[i], f, th, nz, r, wr, sc, dx)
        # sc[_S_MA] still holds M_A; rebuild M_RB from the mass properties.
        rotmat_into(x[i, _QUAT:_QUAT + 4], r)
        mp = np.empty(15)
        mass_into(th, x[i], r, mp)
        m, cx, cy, cz = mp[0], mp[1], mp[2], mp[3]
        for a in range(6):
            for b in range(6):
                out[i, a, b] = sc[_S_MA + 6 * a + b]
        for a in range(3):
            out[i, a, a] += m
            for b in range(3):
                out[i, 3 + a, 3 + b] += mp[4 + 3 * a + b]
        sk = ((0.0, -cz, cy), (cz, 0.0, -cx), (-cy, cx, 0.0))
        for a in range(3):
            for b in range(3):
                out[i, a, 3 + b] -= m * sk[a][b]
                out[i, 3 + a, b] += m * sk[a][b]
    return out


@njit(**JIT_OPTIONS)
def hydrostatics(t: np.ndarray, x: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``(n, 6)``: the hydrostatic body force and moment about O of the hull and bay
    water (buoyancy only: every velocity, rotor force and wind set to zero)."""
    n = x.shape[0]
    out = np.empty((n, 6))
    r = np.empty((3, 3))
    wr = np.empty(4)
    sc = np.zeros(SCRATCH_DIM)  # zero: full wave evaluation
    dx = np.empty(x.shape[1])
    for i in range(n):
        xs = x[i].copy()
        for k in range(3):
            xs[_VEL + k] = 0.0
            xs[_RATE + k] = 0.0
            xs[_TURB + k] = 0.0
        for k in range(4):
            xs[_ROT + k] = 0.0
        th = theta[i].copy()
        th[_G] = 1.0  # unit gravity: buoyancy per g; weight removed below
        th[_RHO_AIR] = 0.0
        th[_GP_A] = 0.0
        th[_WG_V] = 0.0
        _derivative_into(t[i], xs, np.zeros(4), th, np.zeros(NOISE_DIM), r, wr, sc, dx)
        # Recover the applied wrench from M nu' (velocities are zero: no Coriolis).
        mm = mass_matrix(t[i:i + 1], xs[None, :], th[None, :])[0]
        rotmat_into(xs[_QUAT:_QUAT + 4], r)
        nu = np.empty(6)
        for k in range(3):
            nu[k] = r[0, k] * dx[_VEL] + r[1, k] * dx[_VEL + 1] + r[2, k] * dx[_VEL + 2]
            nu[3 + k] = dx[_RATE + k]
        tau = np.zeros(6)
        for a in range(6):
            for b in range(6):
                tau[a] += mm[a, b] * nu[b]
        mp = np.empty(15)
        mass_into(th, xs, r, mp)
        m, cx, cy, cz = mp[0], mp[1], mp[2], mp[3]
        gb = (-m * r[2, 0], -m * r[2, 1], -m * r[2, 2])
        tg = cross(cx, cy, cz, gb[0], gb[1], gb[2])
        g = theta[i, _G]
        for k in range(3):
            out[i, k] = (tau[k] - gb[k]) * g
            out[i, 3 + k] = (tau[3 + k] - tg[k]) * g
    return out


@njit(**JIT_OPTIONS)
def after_step(t: np.ndarray, x: np.ndarray, theta: np.ndarray, noise: np.ndarray,
               dt: float) -> np.ndarray:
    """Between-step updates in place: Dryden turbulence (exact AR(1), airspeed
    ``max(|U_mean - v_xy|, 1 m/s)``) and the rotor-immersion timer.

    Args:
        t: ``(n,)`` time at the end of the step [s].
        x: ``(n, STATE_DIM)`` states after the step (updated in place).
        theta: ``(n, PARAM_DIM)``.
        noise: ``(n, NOISE_DIM)`` this step's draws (columns 0-2 drive Dryden).
        dt: control period [s].

    Returns:
        ``(n,)`` int64: ``ROTOR_IMMERSED_CODE`` where a rotor has been under the
        surface for longer than ``max_immersion_time``, else 0.
    """
    n = x.shape[0]
    code = np.zeros(n, dtype=np.int64)
    r = np.empty((3, 3))
    for i in range(n):
        code[i] = _after_step_into(t[i], x[i], theta[i], noise[i], dt, r)
    return code


@njit(**INLINE_OPTIONS)
def _after_step_into(t: float, xi: np.ndarray, th: np.ndarray, nz_: np.ndarray, dt: float,
                     r: np.ndarray) -> int:
    """:func:`after_step` of one env (``r``: (3, 3) scratch); returns its code."""
    ux = th[_UMEAN] - xi[_VEL]
    uy = th[_UMEAN + 1] - xi[_VEL + 1]
    speed = math.sqrt(ux * ux + uy * uy)
    for k in range(3):
        if th[_TSIG + k] > 0.0:
            a = dryden_coefficient(speed, dt, th[_TLEN + k])
            xi[_TURB + k] = dryden_step(xi[_TURB + k], a, th[_TSIG + k], nz_[k])
    rotmat_into(xi[_QUAT:_QUAT + 4], r)
    under = rotor_under_water(th, t, xi, r)
    xi[_IMM] = xi[_IMM] + dt if under else 0.0
    return ROTOR_IMMERSED_CODE if xi[_IMM] > th[_TIMM] else 0


def water_mass(t: np.ndarray, x: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Water aboard, ``rho (V_front + V_rear)`` [kg], shape ``(n,)``."""
    return theta[:, _RHO] * x[:, BAYS].sum(axis=1)


#: The per-env kernels of the env's fused control step.
STEP_KERNELS = StepKernels(_KERNELS.advance_into, _lumped_disturbance_into,
                           _after_step_into, sense_into, SCRATCH_DIM)


class PhysicalModel(PhysicsModel):
    """The physical mode behind the :class:`PhysicsModel` interface."""

    name = "physical"
    state_dim = STATE_DIM
    noise_dim = NOISE_DIM
    noisy_observation = True
    global_name = "PHYSICAL"
    step_kernels = STEP_KERNELS
    water_mass = staticmethod(water_mass)
    sense = staticmethod(sense)

    def rotor_forces(self, x, commanded):
        return x[:, ROTORS].copy()  # the lagged rotors' actual forces


#: The physical model.
PHYSICAL = PhysicalModel()
