"""Circle-segment geometry of the hull's cross-sections (physical mode).

A cross-section of the hull (or of a flooded bay) is a circle of radius ``r``
cut by a straight waterline at height ``y`` above the centre, measured in the
section plane along the upward normal (``docs/physical-mode.md``):

    A(y, r)    = r^2 acos(-y/r) + y sqrt(r^2 - y^2)     area below the line
    ybar(y, r) = -(2/3) (r^2 - y^2)^(3/2) / A           centroid of that area

with ``y`` clipped to ``[-r, r]``. ``dA/dy = 2 sqrt(r^2 - y^2)`` vanishes at
both ends, so ``A`` is C^1 across the surface (no jump in buoyancy or its
slope when a strip leaves the water).

The scalar kernels are compiled for the dynamics; the vectorised wrappers are
for Python callers and tests.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.sim.jit import INLINE_OPTIONS
from hauq_env.sim.rotations import cross
from hauq_env.sim.state import POS0 as _POS

__all__ = [
    "segment_area",
    "segment_centroid",
    "segment_area_into",
    "level_from_area",
    "LEVEL_TABLE_SIZE",
    "axis_point",
    "section_normal",
    "buoyancy_wrench",
    "add_buoyancy",
]

#: Points of the table that inverts ``A(y, r)`` for a bay's inner water level
#: (specification: 2000; maximum level error about 1e-6 r, see the tests).
LEVEL_TABLE_SIZE = 2000
# Normalised table: u = y / r in [-1, 1], a(u) = A(u r, r) / r^2 in [0, pi].
_U_TABLE = np.linspace(-1.0, 1.0, LEVEL_TABLE_SIZE)
_A_TABLE = np.arccos(-_U_TABLE) + _U_TABLE * np.sqrt(np.maximum(1.0 - _U_TABLE**2, 0.0))
_A_TABLE[0], _A_TABLE[-1] = 0.0, math.pi


@njit(**INLINE_OPTIONS)
def segment_area_into(y: float, r: float) -> tuple[float, float, float]:
    """``(A, ybar * A, dA/dy)`` of the section below a waterline at height ``y`` [m].

    ``ybar * A`` (the first moment) is returned instead of ``ybar`` so that it
    stays finite when the section is dry (``A = 0``).
    """
    if y <= -r:
        return 0.0, 0.0, 0.0
    if y >= r:
        return math.pi * r * r, 0.0, 0.0
    h2 = r * r - y * y
    h = math.sqrt(h2)
    area = r * r * math.acos(-y / r) + y * h
    return area, -(2.0 / 3.0) * h2 * h, 2.0 * h


@njit(**INLINE_OPTIONS)
def level_from_area(area: float, r: float) -> float:
    """Waterline height ``y`` [m] at which the section below it has ``area`` [m^2].

    Table inversion of :func:`segment_area_into` (clipped to ``[-r, r]``).
    """
    return r * _table_level(area / (r * r))


@njit(**INLINE_OPTIONS)
def _table_level(a: float) -> float:
    """``np.interp(a, _A_TABLE, _U_TABLE)`` for one value: the same search and the same
    arithmetic, bit for bit (tested), without the per-call allocation and the copies
    of both tables that numba's ``np.interp`` makes for a scalar (~120 ns a call,
    a third of the physical derivative in the air)."""
    xp, fp = _A_TABLE, _U_TABLE
    n = xp.shape[0]
    if math.isnan(a):
        return a
    if a < xp[0]:
        return fp[0]
    if a > xp[n - 1]:
        return fp[n - 1]
    lo, hi = 0, n  # bisection for the last j with xp[j] <= a
    while lo < hi:
        mid = (lo + hi) >> 1
        if a >= xp[mid]:
            lo = mid + 1
        else:
            hi = mid
    j = lo - 1
    if j == n - 1 or xp[j] == a:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    out = slope * (a - xp[j]) + fp[j]
    if math.isnan(out):  # numpy's fallback, kept for equality
        out = slope * (a - xp[j + 1]) + fp[j + 1]
        if math.isnan(out) and fp[j] == fp[j + 1]:
            out = fp[j]
    return out


def segment_area(y: np.ndarray | float, r: float) -> np.ndarray:
    """Area below the waterline ``y`` of a circle of radius ``r`` [m^2] (vectorised)."""
    yc = np.clip(np.asarray(y, dtype=float), -r, r)
    return r * r * np.arccos(-yc / r) + yc * np.sqrt(np.maximum(r * r - yc * yc, 0.0))


def segment_centroid(y: np.ndarray | float, r: float) -> np.ndarray:
    """Height of the centroid of the area below ``y`` above the centre [m] (vectorised).

    0 for a dry section (no area).
    """
    yc = np.clip(np.asarray(y, dtype=float), -r, r)
    area = segment_area(yc, r)
    moment = -(2.0 / 3.0) * np.maximum(r * r - yc * yc, 0.0) ** 1.5
    return np.divide(moment, area, out=np.zeros_like(area), where=area > 0.0)


@njit(**INLINE_OPTIONS)
def axis_point(x: np.ndarray, r: np.ndarray, xb: float, dh: float):
    """World position [m] of the hull-axis point at body x ``xb``, the axis lying ``dh``
    below the body origin (``x``: state, ``r``: R(q))."""
    return (x[_POS] + r[0, 0] * xb - r[0, 2] * dh, x[_POS + 1] + r[1, 0] * xb - r[1, 2] * dh,
            x[_POS + 2] + r[2, 0] * xb - r[2, 2] * dh)


@njit(**INLINE_OPTIONS)
def section_normal(r: np.ndarray, cmin: float):
    """Upward normal of the section plane in the body (y, z) and c_theta."""
    ny, nz = r[2, 1], r[2, 2]
    nn = math.sqrt(ny * ny + nz * nz)
    if nn > 1e-12:
        ny, nz = ny / nn, nz / nn
    else:
        ny, nz = 0.0, 1.0
    return ny, nz, max(nn, cmin)


@njit(**INLINE_OPTIONS)
def buoyancy_wrench(fb: float, area: float, moment: float, px: float, pz: float, ny: float,
                    nz: float, e3x: float, e3y: float, e3z: float):
    """Body force and moment about O of ``fb area`` up (world) acting at the centroid
    ``(px, 0, pz) + (moment / area) n`` of a submerged section (``fb = rho g dx``)."""
    t0, t1, t2 = cross(px, 0.0, pz, e3x, e3y, e3z)
    u0, u1, u2 = cross(0.0, ny, nz, e3x, e3y, e3z)
    return (fb * area * e3x, fb * area * e3y, fb * area * e3z, fb * (area * t0 + moment * u0),
            fb * (area * t1 + moment * u1), fb * (area * t2 + moment * u2))


@njit(**INLINE_OPTIONS)
def add_buoyancy(acc: np.ndarray, fb: float, area: float, moment: float, px: float,
                 pz: float, ny: float, nz: float, e3x: float, e3y: float, e3z: float) -> None:
    """Add :func:`buoyancy_wrench` to the body wrench accumulator ``acc`` (6)."""
    b0, b1, b2, b3, b4, b5 = buoyancy_wrench(fb, area, moment, px, pz, ny, nz, e3x, e3y, e3z)
    acc[0] += b0
    acc[1] += b1
    acc[2] += b2
    acc[3] += b3
    acc[4] += b4
    acc[5] += b5
