"""The rotors of the physical mode: first-order lag (separate up and down time constants),
thrust lost smoothly when a rotor dips into the water, the optional water (ground) effect,
and the test of a rotor under the surface that ends an episode when it lasts."""

from __future__ import annotations

import numpy as np
from numba import njit

from hauq_env.sim.jit import INLINE_OPTIONS
from hauq_env.sim.mixer import ROTOR_POSITIONS, wrench_into
from hauq_env.sim.physical.layout import PARAMS, ROTORS
from hauq_env.sim.physical.wave_cache import ROTOR_POINT, point_elevation
from hauq_env.sim.physical.waves import wave_elevation_at
from hauq_env.sim.state import POS0 as _POS

__all__ = ["rotor_thrust_factor", "rotors_into", "rotor_under_water"]

_ARM, _KAPPA, _HR = (PARAMS.offset(k) for k in ("arm_length", "yaw_coefficient",
                                                "rotor_height"))
_TAU_UP, _TAU_DN, _DELTA, _KW, _RP = (PARAMS.offset(k) for k in (
    "motor_tau_up", "motor_tau_down", "immersion_band", "water_effect", "rotor_radius"))
_CREST, _NW, _WAVES = (PARAMS.offset(k) for k in ("crest_bound", "n_waves", "waves"))
_ROT = ROTORS.start


@njit(**INLINE_OPTIONS)
def rotor_thrust_factor(th: np.ndarray, t: float, x: np.ndarray, r: np.ndarray, i: int,
                        lw: np.ndarray) -> float:
    """Thrust factor of rotor ``i``: immersion loss (smoothstep over 2 delta) times the
    optional water (ground) effect (``lw``: the linearised waves)."""
    lx, ly = ROTOR_POSITIONS[i, 0] * th[_ARM], ROTOR_POSITIONS[i, 1] * th[_ARM]
    hr = th[_HR]
    wx = x[_POS] + r[0, 0] * lx + r[0, 1] * ly + r[0, 2] * hr
    wy = x[_POS + 1] + r[1, 0] * lx + r[1, 1] * ly + r[1, 2] * hr
    wz = x[_POS + 2] + r[2, 0] * lx + r[2, 1] * ly + r[2, 2] * hr
    delta = th[_DELTA]
    eta = 0.0
    if wz < th[_CREST] + delta:
        eta = point_elevation(th, lw, ROTOR_POINT + i, t, wx, wy)
    u = min(max((eta - wz + delta) / (2.0 * delta), 0.0), 1.0)
    factor = 1.0 - u * u * (3.0 - 2.0 * u)
    if th[_KW] > 0.0:
        height = max(wz - eta, 0.5 * th[_RP])
        q = th[_RP] / (4.0 * height)
        factor /= 1.0 - th[_KW] * q * q
    return factor


@njit(**INLINE_OPTIONS)
def rotors_into(t: float, x: np.ndarray, th: np.ndarray, r: np.ndarray, forces: np.ndarray,
                wr: np.ndarray, lw: np.ndarray, dx: np.ndarray) -> None:
    """The rotors' lag derivative into ``dx`` and their wrench into ``wr``: collective
    thrust along b3 [N] and body torques [N m] of the lagged forces after immersion loss.

    Args:
        forces: ``(4,)`` commanded rotor forces [N] (the lag acts on them).
        wr: ``(4,)`` output (scratch as well).
        lw: the linearised waves (:mod:`~hauq_env.sim.physical.wave_cache`).
    """
    for i in range(4):
        fi = x[_ROT + i]
        tau = th[_TAU_UP] if forces[i] > fi else th[_TAU_DN]
        dx[_ROT + i] = (forces[i] - fi) / tau
        wr[i] = fi * rotor_thrust_factor(th, t, x, r, i, lw)
    wrench_into(wr, th[_ARM], th[_KAPPA], wr)


@njit(**INLINE_OPTIONS)
def rotor_under_water(th: np.ndarray, t: float, xi: np.ndarray, r: np.ndarray) -> bool:
    """Whether any rotor hub is below the local water surface (``r``: R(q))."""
    under = False
    for j in range(4):
        lx, ly = ROTOR_POSITIONS[j, 0] * th[_ARM], ROTOR_POSITIONS[j, 1] * th[_ARM]
        hr = th[_HR]
        wz = xi[_POS + 2] + r[2, 0] * lx + r[2, 1] * ly + r[2, 2] * hr
        if wz < th[_CREST]:
            wxp = xi[_POS] + r[0, 0] * lx + r[0, 1] * ly + r[0, 2] * hr
            wyp = xi[_POS + 1] + r[1, 0] * lx + r[1, 1] * ly + r[1, 2] * hr
            if wz < wave_elevation_at(th, _WAVES, int(th[_NW]), t, wxp, wyp):
                under = True
    return under
