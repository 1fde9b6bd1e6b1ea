"""The waves linearised over one control step: when to record, when to reuse.

With ``HullParams.linearized_waves`` (the default) and a sea with components, the
integrator calls :func:`begin_step_into` once per env and control step. The first
derivative evaluation that needs the waves at the hull's strips (or at a bay or rotor
point) records a first-order expansion there (:mod:`~hauq_env.sim.physical.waves`);
every later RK4 stage of the step evaluates that record instead of summing the
components again. Any other caller of the derivative (the batched derivative, the
disturbance for ``info``, the mass matrix, the tests) leaves the mode at 0 in a zeroed
scratch row and gets the full evaluation.

The record is taken at the state where it is first needed, normally the step's first
stage; a hull that touches the water only later in the step records there.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hauq_env.sim.jit import INLINE_OPTIONS
from hauq_env.sim.physical.layout import LINEARIZED_WAVES, MAX_LINEARIZED_STRIPS, PARAMS
from hauq_env.sim.physical.waves import (
    ELEVATION_COLUMNS,
    EXPANSION_COLUMNS,
    elevation_expansion_into,
    expanded_elevation,
    wave_elevation_at,
)

__all__ = ["BAY_POINT", "ROTOR_POINT", "begin_step_into", "full_evaluation_into", "linearized",
           "strips_recorded", "mark_strips_recorded", "strip_record", "point_elevation"]

_NW, _WAVES, _NS, _LIN = (PARAMS.offset(k) for k in ("n_waves", "waves", "n_strips",
                                                      "linearized_waves"))
_MODE, _SREC, _PREC, _STRIPS, _POINTS = (LINEARIZED_WAVES.offset(k) for k in (
    "mode", "strips_recorded", "points_recorded", "strips", "points"))
_N_POINTS = LINEARIZED_WAVES["points_recorded"].stop - _PREC

#: Point slots: bay ``k`` is ``BAY_POINT + k``, rotor ``i`` is ``ROTOR_POINT + i``.
BAY_POINT, ROTOR_POINT = 0, 2


@njit(**INLINE_OPTIONS)
def begin_step_into(t: float, x: np.ndarray, th: np.ndarray, lw: np.ndarray) -> None:
    """Start a control step: linearise if the parameters ask for it and there are waves,
    with no record taken yet (``lw``: the scratch row's linearised-waves block)."""
    on = th[_LIN] > 0.0 and th[_NW] > 0.0 and th[_NS] <= MAX_LINEARIZED_STRIPS
    lw[_MODE] = 1.0 if on else 0.0
    lw[_SREC] = 0.0
    for k in range(_N_POINTS):
        lw[_PREC + k] = 0.0


@njit(**INLINE_OPTIONS)
def full_evaluation_into(lw: np.ndarray) -> None:
    """Make the evaluations that read ``lw`` sum the waves in full (no linearisation), as
    a zeroed block does."""
    lw[_MODE] = 0.0


@njit(**INLINE_OPTIONS)
def linearized(lw: np.ndarray) -> bool:
    """Whether this evaluation belongs to a linearised control step."""
    return lw[_MODE] == 1.0


@njit(**INLINE_OPTIONS)
def strips_recorded(lw: np.ndarray) -> bool:
    """Whether the strips' records of this step exist (else this evaluation takes them)."""
    return lw[_SREC] == 1.0


@njit(**INLINE_OPTIONS)
def mark_strips_recorded(lw: np.ndarray) -> None:
    """Note that the strips' records of this step are taken."""
    lw[_SREC] = 1.0


@njit(**INLINE_OPTIONS)
def strip_record(j: int) -> int:
    """Offset in ``lw`` of the record of strip ``j`` (``EXPANSION_COLUMNS`` numbers)."""
    return _STRIPS + EXPANSION_COLUMNS * j


@njit(**INLINE_OPTIONS)
def point_elevation(th: np.ndarray, lw: np.ndarray, slot: int, t: float, px: float,
                    py: float) -> float:
    """Surface elevation [m] at a bay or rotor point: linearised in a linearised step
    (recorded on first use), in full otherwise."""
    n = int(th[_NW])
    if lw[_MODE] != 1.0:
        return wave_elevation_at(th, _WAVES, n, t, px, py)
    rec = _POINTS + ELEVATION_COLUMNS * slot
    if lw[_PREC + slot] != 1.0:
        elevation_expansion_into(th, _WAVES, n, t, px, py, lw, rec)
        lw[_PREC + slot] = 1.0
    return expanded_elevation(lw, rec, t, px, py)
