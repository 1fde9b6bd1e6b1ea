"""Physical mode: first-principles water exit (``docs/physical-mode.md``).

Pure functions over batched arrays, compiled with numba, integrated by the same
RK4 code as the paper model (:mod:`hauq_env.sim.paper`, rebound to this
module's derivative). Rigid body (Fossen's form about a body reference point
``O``, the dry centre of mass) with:

- buoyancy of ``n_strips`` hull strips cut by the local wave surface, applied at
  each strip's centre of buoyancy (circle segments, :mod:`hauq_env.sim.physical.hull`);
- two free-flooding bays whose water is dead weight only above the outside
  waterline, drained (or refilled) by Torricelli's law through holes of their
  own area, moving the centre of mass ``c`` and changing the inertia about ``O``;
- cross-flow and axial quadratic drag, linear damping, scaled by the submerged
  fraction, relative to the waves' orbital velocity; air drag relative to the wind;
- strip-wise added mass in the 6 x 6 mass matrix, solved at every derivative
  evaluation, with its Coriolis/Munk term (Fossen eq. 6.43) and the wave
  (Froude-Krylov + added-mass) forcing;
- rotors with first-order lag (separate up/down time constants), a yaw moment
  ``kappa F``, thrust lost when a rotor dips into the water;
- Dryden turbulence and a 1-cosine wind gust (:mod:`hauq_env.sim.physical.gusts`), JONSWAP
  waves (:mod:`hauq_env.sim.physical.waves`), the force pulse of the rejection protocol.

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
modelled (documented in the README): the jet thrust of the draining water,
``c'`` terms of the moving water, the acceleration-dependent ``g_eff`` of the
drainage, sensor latency and dropouts.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.sim.integrator import compile_integrators
from hauq_env.sim.jit import INLINE_OPTIONS, JIT_OPTIONS
from hauq_env.sim.layout import Layout
from hauq_env.sim.mixer import ROTOR_POSITIONS, wrench_into
from hauq_env.sim.model import PhysicsModel
from hauq_env.sim.physical.gusts import (
    dryden_coefficient,
    dryden_step,
    one_minus_cosine,
    one_minus_cosine_step,
)
from hauq_env.sim.physical.hull import level_from_area, segment_area_into
from hauq_env.sim.physical.waves import (
    MAX_COMPONENTS,
    WAVE_COLUMNS,
    wave_elevation_at,
    wave_line_advance,
    wave_line_point_into,
    wave_line_start,
)
from hauq_env.sim.rotations import quat_derivative_into, rotmat_into
from hauq_env.sim.state import POS, POS0, QUAT, QUAT0, RATE, RATE0, RIGID_BODY, VEL, VEL0
from hauq_env.sim.termination import ROTOR_IMMERSED

__all__ = [
    "STATE_DIM",
    "POS",
    "VEL",
    "QUAT",
    "RATE",
    "BAYS",
    "ROTORS",
    "TURBULENCE",
    "IMMERSION_TIMER",
    "PARAM_DIM",
    "PARAM_SLICES",
    "NOISE_DIM",
    "SENSOR_NOISE",
    "state_derivative",
    "integrate",
    "integrate_parallel",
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

# --- state layout (the rigid body's 13 columns first, as in the paper model) ---------
STATE = RIGID_BODY.extend(("bays", 2), ("rotors", 4), ("turbulence", 3),
                          ("immersion_timer", 1))
STATE_DIM = STATE.size
_POS, _VEL, _QUAT, _RATE = POS0, VEL0, QUAT0, RATE0
#: Water volume of the front (+x) and rear bay [m^3].
BAYS = STATE["bays"]
#: Actual rotor forces (after the motor lag) [N].
ROTORS = STATE["rotors"]
#: Dryden turbulence (u along the mean wind, v, w up) [m/s], held over a step.
TURBULENCE = STATE["turbulence"]
#: Time a rotor has been under the surface without a break [s].
IMMERSION_TIMER = STATE["immersion_timer"]
_BAY, _ROT, _TURB, _IMM = BAYS.start, ROTORS.start, TURBULENCE.start, IMMERSION_TIMER.start

# --- parameter vector ------------------------------------------------------------
_LAYOUT = (
    ("dry_mass", 1), ("gravity", 1), ("arm_length", 1), ("yaw_coefficient", 1),
    ("nominal_yaw_coefficient", 1), ("inertia", 9),
    ("water_density", 1), ("solid_scale", 1),
    ("radius", 1), ("length", 1), ("n_strips", 1), ("axis_depth", 1), ("rotor_height", 1),
    ("bay_radius", 1), ("bay_length", 1), ("bay_center", 1),
    ("cross_drag", 1), ("axial_drag", 1), ("cross_added_mass", 1), ("axial_added_mass", 1),
    ("linear_damping", 1), ("angular_damping", 1), ("air_drag_area", 1), ("air_density", 1),
    ("discharge_coefficient", 1), ("hole_area", 2), ("drain_smoothing", 1),
    ("motor_tau_up", 1), ("motor_tau_down", 1), ("immersion_band", 1), ("water_effect", 1),
    ("rotor_radius", 1), ("max_immersion_time", 1), ("min_section_cos", 1),
    ("added_mass_rate", 1),
    ("mean_wind", 2), ("wind_axis", 2), ("turbulence_sigma", 3), ("turbulence_length", 3),
    ("wind_gust_speed", 1), ("wind_gust_direction", 3), ("wind_gust_start", 1),
    ("wind_gust_duration", 1), ("wind_gust_step", 1),
    ("gust_pulse_amplitude", 1), ("gust_pulse_direction", 3), ("gust_pulse_start", 1),
    ("gust_pulse_duration", 1),
    ("sensor_std", 4),
    ("crest_bound", 1), ("n_waves", 1), ("waves", MAX_COMPONENTS * WAVE_COLUMNS),
)
PARAMS = Layout(*_LAYOUT)
PARAM_SLICES: dict[str, slice] = PARAMS.slices
PARAM_DIM = PARAMS.size


def _c(name: str) -> int:
    return PARAMS.offset(name)


_M, _G, _ARM, _KAPPA, _KAPPA_NOM, _J = (_c(k) for k in (
    "dry_mass", "gravity", "arm_length", "yaw_coefficient", "nominal_yaw_coefficient", "inertia"))
_RHO, _SOLID = _c("water_density"), _c("solid_scale")
_R, _L, _NS, _DH, _HR = (_c(k) for k in (
    "radius", "length", "n_strips", "axis_depth", "rotor_height"))
_RI, _LB, _XB = _c("bay_radius"), _c("bay_length"), _c("bay_center")
_CDC, _CDA, _KC, _KA, _DLIN, _DANG, _CDA_AIR, _RHO_AIR = (_c(k) for k in (
    "cross_drag", "axial_drag", "cross_added_mass", "axial_added_mass", "linear_damping",
    "angular_damping", "air_drag_area", "air_density"))
_CD, _AH, _EPS = _c("discharge_coefficient"), _c("hole_area"), _c("drain_smoothing")
_TAU_UP, _TAU_DN, _DELTA, _KW, _RP, _TIMM, _CMIN = (_c(k) for k in (
    "motor_tau_up", "motor_tau_down", "immersion_band", "water_effect", "rotor_radius",
    "max_immersion_time", "min_section_cos"))
_UMEAN, _WAXIS, _TSIG, _TLEN = (_c(k) for k in (
    "mean_wind", "wind_axis", "turbulence_sigma", "turbulence_length"))
_WG_V, _WG_D, _WG_T0, _WG_T, _WG_STEP = (_c(k) for k in (
    "wind_gust_speed", "wind_gust_direction", "wind_gust_start", "wind_gust_duration",
    "wind_gust_step"))
_GP_A, _GP_D, _GP_T0, _GP_T = (_c(k) for k in (
    "gust_pulse_amplitude", "gust_pulse_direction", "gust_pulse_start", "gust_pulse_duration"))
_SENS, _CREST, _NW, _WAVES = (_c(k) for k in ("sensor_std", "crest_bound", "n_waves", "waves"))
_MDOT = _c("added_mass_rate")

#: Standard normal draws per env and control step: 3 Dryden, then 12 sensor noise
#: (position, velocity, attitude, body rates).
NOISE_DIM = 15
SENSOR_NOISE = slice(3, 15)
#: Fraction of a bay's volume over which inflow tapers to zero as it fills.
_FULL_TAPER = 1e-3
#: Termination code of a rotor that stayed under the surface too long.
ROTOR_IMMERSED_CODE = ROTOR_IMMERSED

# Scratch layout of the derivative (one row of ``dist`` in the RK4 kernel).
_S_MA, _S_AUG, _S_WAVE, _S_MP, _S_NU, _S_AV, _S_CS = 0, 36, 78, 85, 100, 106, 112
_SCRATCH_DIM = _S_CS + 4 * MAX_COMPONENTS
_DIST_DIM = 6


@njit(**INLINE_OPTIONS)
def _bay_state(th: np.ndarray, volume: float, k: int):
    """Water mass [kg], its position in the body (3) and inner level of bay ``k``."""
    ri, lb = th[_RI], th[_LB]
    vb = math.pi * ri * ri * lb
    v = min(max(volume, 0.0), vb)
    y_in = level_from_area(v / lb, ri)
    area, moment, _ = segment_area_into(y_in, ri)
    ybar = moment / area if area > 0.0 else -ri
    xk = th[_XB] if k == 0 else -th[_XB]
    # The water's centroid is body-fixed below the bay axis (the spec's r_k): the mass
    # matrix does not depend on the attitude, so energy is conserved with forces off.
    return th[_RHO] * v, xk, 0.0, -th[_DH] + ybar, y_in


@njit(**INLINE_OPTIONS)
def _section_normal(r: np.ndarray, cmin: float):
    """Upward normal of the section plane in the body (y, z) and c_theta."""
    ny, nz = r[2, 1], r[2, 2]
    nn = math.sqrt(ny * ny + nz * nz)
    if nn > 1e-12:
        ny, nz = ny / nn, nz / nn
    else:
        ny, nz = 0.0, 1.0
    return ny, nz, max(nn, cmin)


@njit(**INLINE_OPTIONS)
def _mass_into(th: np.ndarray, x: np.ndarray, r: np.ndarray, out: np.ndarray) -> None:
    """Mass properties about ``O``: ``out[0]`` m, ``out[1:4]`` c, ``out[4:13]`` J_O,
    ``out[13:15]`` inner levels of the bays."""
    m = th[_M]
    sx = sy = sz = 0.0
    for a in range(9):
        out[4 + a] = th[_J + a]
    for k in range(2):
        mk, rx, ry, rz, y_in = _bay_state(th, x[_BAY + k], k)
        out[13 + k] = y_in
        m += mk
        sx += mk * rx
        sy += mk * ry
        sz += mk * rz
        rr = rx * rx + ry * ry + rz * rz
        rv = (rx, ry, rz)
        for a in range(3):
            for b in range(3):
                out[4 + 3 * a + b] += mk * ((rr if a == b else 0.0) - rv[a] * rv[b])
    out[0] = m
    out[1], out[2], out[3] = sx / m, sy / m, sz / m


@njit(**INLINE_OPTIONS)
def _add_point_mass(ma: np.ndarray, mass: float, px: float, py: float, pz: float,
                    d0: float, d1: float, d2: float) -> None:
    """``M_A += mass h h^T``, ``h`` the row mapping ``nu`` to the velocity of point
    ``p`` along direction ``d`` (body): ``h = [d, p x d]``."""
    h3 = py * d2 - pz * d1
    h4 = pz * d0 - px * d2
    h5 = px * d1 - py * d0
    h = (d0, d1, d2, h3, h4, h5)
    for a in range(6):
        ha = mass * h[a]
        if ha != 0.0:
            for b in range(6):
                ma[6 * a + b] += ha * h[b]


@njit(**INLINE_OPTIONS)
def _add_cross_flow_mass(ma: np.ndarray, m0: float, m1: float, m2: float, dh: float) -> None:
    """``M_A += sum_j m_j (h_y h_y^T + h_z h_z^T)`` for points ``(x_j, 0, -dh)``, with
    ``h_y = (0, 1, 0, dh, 0, x_j)``, ``h_z = (0, 0, 1, 0, -x_j, 0)`` and the moments
    ``m0 = sum m_j``, ``m1 = sum m_j x_j``, ``m2 = sum m_j x_j^2``."""
    entries = ((1, 1, m0), (1, 3, m0 * dh), (1, 5, m1), (3, 3, m0 * dh * dh), (3, 5, m1 * dh),
               (5, 5, m2), (2, 2, m0), (2, 4, -m1), (4, 4, m2))
    for a, b, v in entries:
        ma[6 * a + b] += v
        if a != b:
            ma[6 * b + a] += v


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
def _cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@njit(**INLINE_OPTIONS)
def _buoyancy(fb: float, area: float, moment: float, px: float, pz: float, ny: float,
              nz: float, e3x: float, e3y: float, e3z: float):
    """Body force and moment about O of ``fb area`` up (world) acting at the centroid
    ``(px, 0, pz) + (moment / area) n`` of a submerged section (``fb = rho g dx``)."""
    t0, t1, t2 = _cross(px, 0.0, pz, e3x, e3y, e3z)
    u0, u1, u2 = _cross(0.0, ny, nz, e3x, e3y, e3z)
    return (fb * area * e3x, fb * area * e3y, fb * area * e3z, fb * (area * t0 + moment * u0),
            fb * (area * t1 + moment * u1), fb * (area * t2 + moment * u2))


@njit(**INLINE_OPTIONS)
def _rotor_thrust_factor(th: np.ndarray, t: float, x: np.ndarray, r: np.ndarray, i: int,
                         ) -> float:
    """Thrust factor of rotor ``i``: immersion loss (smoothstep over 2 delta) times the
    optional water (ground) effect."""
    lx, ly = ROTOR_POSITIONS[i, 0] * th[_ARM], ROTOR_POSITIONS[i, 1] * th[_ARM]
    hr = th[_HR]
    wx = x[_POS] + r[0, 0] * lx + r[0, 1] * ly + r[0, 2] * hr
    wy = x[_POS + 1] + r[1, 0] * lx + r[1, 1] * ly + r[1, 2] * hr
    wz = x[_POS + 2] + r[2, 0] * lx + r[2, 1] * ly + r[2, 2] * hr
    delta = th[_DELTA]
    eta = 0.0
    if wz < th[_CREST] + delta:
        eta = wave_elevation_at(th, _WAVES, int(th[_NW]), t, wx, wy)
    u = min(max((eta - wz + delta) / (2.0 * delta), 0.0), 1.0)
    factor = 1.0 - u * u * (3.0 - 2.0 * u)
    if th[_KW] > 0.0:
        height = max(wz - eta, 0.5 * th[_RP])
        q = th[_RP] / (4.0 * height)
        factor /= 1.0 - th[_KW] * q * q
    return factor


@njit(**INLINE_OPTIONS)
def _hull_clear(th: np.ndarray, x: np.ndarray, r: np.ndarray) -> bool:
    """True if no point of the hull can touch the highest possible crest."""
    z_mid = x[_POS + 2] - th[_DH] * r[2, 2]
    lowest = z_mid - 0.5 * th[_L] * abs(r[2, 0]) - th[_R]
    return lowest > th[_CREST] + 1e-9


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

    ``forces`` are the commanded rotor forces (the motor lag acts on them).
    """
    rotmat_into(x[_QUAT:_QUAT + 4], r)
    g, rho = th[_G], th[_RHO]
    e3x, e3y, e3z = r[2, 0], r[2, 1], r[2, 2]  # world up in the body frame
    vwx, vwy, vwz = x[_VEL], x[_VEL + 1], x[_VEL + 2]
    vbx = r[0, 0] * vwx + r[1, 0] * vwy + r[2, 0] * vwz
    vby = r[0, 1] * vwx + r[1, 1] * vwy + r[2, 1] * vwz
    vbz = r[0, 2] * vwx + r[1, 2] * vwy + r[2, 2] * vwz
    wx, wy, wz = x[_RATE], x[_RATE + 1], x[_RATE + 2]
    ny, nz, cth = _section_normal(r, th[_CMIN])

    # Mass properties (moving centre of mass, inertia about O); levels in sc[13:15].
    mp = sc[_S_MP:_S_MP + 15]
    _mass_into(th, x, r, mp)
    m = mp[0]
    cx, cy, cz = mp[1], mp[2], mp[3]
    jo = mp[4:13]
    y_in0, y_in1 = mp[13], mp[14]
    ma = sc[_S_MA:_S_MA + 36]
    for a in range(36):
        ma[a] = 0.0

    fx = fy = fz = 0.0  # body force on O [N]
    mx = my = mz = 0.0  # body moment about O [N m]
    ssum = 0.0
    mc0 = mc1 = mc2 = 0.0  # cross-flow added mass and its first and second x moments
    sdot_sum = 0.0  # sum of the strips' submerged-fraction rates (exit term)
    urx = ury = urz = 0.0  # s-weighted relative flow
    awx_s = 0.0
    uwbx = uwby = uwbz = 0.0  # s-weighted water velocity (body)
    radius, ri, dh = th[_R], th[_RI], th[_DH]
    n_strips = int(th[_NS])
    dxs = th[_L] / n_strips
    n_waves = int(th[_NW])
    wave = sc[_S_WAVE:_S_WAVE + 7]
    wet = not _hull_clear(th, x, r)
    area_full = math.pi * radius * radius
    if wet:
        bay_lo0, bay_hi0 = th[_XB] - 0.5 * th[_LB], th[_XB] + 0.5 * th[_LB]
        # The strips lie on a line along b1: their wave phases advance by a rotation.
        x0 = -0.5 * th[_L] + 0.5 * dxs
        phases = sc[_S_CS:_S_CS + 4 * n_waves]
        wave_line_start(th, _WAVES, n_waves, t, x[_POS] + r[0, 0] * x0 - r[0, 2] * dh,
                        x[_POS + 1] + r[1, 0] * x0 - r[1, 2] * dh, r[0, 0], r[1, 0], dxs, phases)
        for j in range(n_strips):
            xj = x0 + dxs * j
            if j > 0:
                wave_line_advance(n_waves, phases)
            # strip axis point, world
            pwz = x[_POS + 2] + r[2, 0] * xj - r[2, 2] * dh
            wave_line_point_into(th, _WAVES, n_waves, pwz, phases, wave)
            yj = (wave[0] - pwz) / cth
            ae, m1e, dae = segment_area_into(yj, radius)
            if ae == 0.0:
                continue
            lo, hi = xj - 0.5 * dxs, xj + 0.5 * dxs
            chi = (max(min(hi, bay_hi0) - max(lo, bay_lo0), 0.0)
                   + max(min(hi, -bay_lo0) - max(lo, -bay_hi0), 0.0)) / dxs
            ad, m1d = ae, m1e
            if chi > 0.0:
                ab, m1b, _ = segment_area_into(yj, ri)
                ad -= chi * ab
                m1d -= chi * m1b
            ad *= th[_SOLID]
            m1d *= th[_SOLID]
            s = ae / area_full
            ssum += s
            # buoyancy rho g (A dx) e3 at the strip's centre of buoyancy p + ybar n
            b0, b1, b2, b3, b4, b5 = _buoyancy(rho * g * dxs, ad, m1d, xj, -dh, ny, nz,
                                               e3x, e3y, e3z)
            fx += b0
            fy += b1
            fz += b2
            mx += b3
            my += b4
            mz += b5
            # relative flow at the strip (body)
            uwx = r[0, 0] * wave[1] + r[1, 0] * wave[2] + r[2, 0] * wave[3]
            uwy = r[0, 1] * wave[1] + r[1, 1] * wave[2] + r[2, 1] * wave[3]
            uwz = r[0, 2] * wave[1] + r[1, 2] * wave[2] + r[2, 2] * wave[3]
            awbx = r[0, 0] * wave[4] + r[1, 0] * wave[5] + r[2, 0] * wave[6]
            awby = r[0, 1] * wave[4] + r[1, 1] * wave[5] + r[2, 1] * wave[6]
            awbz = r[0, 2] * wave[4] + r[1, 2] * wave[5] + r[2, 2] * wave[6]
            cwx, cwy, cwz = _cross(wx, wy, wz, xj, 0.0, -dh)
            ux, uy, uz = vbx + cwx - uwx, vby + cwy - uwy, vbz + cwz - uwz
            urx += s * ux
            ury += s * uy
            urz += s * uz
            uwbx += s * uwx
            uwby += s * uwy
            uwbz += s * uwz
            awx_s += s * awbx
            # cross-flow drag
            ucn = math.sqrt(uy * uy + uz * uz)
            kd = -0.5 * rho * th[_CDC] * 2.0 * radius * dxs * s * ucn
            # wave forcing: Froude-Krylov on the displaced volume + cross-flow added mass
            mc = th[_KC] * rho * area_full * s * dxs
            fvol = rho * ad * dxs
            sfx = fvol * awbx
            sfy = kd * uy + (fvol + mc) * awby
            sfz = kd * uz + (fvol + mc) * awbz
            if th[_MDOT] != 0.0:
                # Exit term -m_A' nu_r: m_c' = k_c rho dx A'(y) y', y' = (w - z') / c_theta
                # with w the water's and z' the strip's vertical speed (world).
                zdot = (r[2, 0] * (vbx + cwx) + r[2, 1] * (vby + cwy)
                        + r[2, 2] * (vbz + cwz))
                sdot = dae * (wave[3] - zdot) / cth / area_full
                mdot = th[_KC] * rho * area_full * dxs * sdot
                sfy -= mdot * uy
                sfz -= mdot * uz
                sdot_sum += sdot
            fx += sfx
            fy += sfy
            fz += sfz
            t0, t1, t2 = _cross(xj, 0.0, -dh, sfx, sfy, sfz)
            mx += t0
            my += t1
            mz += t2
            mc0 += mc
            mc1 += mc * xj
            mc2 += mc * xj * xj
    sbar = ssum / n_strips
    if ssum > 0.0:
        urx, ury, urz = urx / ssum, ury / ssum, urz / ssum
        uwbx, uwby, uwbz = uwbx / ssum, uwby / ssum, uwbz / ssum
        awx_s /= ssum
        # axial drag and axial added mass at the hull centre (0, 0, -dh)
        fa = -0.5 * rho * th[_CDA] * area_full * sbar * abs(urx) * urx
        mass_a = th[_KA] * rho * area_full * th[_L] * sbar
        fax = fa + mass_a * awx_s
        if th[_MDOT] != 0.0:  # axial part of the exit term
            fax -= th[_KA] * rho * area_full * th[_L] * (sdot_sum / n_strips) * urx
        fx += fax
        my += -dh * fax
        # Cross-flow added mass of the strips at (x_j, 0, -dh), summed by moments of x_j:
        # sum_j m_j h h^T for the body y and z directions (h = [d, p x d]).
        _add_cross_flow_mass(ma, mc0, mc1, mc2, dh)
        _add_point_mass(ma, mass_a, 0.0, 0.0, -dh, 1.0, 0.0, 0.0)
        # linear damping
        kl = -th[_DLIN] * sbar
        lx, ly, lz = kl * urx, kl * ury, kl * urz
        fx += lx
        fy += ly
        fz += lz
        t0, t1, t2 = _cross(0.0, 0.0, -dh, lx, ly, lz)
        ka = th[_DANG] * sbar
        mx += t0 - ka * wx
        my += t1 - ka * wy
        mz += t2 - ka * wz

    # Bays: buoyancy of the water below the outside waterline; drainage.
    for k in range(2):
        xk = th[_XB] if k == 0 else -th[_XB]
        y_in = y_in0 if k == 0 else y_in1
        y_ext = -2.0 * ri
        if wet:
            bwx = x[_POS] + r[0, 0] * xk - r[0, 2] * dh
            bwy = x[_POS + 1] + r[1, 0] * xk - r[1, 2] * dh
            bwz = x[_POS + 2] + r[2, 0] * xk - r[2, 2] * dh
            eta = wave_elevation_at(th, _WAVES, n_waves, t, bwx, bwy)
            y_ext = (eta - bwz) / cth
        ab, m1b, _ = segment_area_into(min(y_in, y_ext), ri)
        b0, b1, b2, b3, b4, b5 = _buoyancy(rho * g * th[_LB], ab, m1b, xk, -dh, ny, nz,
                                           e3x, e3y, e3z)
        fx += b0
        fy += b1
        fz += b2
        mx += b3
        my += b4
        mz += b5
        head = cth * (y_in - max(y_ext, -ri))
        eps = th[_EPS]
        q = th[_CD] * th[_AH + k] * math.sqrt(2.0 * g) * head / (head * head + eps * eps) ** 0.25
        vol = x[_BAY + k]
        vmax = math.pi * ri * ri * th[_LB]
        if q > 0.0 and vol <= 0.0:
            q = 0.0
        elif q < 0.0:
            # inflow stops as the bay fills (linear taper over its last 0.1 %)
            q *= min(max((vmax - vol) / (_FULL_TAPER * vmax), 0.0), 1.0)
        dx[_BAY + k] = -q

    # Gravity at the centre of mass.
    gx, gy, gz = -m * g * e3x, -m * g * e3y, -m * g * e3z
    fx += gx
    fy += gy
    fz += gz
    t0, t1, t2 = _cross(cx, cy, cz, gx, gy, gz)
    mx += t0
    my += t1
    mz += t2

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
    fx += r[0, 0] * ewx + r[1, 0] * ewy + r[2, 0] * ewz
    fy += r[0, 1] * ewx + r[1, 1] * ewy + r[2, 1] * ewz
    fz += r[0, 2] * ewx + r[1, 2] * ewy + r[2, 2] * ewz

    # Rotors: lagged forces, immersion loss, X mixer (thrust along b3).
    for i in range(4):
        fi = x[_ROT + i]
        tau = th[_TAU_UP] if forces[i] > fi else th[_TAU_DN]
        dx[_ROT + i] = (forces[i] - fi) / tau
        wr[i] = fi * _rotor_thrust_factor(th, t, x, r, i)
    wrench_into(wr, th[_ARM], th[_KAPPA], wr)
    fz += wr[0]
    mx += wr[1]
    my += wr[2]
    mz += wr[3]

    # Coriolis terms: rigid body with nu, added mass with nu_r.
    ax_, ay_, az_ = _cross(wx, wy, wz, cx, cy, cz)
    ax_, ay_, az_ = m * (vbx + ax_), m * (vby + ay_), m * (vbz + az_)
    hx, hy, hz = _cross(cx, cy, cz, vbx, vby, vbz)
    bx_ = m * hx + jo[0] * wx + jo[1] * wy + jo[2] * wz
    by_ = m * hy + jo[3] * wx + jo[4] * wy + jo[5] * wz
    bz_ = m * hz + jo[6] * wx + jo[7] * wy + jo[8] * wz
    c0, c1, c2 = _cross(ax_, ay_, az_, wx, wy, wz)
    fx += c0
    fy += c1
    fz += c2
    c0, c1, c2 = _cross(ax_, ay_, az_, vbx, vby, vbz)
    d0, d1, d2 = _cross(bx_, by_, bz_, wx, wy, wz)
    mx += c0 + d0
    my += c1 + d1
    mz += c2 + d2
    if wet:
        nr = (vbx - uwbx, vby - uwby, vbz - uwbz, wx, wy, wz)
        av = sc[_S_AV:_S_AV + 6]
        for a in range(6):
            acc = 0.0
            for b in range(6):
                acc += ma[6 * a + b] * nr[b]
            av[a] = acc
        c0, c1, c2 = _cross(av[0], av[1], av[2], wx, wy, wz)
        fx += c0
        fy += c1
        fz += c2
        c0, c1, c2 = _cross(av[0], av[1], av[2], nr[0], nr[1], nr[2])
        d0, d1, d2 = _cross(av[3], av[4], av[5], wx, wy, wz)
        mx += c0 + d0
        my += c1 + d1
        mz += c2 + d2

    # Assemble [M_RB + M_A | tau] and solve for nu'.
    aug = sc[_S_AUG:_S_AUG + 42]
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
    aug[6], aug[13], aug[20] = fx, fy, fz
    aug[27], aug[34], aug[41] = mx, my, mz
    nu = sc[_S_NU:_S_NU + 6]
    _solve6_into(aug, nu)

    # Kinematics.
    ax_, ay_, az_ = _cross(wx, wy, wz, vbx, vby, vbz)
    ax_, ay_, az_ = nu[0] + ax_, nu[1] + ay_, nu[2] + az_
    for k in range(3):
        dx[_POS + k] = x[_VEL + k]
        dx[_VEL + k] = r[k, 0] * ax_ + r[k, 1] * ay_ + r[k, 2] * az_
        dx[_RATE + k] = nu[3 + k]
    quat_derivative_into(x[_QUAT:_QUAT + 4], x[_RATE:_RATE + 3], dx[_QUAT:_QUAT + 4])
    for k in range(3):
        dx[_TURB + k] = 0.0
    dx[_IMM] = 0.0


