"""The env's whole control step as one compiled call per model.

Calling compiled code from Python has a fixed cost per call and per returned array (about
0.3 µs each; docs/performance.md), which made the single env's step several times its
physics. This module compiles one kernel per model that does everything a step does, env by
env: the next row of noise, rotor forces from actions, the true disturbance (for ``info``),
the RK4 sub-steps, the model's between-step update, the repair of a non-finite state, the
observation, reward and termination, and the sensor noise. It is built from the per-env
loop bodies of the batched functions (:class:`~hauq_env.sim.model.StepKernels` and the
task's ``*_into`` helpers), so it gives the same bits as calling those one by one.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numba import njit, prange

from hauq_env.envs.task import _N_TERMS, OBS_DIM, evaluate_into, repair_into
from hauq_env.sim.jit import JIT_OPTIONS, borrowed, rebind
from hauq_env.sim.mixer import action_to_force
from hauq_env.sim.model import PhysicsModel

__all__ = ["step_kernel", "action_to_force_kernel", "NOISE_BLOCK"]

#: Control steps of noise drawn at once per env (see ``TakeoffSimulation.step``).
NOISE_BLOCK = 64

#: :func:`hauq_env.sim.mixer.action_to_force` compiled (the same arithmetic).
action_to_force_kernel = njit(**JIT_OPTIONS)(action_to_force)

# Replaced per model by ``rebind`` (see step_kernel).
_advance_into: Callable = None  # type: ignore[assignment]
_disturbance_into: Callable = None  # type: ignore[assignment]
_after_step_into: Callable = None  # type: ignore[assignment]
_sense_into: Callable = None  # type: ignore[assignment]
SCRATCH_DIM = 0


def _step(t: np.ndarray, x: np.ndarray, action: np.ndarray, theta: np.ndarray,
          blocks: np.ndarray, pos: np.ndarray, h: float, n_sub: int, dt: float,
          max_force: float, target: np.ndarray, prev_action: np.ndarray, reward_w: np.ndarray,
          limits: np.ndarray, obs_high: np.ndarray, with_disturbance: bool) -> tuple:
    """One control step of every env.

    Args:
        t: ``(n,)`` times [s]. x: ``(n, state_dim)`` states (not modified).
        action: ``(n, 4)`` clipped actions. theta: ``(n, param_dim)``.
        blocks: ``(n, NOISE_BLOCK, noise_dim)`` noise blocks; pos: ``(n,)`` int64 their
            next rows (advanced in place; a used-up block gives its last row).
        h: sub-step [s]. n_sub: sub-steps. dt: control period [s].
        max_force: rotor force at action 1 [N]. target: ``(n, 3)`` [m].
        prev_action: ``(n, 4)``. reward_w, limits, obs_high: the task's vectors.
        with_disturbance: compute the true lumped disturbance.

    Returns:
        ``(t_end, x_new, obs, reward, terms, code, euler, forces, dist)``; ``dist`` is
        ``(n, 6)``, or ``(0, 6)`` without the disturbance.
    """
    n, d = x.shape
    noise_dim = blocks.shape[2]
    t_end = np.empty(n)
    new = np.empty((n, d))
    obs = np.empty((n, OBS_DIM), dtype=np.float32)
    reward = np.empty(n)
    terms = np.zeros((n, _N_TERMS))
    code = np.zeros(n, dtype=np.int64)
    euler = np.empty((n, 3))
    forces = action_to_force_kernel(action, max_force)
    noise = np.empty((n, noise_dim))
    dist = np.empty((n if with_disturbance else 0, 6))
    # Work arrays allocated once for the batch (per env: the loop may run in parallel).
    stages = np.empty((n, 5, d))
    r = np.empty((n, 3, 3))
    wr = np.empty((n, 4))
    scratch = np.empty((n, SCRATCH_DIM))
    for i in prange(n):
        # borrowed rows: the kernels' views of them are not reference counted (an atomic
        # counter shared by the threads otherwise; see hauq_env.sim.jit.borrowed)
        th = borrowed(theta[i])
        nz = borrowed(noise[i])
        row = min(pos[i], NOISE_BLOCK - 1)
        for j in range(noise_dim):
            nz[j] = blocks[i, row, j]
        pos[i] += 1
        f = borrowed(forces[i])
        st, ri = borrowed(stages[i]), borrowed(r[i])
        wri, sc = borrowed(wr[i]), borrowed(scratch[i])
        x0 = borrowed(x[i])
        if with_disturbance:
            _disturbance_into(t[i], x0, f, th, nz, ri, wri, sc, st[0], borrowed(dist[i]))
        xi = borrowed(new[i])
        for j in range(d):
            xi[j] = x0[j]
        _advance_into(t[i], xi, f, th, nz, h, n_sub, st, ri, wri, sc)
        t_end[i] = t[i] + dt
        model_code = _after_step_into(t_end[i], xi, th, nz, dt, ri)
        prior = repair_into(xi, x0)
        if prior != 0 and with_disturbance:
            # The state blew up within this step: what overflowed in the disturbance at its
            # start is reported as +-1e30 (inf) or 0 (NaN), so no NaN reaches a caller.
            for k in range(6):
                v = dist[i, k]
                dist[i, k] = 0.0 if v != v else (
                    1e30 if v == math.inf else (-1e30 if v == -math.inf else v))
        oi = borrowed(obs[i])
        reward[i], code[i] = evaluate_into(
            xi, borrowed(target[i]), borrowed(action[i]), borrowed(prev_action[i]), reward_w,
            limits, obs_high, prior, model_code, ri, oi, borrowed(terms[i]),
            borrowed(euler[i]))
        _sense_into(oi, th, nz, obs_high, ri)
    return t_end, new, obs, reward, terms, code, euler, forces, dist


_COMPILED: dict[tuple[str, bool], Callable] = {}


def step_kernel(model: PhysicsModel, parallel: bool) -> Callable:
    """The fused step of ``model`` (see :func:`_step`), serial or on numba's thread pool
    (the same bits either way); compiled once per model and kind."""
    key = (model.name, parallel)
    if key not in _COMPILED:
        k = model.step_kernels
        name = f"{model.name}_step{'_parallel' if parallel else ''}"
        code = rebind(_step, name, None, _advance_into=k.advance_into,
                      _disturbance_into=k.disturbance_into,
                      _after_step_into=k.after_step_into, _sense_into=k.sense_into,
                      SCRATCH_DIM=k.scratch_dim)
        _COMPILED[key] = njit(parallel=parallel, **JIT_OPTIONS)(code)
    return _COMPILED[key]
