"""The one integrator: fixed-step classical RK4 over batched envs, compiled per model.

A physics model supplies a per-env derivative kernel
``derivative_into(t, x, forces, th, nz, r, wr, scratch, dx)`` (numba-compiled), the
length of its scratch row and optionally a kernel ``begin_step_into(t, x, th, scratch)``
run once per env before each call's sub-steps (the physical mode prepares its
linearised waves there); :func:`compile_integrators` compiles this module's RK4 code
against them (serial and threaded) plus the batched derivative, whose scratch row is
zeroed. Forces and noise are held over each call (zero-order hold); the quaternion is
renormalised after every sub-step.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

from hauq_env.sim.jit import INLINE_OPTIONS, JIT_OPTIONS, borrowed, rebind
from hauq_env.sim.state import QUAT0

__all__ = ["Integrators", "compile_integrators"]

# Replaced per model by ``rebind`` (see compile_integrators).
_derivative_into: Callable = None  # type: ignore[assignment]
_rk4_into: Callable = None  # type: ignore[assignment]
_begin_step_into: Callable = None  # type: ignore[assignment]
_advance_into: Callable = None  # type: ignore[assignment]
SCRATCH_DIM = 0

@njit(**INLINE_OPTIONS)
def _no_begin_step(t: float, x: np.ndarray, th: np.ndarray, scratch: np.ndarray) -> None:
    """The default per-call preparation: none."""


def _rk4_step(
    t: float,
    x: np.ndarray,
    forces: np.ndarray,
    th: np.ndarray,
    nz: np.ndarray,
    h: float,
    k1: np.ndarray,
    k2: np.ndarray,
    k3: np.ndarray,
    k4: np.ndarray,
    tmp: np.ndarray,
    r: np.ndarray,
    wr: np.ndarray,
    dist: np.ndarray,
) -> None:
    """One classical RK4 step of one env in place, quaternion renormalised."""
    n = x.shape[0]
    _derivative_into(t, x, forces, th, nz, r, wr, dist, k1)
    for j in range(n):
        tmp[j] = x[j] + 0.5 * h * k1[j]
    _derivative_into(t + 0.5 * h, tmp, forces, th, nz, r, wr, dist, k2)
    for j in range(n):
        tmp[j] = x[j] + 0.5 * h * k2[j]
    _derivative_into(t + 0.5 * h, tmp, forces, th, nz, r, wr, dist, k3)
    for j in range(n):
        tmp[j] = x[j] + h * k3[j]
    _derivative_into(t + h, tmp, forces, th, nz, r, wr, dist, k4)
    for j in range(n):
        x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
    qn = 0.0
    for j in range(QUAT0, QUAT0 + 4):
        qn += x[j] * x[j]
    qn = math.sqrt(qn)
    if qn > 0.0:
        for j in range(QUAT0, QUAT0 + 4):
            x[j] /= qn


def _integrate(
    t: np.ndarray,
    x: np.ndarray,
    forces: np.ndarray,
    theta: np.ndarray,
    noise: np.ndarray,
    h: float,
    n_steps: int,
) -> np.ndarray:
    """``n_steps`` RK4 sub-steps of size ``h`` with forces and noise held (ZOH).

    Args:
        t: ``(n,)`` start times [s].
        x: ``(n, state_dim)`` start states (not modified).
        forces: ``(n, 4)`` rotor forces [N].
        theta: ``(n, param_dim)`` model parameters.
        noise: ``(n, noise_dim)`` standard normal draws.
        h: sub-step [s].
        n_steps: number of sub-steps.

    Returns:
        ``(n, state_dim)`` states at ``t + n_steps h``.
    """
    n, d = x.shape
    out = x.copy()
    # Work arrays allocated once for the batch.
    stages = np.empty((n, 5, d))
    r = np.empty((n, 3, 3))
    wr = np.empty((n, 4))
    dist = np.empty((n, SCRATCH_DIM))
    for i in range(n):
        _advance_into(t[i], out[i], forces[i], theta[i], noise[i], h, n_steps, stages[i], r[i],
                      wr[i], dist[i])
    return out


def _advance(t: float, x: np.ndarray, forces: np.ndarray, th: np.ndarray, nz: np.ndarray,
             h: float, n_steps: int, st: np.ndarray, r: np.ndarray, wr: np.ndarray,
             sc: np.ndarray) -> None:
    """One env's ``n_steps`` RK4 sub-steps in place, after its per-call preparation
    (``st``: (5, state_dim), ``r``: (3, 3), ``wr``: (4,), ``sc``: (SCRATCH_DIM,) scratch).

    The sub-steps work on borrowed views of the rows (no reference counting: the
    derivative's many views of them cost half its time otherwise, see
    :func:`~hauq_env.sim.jit.borrowed`)."""
    x, forces, th, nz = borrowed(x), borrowed(forces), borrowed(th), borrowed(nz)
    st, r, wr, sc = borrowed(st), borrowed(r), borrowed(wr), borrowed(sc)
    _begin_step_into(t, x, th, sc)
    for s in range(n_steps):
        _rk4_into(t + s * h, x, forces, th, nz, h, st[0], st[1], st[2], st[3], st[4], r, wr,
                  sc)


def _state_derivative(
    t: np.ndarray, x: np.ndarray, forces: np.ndarray, theta: np.ndarray, noise: np.ndarray
) -> np.ndarray:
    """Time derivative of the state.

    Args:
        t: ``(n,)`` time since the episode start [s].
        x: ``(n, state_dim)`` states.
        forces: ``(n, 4)`` rotor forces [N].
        theta: ``(n, param_dim)`` model parameters.
        noise: ``(n, noise_dim)`` standard normal draws held over the step.

    Returns:
        ``(n, state_dim)`` derivatives.
    """
    n = x.shape[0]
    dx = np.empty_like(x)
    r = np.empty((3, 3))
    wr = np.empty(4)
    dist = np.zeros(SCRATCH_DIM)  # zero: a model's plain evaluation (no per-step state)
    for i in range(n):
        _derivative_into(t[i], x[i], forces[i], theta[i], noise[i], r, wr, dist, dx[i])
    return dx


@dataclass(frozen=True)
class Integrators:
    """The compiled kernels of one model.

    Attributes:
        advance_into: ``(t, x, forces, th, nz, h, n_steps, st, r, wr, sc)``, one env's
            preparation and sub-steps of an ``integrate`` call, in place (inlined).
        integrate: ``(t, x, forces, theta, noise, h, n_steps) -> x`` (serial).
        state_derivative: ``(t, x, forces, theta, noise) -> dx``, batched.
    """

    advance_into: Callable
    integrate: Callable
    state_derivative: Callable


def compile_integrators(derivative_into: Callable, scratch_dim: int, filename: str,
                        prefix: str = "", begin_step_into: Callable = _no_begin_step
                        ) -> Integrators:
    """This module's RK4 code compiled against one model's derivative.

    Args:
        derivative_into: the model's per-env derivative kernel (numba-compiled).
        scratch_dim: length of the scratch row the derivative needs.
        filename: the model module's ``__file__`` (names the cache entries).
        prefix: prefix of the compiled functions' names (unique per model).
        begin_step_into: ``(t, x, th, scratch)``, run once per env at the start of each
            ``integrate`` call, before its sub-steps (numba-compiled).
    """
    rk4 = njit(**INLINE_OPTIONS)(rebind(_rk4_step, f"{prefix}rk4_into", filename,
                                        _derivative_into=derivative_into))
    advance = njit(**INLINE_OPTIONS)(rebind(_advance, f"{prefix}advance_into", filename,
                                            _rk4_into=rk4, _begin_step_into=begin_step_into))
    loop = {"_advance_into": advance, "SCRATCH_DIM": scratch_dim}
    return Integrators(
        advance_into=advance,
        integrate=njit(**JIT_OPTIONS)(rebind(_integrate, f"{prefix}integrate", filename,
                                             **loop)),
        state_derivative=njit(**JIT_OPTIONS)(rebind(
            _state_derivative, f"{prefix}state_derivative", filename,
            _derivative_into=derivative_into, SCRATCH_DIM=scratch_dim)),
    )
