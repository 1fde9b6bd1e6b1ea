"""The two free-flooding bays: their water's mass, centre and inertia, its buoyancy below
the outside waterline, and Torricelli drainage (or refilling) through each bay's holes.

The water is dead weight only above the outside waterline; it moves the centre of mass and
adds to the inertia about O. See ``docs/physical-mode.md``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.sim.jit import INLINE_OPTIONS
from hauq_env.sim.physical.hull import (
    add_buoyancy,
    axis_point,
    level_from_area,
    segment_area_into,
)
from hauq_env.sim.physical.layout import BAYS, PARAMS
from hauq_env.sim.physical.wave_cache import BAY_POINT, point_elevation

__all__ = ["FULL_TAPER", "bay_state", "mass_into", "bays_into"]

_M, _J, _RHO, _DH = (PARAMS.offset(k) for k in ("dry_mass", "inertia", "water_density",
                                                  "axis_depth"))
_RI, _LB, _XB = (PARAMS.offset(k) for k in ("bay_radius", "bay_length", "bay_center"))
_CD, _AH, _EPS = (PARAMS.offset(k) for k in ("discharge_coefficient", "hole_area",
                                             "drain_smoothing"))
_BAY = BAYS.start

#: Fraction of a bay's volume over which inflow tapers to zero as it fills.
FULL_TAPER = 1e-3


@njit(**INLINE_OPTIONS)
def bay_state(th: np.ndarray, volume: float, k: int):
    """Water mass [kg], its position in the body (3) and inner level of bay ``k``."""
    ri, lb = th[_RI], th[_LB]
    vb = math.pi * ri * ri * lb
    v = min(max(volume, 0.0), vb)
    y_in = level_from_area(v / lb, ri)
    area, moment, _ = segment_area_into(y_in, ri)
    ybar = moment / area if area > 0.0 else -ri
    xk = th[_XB] if k == 0 else -th[_XB]
    # The water's centroid is body-fixed below the bay axis: the mass matrix does not
    # depend on the attitude, so energy is conserved with forces off.
    return th[_RHO] * v, xk, 0.0, -th[_DH] + ybar, y_in


@njit(**INLINE_OPTIONS)
def mass_into(th: np.ndarray, x: np.ndarray, r: np.ndarray, out: np.ndarray) -> None:
    """Mass properties about ``O``: ``out[0]`` m, ``out[1:4]`` c, ``out[4:13]`` J_O,
    ``out[13:15]`` inner levels of the bays."""
    m = th[_M]
    sx = sy = sz = 0.0
    for a in range(9):
        out[4 + a] = th[_J + a]
    for k in range(2):
        mk, rx, ry, rz, y_in = bay_state(th, x[_BAY + k], k)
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
def bays_into(t: float, x: np.ndarray, th: np.ndarray, r: np.ndarray, rho: float, g: float,
              ny: float, nz: float, cth: float, y_in0: float, y_in1: float, wet: bool,
              lw: np.ndarray, acc: np.ndarray, dx: np.ndarray) -> None:
    """Add the bays' buoyancy to ``acc`` (body wrench about O) and write their volume
    rates into ``dx`` (outflow negative) [m^3/s].

    Args:
        y_in0, y_in1: inner water levels of the bays (from :func:`mass_into`).
        wet: whether the hull can touch the water (else the outside water is far below).
        lw: the linearised waves (:func:`~hauq_env.sim.physical.wave_cache.point_elevation`).
    """
    e3x, e3y, e3z = r[2, 0], r[2, 1], r[2, 2]
    ri, dh = th[_RI], th[_DH]
    for k in range(2):
        xk = th[_XB] if k == 0 else -th[_XB]
        y_in = y_in0 if k == 0 else y_in1
        y_ext = -2.0 * ri
        if wet:
            bwx, bwy, bwz = axis_point(x, r, xk, dh)
            eta = point_elevation(th, lw, BAY_POINT + k, t, bwx, bwy)
            y_ext = (eta - bwz) / cth
        ab, m1b, _ = segment_area_into(min(y_in, y_ext), ri)
        add_buoyancy(acc, rho * g * th[_LB], ab, m1b, xk, -dh, ny, nz, e3x, e3y, e3z)
        head = cth * (y_in - max(y_ext, -ri))
        eps = th[_EPS]
        q = th[_CD] * th[_AH + k] * math.sqrt(2.0 * g) * head / (head * head + eps * eps) ** 0.25
        vol = x[_BAY + k]
        vmax = math.pi * ri * ri * th[_LB]
        if q > 0.0 and vol <= 0.0:
            q = 0.0
        elif q < 0.0:
            # inflow stops as the bay fills (linear taper over its last 0.1 %)
            q *= min(max((vmax - vol) / (FULL_TAPER * vmax), 0.0), 1.0)
        dx[_BAY + k] = -q

