"""Wind: Dryden turbulence (MIL-F-8785C, low altitude) and the 1-cosine gust.

Dryden scale lengths and intensities, altitude ``h`` in feet (clamped to
``h >= 10 ft``, the model's lower validity limit)::

    L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2
    sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4

(not MIL-HDBK-1797's halved lengths). Each axis is the exact discretisation of
a first-order Dryden filter, an AR(1) process whose stationary variance is
``sigma^2`` for any step ``T``::

    x_{k+1} = a x_k + sigma sqrt(1 - a^2) n_k,   a = exp(-V T / L),  n_k ~ N(0, 1)

with ``V = max(|U_mean - v_xy|, 1 m/s)`` (frozen turbulence needs an airspeed; at
hover it would otherwise stop).

The 1-cosine discrete gust (pulse form, returning to zero)::

    v(t) = (V_m / 2) (1 - cos(2 pi (t - t0) / T_g))  on [t0, t0 + T_g], else 0
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.sim.jit import INLINE_OPTIONS

__all__ = [
    "KNOT",
    "FOOT",
    "DRYDEN_MIN_AIRSPEED",
    "W20",
    "dryden_parameters",
    "dryden_coefficient",
    "dryden_step",
    "one_minus_cosine",
    "one_minus_cosine_step",
]

KNOT = 0.514444  # m/s
FOOT = 0.3048  # m
#: Lower clamp of the airspeed of the frozen-turbulence hypothesis [m/s].
DRYDEN_MIN_AIRSPEED = 1.0
#: W20 of light / moderate / severe turbulence [m/s] (15 / 30 / 45 kt).
W20 = {"light": 15.0 * KNOT, "moderate": 30.0 * KNOT, "severe": 45.0 * KNOT}


def dryden_parameters(w20: float, altitude: float) -> tuple[np.ndarray, np.ndarray]:
    """Intensities and scale lengths of the three axes (u along the mean wind, v, w).

    Args:
        w20: wind speed at 20 ft [m/s] (light 7.7, moderate 15.4, severe 23.2).
        altitude: height above the surface [m] (clamped to 10 ft).

    Returns:
        ``(sigma, length)``, each ``(3,)``: [m/s] and [m].
    """
    h = max(altitude / FOOT, 10.0)
    base = 0.177 + 0.000823 * h
    sigma_w = 0.1 * w20
    sigma_u = sigma_w / base**0.4
    l_u = h / base**1.2 * FOOT
    return (np.array([sigma_u, sigma_u, sigma_w]),
            np.array([l_u, l_u, h * FOOT]))


@njit(**INLINE_OPTIONS)
def dryden_coefficient(airspeed: float, dt: float, length: float) -> float:
    """``a = exp(-V T / L)`` with ``V`` clamped to ``DRYDEN_MIN_AIRSPEED``."""
    return math.exp(-max(airspeed, DRYDEN_MIN_AIRSPEED) * dt / length)


@njit(**INLINE_OPTIONS)
def dryden_step(x: float, a: float, sigma: float, n: float) -> float:
    """One exact AR(1) step of a Dryden axis (``n`` a standard normal draw)."""
    return a * x + sigma * math.sqrt(max(1.0 - a * a, 0.0)) * n


@njit(**INLINE_OPTIONS)
def one_minus_cosine(t: float, start: float, duration: float, peak: float) -> float:
    """The 1-cosine pulse at time ``t`` [same unit as ``peak``]."""
    tau = t - start
    if peak == 0.0 or tau < 0.0 or tau > duration:
        return 0.0
    return 0.5 * peak * (1.0 - math.cos(2.0 * math.pi * tau / duration))


@njit(**INLINE_OPTIONS)
def one_minus_cosine_step(t: float, start: float, rise: float, peak: float) -> float:
    """The 1-cosine gust in its step form (MIL-F-8785C discrete gust): rises as
    ``(peak / 2) (1 - cos(pi (t - start) / rise))`` over ``rise`` and holds ``peak``."""
    tau = t - start
    if peak == 0.0 or tau < 0.0:
        return 0.0
    if tau >= rise:
        return peak
    return 0.5 * peak * (1.0 - math.cos(math.pi * tau / rise))