# The one RK4 code (hauq_env.sim.integrator) compiled against this derivative.
_KERNELS = compile_integrators(_derivative_into, _SCRATCH_DIM, __file__, prefix="physical_")
integrate = _KERNELS.integrate
integrate_parallel = _KERNELS.integrate_parallel
#: Batched derivative ``(t, x, forces, theta, noise) -> (n, STATE_DIM)``.
state_derivative = _KERNELS.state_derivative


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
    sc = np.empty(_SCRATCH_DIM)
    for i in range(n):
        th = theta[i]
        _derivative_into(t[i], x[i], forces[i], th, noise[i], r, wr, sc, dx)
        rotmat_into(x[i, _QUAT:_QUAT + 4], r)
        wrench_into(forces[i], th[_ARM], th[_KAPPA_NOM], wr)
        for k in range(3):
            out[i, k] = th[_M] * dx[_VEL + k] - wr[0] * r[k, 2]
        out[i, 2] += th[_M] * th[_G]
        wx, wy, wz = x[i, _RATE], x[i, _RATE + 1], x[i, _RATE + 2]
        jw = np.empty(3)
        for k in range(3):
            jw[k] = th[_J + 3 * k] * wx + th[_J + 3 * k + 1] * wy + th[_J + 3 * k + 2] * wz
            out[i, 3 + k] = (th[_J + 3 * k] * dx[_RATE] + th[_J + 3 * k + 1] * dx[_RATE + 1]
                             + th[_J + 3 * k + 2] * dx[_RATE + 2])
        out[i, 3] -= wr[1] - (wy * jw[2] - wz * jw[1])
        out[i, 4] -= wr[2] - (wz * jw[0] - wx * jw[2])
        out[i, 5] -= wr[3] - (wx * jw[1] - wy * jw[0])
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
        _mass_into(theta[i], x[i], r, out[i])
    return out[:, :13].copy()


