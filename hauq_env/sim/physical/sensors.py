"""Sensor noise of the physical mode, on the observation only (the physics never sees
it): white Gaussian noise on position error, velocity and body rates, and a body-frame
rotation error of the observed rotation matrix."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.sim.jit import INLINE_OPTIONS, JIT_OPTIONS
from hauq_env.sim.physical.layout import PARAMS

__all__ = ["sense", "sense_into"]

_SENS = PARAMS.offset("sensor_std")


@njit(**JIT_OPTIONS)
def sense(obs: np.ndarray, theta: np.ndarray, noise: np.ndarray, high: np.ndarray) -> None:
    """Sensor noise on observations in place (white, Gaussian, per step).

    Position error, velocity and body rates get additive noise of standard
    deviation ``sensor_std[0, 1, 3]``; the attitude is rotated by ``Exp(S(d))``,
    ``d ~ N(0, sensor_std[2]^2 I)`` (right-multiplied: a body-frame error). The
    noisy observation is clipped to the observation space ``[-high, high]``.
    """
    rm = np.empty((3, 3))
    for i in range(obs.shape[0]):
        sense_into(obs[i], theta[i], noise[i], high, rm)


@njit(**INLINE_OPTIONS)
def sense_into(obs: np.ndarray, th: np.ndarray, nz: np.ndarray, high: np.ndarray,
               rm: np.ndarray) -> None:
    """:func:`sense` of one observation ``(OBS_DIM,)`` in place; ``rm`` (3, 3) scratch."""
    sp, sv, sa, sr = th[_SENS], th[_SENS + 1], th[_SENS + 2], th[_SENS + 3]
    if sp == 0.0 and sv == 0.0 and sa == 0.0 and sr == 0.0:
        return
    for k in range(3):
        obs[k] += sp * nz[3 + k]
        obs[3 + k] += sv * nz[6 + k]
        obs[15 + k] += sr * nz[12 + k]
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
                rm[a, b] = obs[6 + 3 * a + b]
        for a in range(3):
            for b in range(3):
                obs[6 + 3 * a + b] = (rm[a, 0] * e[0, b] + rm[a, 1] * e[1, b]
                                      + rm[a, 2] * e[2, b])
    for j in range(obs.shape[0]):
        obs[j] = min(high[j], max(-high[j], obs[j]))
