"""The hull's strips in the water: buoyancy at each strip's centre of buoyancy against the
local wave surface, cross-flow and axial drag, linear damping, strip-wise added mass and the
wave (Froude-Krylov + added-mass) forcing, relative to the waves' orbital velocity.

See ``docs/physical-mode.md``. Called by the physical derivative for a hull that can touch
the water (:func:`hull_clear` is false).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.sim.jit import INLINE_OPTIONS, JIT_OPTIONS
from hauq_env.sim.physical.hull import add_buoyancy, axis_point, segment_area_into
from hauq_env.sim.physical.layout import PARAMS
from hauq_env.sim.physical.wave_cache import (
    linearized,
    mark_strips_recorded,
    strip_record,
    strips_recorded,
)
from hauq_env.sim.physical.waves import (
    wave_expanded_into,
    wave_line_advance,
    wave_line_expansion_into,
    wave_line_point_into,
    wave_line_start,
)
from hauq_env.sim.rotations import cross
from hauq_env.sim.state import POS0 as _POS

__all__ = ["hull_clear", "strip_waves_into", "strips_into", "add_point_mass",
           "add_cross_flow_mass"]

_R, _L, _NS, _DH, _RI, _LB, _XB, _SOLID = (PARAMS.offset(k) for k in (
    "radius", "length", "n_strips", "axis_depth", "bay_radius", "bay_length", "bay_center",
    "solid_scale"))
_CDC, _CDA, _KC, _KA, _DLIN, _DANG, _MDOT = (PARAMS.offset(k) for k in (
    "cross_drag", "axial_drag", "cross_added_mass", "axial_added_mass", "linear_damping",
    "angular_damping", "added_mass_rate"))
_CREST, _NW, _WAVES = (PARAMS.offset(k) for k in ("crest_bound", "n_waves", "waves"))


@njit(**INLINE_OPTIONS)
def add_point_mass(ma: np.ndarray, mass: float, px: float, py: float, pz: float,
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
def add_cross_flow_mass(ma: np.ndarray, m0: float, m1: float, m2: float, dh: float) -> None:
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
def hull_clear(th: np.ndarray, x: np.ndarray, r: np.ndarray) -> bool:
    """True if no point of the hull can touch the highest possible crest."""
    z_mid = x[_POS + 2] - th[_DH] * r[2, 2]
    lowest = z_mid - 0.5 * th[_L] * abs(r[2, 0]) - th[_R]
    return lowest > th[_CREST] + 1e-9


# Not inlined: one call per derivative evaluation; kept apart from the strip loop below
# so that the loop compiles the same whatever the wave evaluation (inlining both
# evaluation paths into it made calm water 40 % slower).
@njit(**JIT_OPTIONS)
def strip_waves_into(t: float, x: np.ndarray, th: np.ndarray, r: np.ndarray,
                     phases_all: np.ndarray, lw: np.ndarray, out: np.ndarray) -> None:
    """The water at each strip's axis point: ``out[7 j:7 j + 7]`` = eta [m], velocity
    (world) [m/s], acceleration (world) [m/s^2] of strip ``j``.

    Calm water gives zeros. In a linearised step
    (:mod:`~hauq_env.sim.physical.wave_cache`) the first call records each strip's
    expansion and later calls evaluate it; otherwise the components are summed along
    the hull (phases advanced by a rotation from strip to strip).
    """
    n_strips = int(th[_NS])
    n_waves = int(th[_NW])
    if n_waves == 0:
        for k in range(7 * n_strips):
            out[k] = 0.0
        return
    dh = th[_DH]
    dxs = th[_L] / n_strips
    x0 = -0.5 * th[_L] + 0.5 * dxs
    phases = phases_all[:4 * n_waves]
    lin = linearized(lw)
    reuse = lin and strips_recorded(lw)
    if not reuse:
        p0x, p0y, _ = axis_point(x, r, x0, dh)
        wave_line_start(th, _WAVES, n_waves, t, p0x, p0y, r[0, 0], r[1, 0], dxs, phases)
    for j in range(n_strips):
        xj = x0 + dxs * j
        if j > 0 and not reuse:
            wave_line_advance(n_waves, phases)
        pwx, pwy, pwz = axis_point(x, r, xj, dh)
        if lin:
            rec = strip_record(j)
            if not reuse:
                wave_line_expansion_into(th, _WAVES, n_waves, t, pwx, pwy, pwz, phases, lw,
                                         rec)
            wave_expanded_into(lw, rec, t, pwx, pwy, pwz, out, 7 * j)
        else:
            wave_line_point_into(th, _WAVES, n_waves, pwz, phases, out, 7 * j)
    if lin and not reuse:
        mark_strips_recorded(lw)


@njit(**INLINE_OPTIONS)
def strips_into(t: float, x: np.ndarray, th: np.ndarray, r: np.ndarray, rho: float,
                g: float, vbx: float, vby: float, vbz: float, wx: float, wy: float,
                wz: float, ny: float, nz: float, cth: float, ma: np.ndarray,
                waves_all: np.ndarray, phases_all: np.ndarray, lw: np.ndarray,
                acc: np.ndarray):
    """Add the strips' wrench to ``acc`` (body force [N], moment about O [N m]) and their
    added mass to ``ma`` (6 x 6, row-major).

    Args:
        t: time [s]. x: state. th: parameters. r: R(q).
        rho, g: water density [kg/m^3], gravity [m/s^2].
        vbx, vby, vbz: body velocity of O [m/s]. wx, wy, wz: body rates [rad/s].
        ny, nz, cth: upward normal of the section plane (body y, z) and c_theta.
        ma: ``(36,)`` added-mass accumulator.
        waves_all, phases_all, lw: scratch of :func:`strip_waves_into`.
        acc: ``(6,)`` wrench accumulator.

    Returns:
        The submersion-weighted water velocity in the body frame (3) [m/s].
    """
    e3x, e3y, e3z = r[2, 0], r[2, 1], r[2, 2]  # world up in the body frame
    ssum = 0.0
    mc0 = mc1 = mc2 = 0.0  # cross-flow added mass and its first and second x moments
    sdot_sum = 0.0  # sum of the strips' submerged-fraction rates (exit term)
    urx = ury = urz = 0.0  # s-weighted relative flow
    awx_s = 0.0
    uwbx = uwby = uwbz = 0.0  # s-weighted water velocity (body)
    radius, ri, dh = th[_R], th[_RI], th[_DH]
    n_strips = int(th[_NS])
    dxs = th[_L] / n_strips
    area_full = math.pi * radius * radius
    bay_lo0, bay_hi0 = th[_XB] - 0.5 * th[_LB], th[_XB] + 0.5 * th[_LB]
    x0 = -0.5 * th[_L] + 0.5 * dxs
    strip_waves_into(t, x, th, r, phases_all, lw, waves_all)
    for j in range(n_strips):
        xj = x0 + dxs * j
        # strip axis point, world, and the water there (eta, velocity, acceleration)
        _, _, pwz = axis_point(x, r, xj, dh)
        w0 = 7 * j  # eta, velocity, acceleration (world) of the water at the strip
        eta, qx, qy, qz = waves_all[w0], waves_all[w0 + 1], waves_all[w0 + 2], waves_all[w0 + 3]
        gx, gy, gz = waves_all[w0 + 4], waves_all[w0 + 5], waves_all[w0 + 6]
        yj = (eta - pwz) / cth
        ae, m1e, dae = segment_area_into(yj, radius)
        if ae == 0.0:
            continue
        lo, hi = xj - 0.5 * dxs, xj + 0.5 * dxs
        chi = (max(min(hi, bay_hi0) - max(lo, bay_lo0), 0.0)
               + max(min(hi, -bay_lo0) - max(lo, -bay_hi0), 0.0)) / dxs
        ad, m1d = ae, m1e
        ab = 0.0
        if chi > 0.0:
            ab, m1b, _ = segment_area_into(yj, ri)
            ad -= chi * ab
            m1d -= chi * m1b
        ad *= th[_SOLID]
        m1d *= th[_SOLID]
        s = ae / area_full
        ssum += s
        # buoyancy rho g (A dx) e3 at the strip's centre of buoyancy p + ybar n
        add_buoyancy(acc, rho * g * dxs, ad, m1d, xj, -dh, ny, nz, e3x, e3y, e3z)
        # relative flow at the strip (body)
        uwx = r[0, 0] * qx + r[1, 0] * qy + r[2, 0] * qz
        uwy = r[0, 1] * qx + r[1, 1] * qy + r[2, 1] * qz
        uwz = r[0, 2] * qx + r[1, 2] * qy + r[2, 2] * qz
        awbx = r[0, 0] * gx + r[1, 0] * gy + r[2, 0] * gz
        awby = r[0, 1] * gx + r[1, 1] * gy + r[2, 1] * gz
        awbz = r[0, 2] * gx + r[1, 2] * gy + r[2, 2] * gz
        cwx, cwy, cwz = cross(wx, wy, wz, xj, 0.0, -dh)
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
        # wave forcing: Froude-Krylov + cross-flow added mass. The pressure gradient acts
        # on the whole volume the water surrounds: the sealed part and the flooded bays'
        # water below the outside waterline, which moves with the hull.
        mc = th[_KC] * rho * area_full * s * dxs
        fvol = rho * (ad + chi * ab) * dxs
        sfx = fvol * awbx
        sfy = kd * uy + (fvol + mc) * awby
        sfz = kd * uz + (fvol + mc) * awbz
        if th[_MDOT] != 0.0:
            # Exit term -m_A' nu_r: m_c' = k_c rho dx A'(y) y', y' = (w - z') / c_theta
            # with w the water's and z' the strip's vertical speed (world).
            zdot = (r[2, 0] * (vbx + cwx) + r[2, 1] * (vby + cwy)
                    + r[2, 2] * (vbz + cwz))
            sdot = dae * (qz - zdot) / cth / area_full
            mdot = th[_KC] * rho * area_full * dxs * sdot
            sfy -= mdot * uy
            sfz -= mdot * uz
            sdot_sum += sdot
        acc[0] += sfx
        acc[1] += sfy
        acc[2] += sfz
        t0, t1, t2 = cross(xj, 0.0, -dh, sfx, sfy, sfz)
        acc[3] += t0
        acc[4] += t1
        acc[5] += t2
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
        acc[0] += fax
        acc[4] += -dh * fax
        # Cross-flow added mass of the strips at (x_j, 0, -dh), summed by moments of x_j:
        # sum_j m_j h h^T for the body y and z directions (h = [d, p x d]).
        add_cross_flow_mass(ma, mc0, mc1, mc2, dh)
        add_point_mass(ma, mass_a, 0.0, 0.0, -dh, 1.0, 0.0, 0.0)
        # linear damping
        kl = -th[_DLIN] * sbar
        lx, ly, lz = kl * urx, kl * ury, kl * urz
        acc[0] += lx
        acc[1] += ly
        acc[2] += lz
        t0, t1, t2 = cross(0.0, 0.0, -dh, lx, ly, lz)
        ka = th[_DANG] * sbar
        acc[3] += t0 - ka * wx
        acc[4] += t1 - ka * wy
        acc[5] += t2 - ka * wz
    return uwbx, uwby, uwbz