@njit(**JIT_OPTIONS)
def mass_matrix(t: np.ndarray, x: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``(n, 6, 6)``: M_RB(c) + M_A(s) as assembled by the derivative (for tests)."""
    n = x.shape[0]
    out = np.empty((n, 6, 6))
    dx = np.empty(x.shape[1])
    r = np.empty((3, 3))
    wr = np.empty(4)
    sc = np.empty(_SCRATCH_DIM)
    f = np.zeros(4)
    nz = np.zeros(NOISE_DIM)
    for i in range(n):
        th = theta[i]
        _derivative_into(t[i], x[i], f, th, nz, r, wr, sc, dx)
        # sc[_S_MA] still holds M_A; rebuild M_RB from the mass properties.
        rotmat_into(x[i, _QUAT:_QUAT + 4], r)
        mp = np.empty(15)
        _mass_into(th, x[i], r, mp)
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
    sc = np.empty(_SCRATCH_DIM)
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
        _mass_into(th, xs, r, mp)
        m, cx, cy, cz = mp[0], mp[1], mp[2], mp[3]
        gb = (-m * r[2, 0], -m * r[2, 1], -m * r[2, 2])
        tg = _cross(cx, cy, cz, gb[0], gb[1], gb[2])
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
        th = theta[i]
        xi = x[i]
        ux = th[_UMEAN] - xi[_VEL]
        uy = th[_UMEAN + 1] - xi[_VEL + 1]
        speed = math.sqrt(ux * ux + uy * uy)
        for k in range(3):
            if th[_TSIG + k] > 0.0:
                a = dryden_coefficient(speed, dt, th[_TLEN + k])
                xi[_TURB + k] = dryden_step(xi[_TURB + k], a, th[_TSIG + k], noise[i, k])
        rotmat_into(xi[_QUAT:_QUAT + 4], r)
        under = False
        for j in range(4):
            lx, ly = ROTOR_POSITIONS[j, 0] * th[_ARM], ROTOR_POSITIONS[j, 1] * th[_ARM]
            hr = th[_HR]
            wz = xi[_POS + 2] + r[2, 0] * lx + r[2, 1] * ly + r[2, 2] * hr
            if wz < th[_CREST]:
                wxp = xi[_POS] + r[0, 0] * lx + r[0, 1] * ly + r[0, 2] * hr
                wyp = xi[_POS + 1] + r[1, 0] * lx + r[1, 1] * ly + r[1, 2] * hr
                if wz < wave_elevation_at(th, _WAVES, int(th[_NW]), t[i], wxp, wyp):
                    under = True
        xi[_IMM] = xi[_IMM] + dt if under else 0.0
        if xi[_IMM] > th[_TIMM]:
            code[i] = ROTOR_IMMERSED_CODE
    return code


@njit(**JIT_OPTIONS)
def sense(obs: np.ndarray, theta: np.ndarray, noise: np.ndarray, high: np.ndarray) -> None:
    """Sensor noise on observations in place (white, Gaussian, per step).

    Position error, velocity and body rates get additive noise of standard
    deviation ``sensor_std[0, 1, 3]``; the attitude is rotated by ``Exp(S(d))``,
    ``d ~ N(0, sensor_std[2]^2 I)`` (right-multiplied: a body-frame error). The
    noisy observation is clipped to the observation space ``[-high, high]``.
    """
    n = obs.shape[0]
    rm = np.empty((3, 3))
    for i in range(n):
        th = theta[i]
        nz = noise[i]
        sp, sv, sa, sr = th[_SENS], th[_SENS + 1], th[_SENS + 2], th[_SENS + 3]
        if sp == 0.0 and sv == 0.0 and sa == 0.0 and sr == 0.0:
            continue
        for k in range(3):
            obs[i, k] += sp * nz[3 + k]
            obs[i, 3 + k] += sv * nz[6 + k]
            obs[i, 15 + k] += sr * nz[12 + k]
        if sa > 0.0:
            d0, d1, d2 = sa * nz[9], sa * nz[10], sa * nz[11]
            ang = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            # Rodrigues: E = I + sin(a)/a S(d) + (1 - cos(a))/a^2 S(d)^2
            if ang > 0.0:
                s1 = math.sin(ang) / ang
                s2 = (1.0 - math.cos(ang)) / (ang * ang)
            else:
                s1, s2 = 1.0, 0.5
            sk = ((0.0, -d2, d1), (d2, 0.0, -d0), (-d1, d0, 0.0))
            e = np.empty((3, 3))
            for a in range(3):
                for b in range(3):
                    sq = 0.0
                    for c in range(3):
                        sq += sk[a][c] * sk[c][b]
                    e[a, b] = (1.0 if a == b else 0.0) + s1 * sk[a][b] + s2 * sq
            for a in range(3):
                for b in range(3):
                    rm[a, b] = obs[i, 6 + 3 * a + b]
            for a in range(3):
                for b in range(3):
                    obs[i, 6 + 3 * a + b] = (rm[a, 0] * e[0, b] + rm[a, 1] * e[1, b]
                                             + rm[a, 2] * e[2, b])
        for j in range(obs.shape[1]):
            obs[i, j] = min(high[j], max(-high[j], obs[i, j]))


def water_mass(t: np.ndarray, x: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Water aboard, ``rho (V_front + V_rear)`` [kg], shape ``(n,)``."""
    return theta[:, _RHO] * x[:, BAYS].sum(axis=1)


class PhysicalModel(PhysicsModel):
    """The physical mode behind the :class:`PhysicsModel` interface."""

    name = "physical"
    state_dim = STATE_DIM
    noise_dim = NOISE_DIM
    noisy_observation = True
    global_name = "PHYSICAL"

    def integrate(self, t, x, forces, theta, noise, h, n_steps, parallel):
        kernel = integrate_parallel if parallel else integrate
        return kernel(t, x, forces, theta, noise, h, n_steps)

    def disturbance(self, t, x, forces, theta, noise):
        return lumped_disturbance(t, x, forces, theta, noise)

    def water_mass(self, t, x, theta):
        return water_mass(t, x, theta)

    def after_step(self, t, x, theta, noise, dt):
        return after_step(t, x, theta, noise, dt)

    def sense(self, obs, theta, noise, high):
        sense(obs, theta, noise, high)

    def rotor_forces(self, x, commanded):
        return x[:, ROTORS].copy()  # the lagged rotors' actual forces


#: The physical model.
PHYSICAL = PhysicalModel()
