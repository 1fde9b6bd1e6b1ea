"""The take-off task: observation, reward and termination from the physics state.

dm_control's split: :mod:`hauq_env.sim.paper` is the physics, this module is the
task, the env owns time and sub-stepping. One compiled kernel,
:func:`evaluate`, computes everything a step needs for a batch of envs.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from numba import njit

from hauq_env.params import RewardParams, TerminationParams
from hauq_env.sim.jit import INLINE_OPTIONS, JIT_OPTIONS
from hauq_env.sim.layout import Layout
from hauq_env.sim.rotations import euler_from_quat_into, rotmat_into
from hauq_env.sim.state import POS0 as _POS
from hauq_env.sim.state import QUAT0 as _QUAT
from hauq_env.sim.state import RATE0 as _RATE
from hauq_env.sim.state import VEL0 as _VEL
from hauq_env.sim.termination import (
    NON_FINITE,
    OUT_OF_BOUNDS,
    OVERSPEED,
    TERMINATION_REASONS,
    TILT,
    TOO_DEEP,
)

__all__ = [
    "OBSERVATION",
    "OBS_DIM",
    "OBS_POS_ERROR",
    "OBS_VEL",
    "OBS_ROTMAT",
    "OBS_RATE",
    "OBS_PREV_ACTION",
    "REWARD_TERMS",
    "REWARD_WEIGHTS",
    "LIMITS",
    "TERMINATION_REASONS",
    "reward_vector",
    "limit_vector",
    "repair_into",
    "evaluate_into",
    "evaluate",
    "observe",
    "observation_high",
]

#: Observation layout (float32): position error p - p_target [m] (world),
#: velocity [m/s] (world), rotation matrix body->world (row-major, 9),
#: body rates [rad/s], previous (clipped) action [-1, 1].
OBSERVATION = Layout(("position_error", 3), ("velocity", 3), ("rotation_matrix", 9),
                     ("body_rates", 3), ("previous_action", 4))
OBS_POS_ERROR, OBS_VEL, OBS_ROTMAT, OBS_RATE, OBS_PREV_ACTION = (
    OBSERVATION[k] for k in OBSERVATION)
_O_POS, _O_VEL, _O_ROT, _O_RATE, _O_ACT = (OBSERVATION.offset(k) for k in OBSERVATION)
OBS_DIM = OBSERVATION.size

#: Names of the reward terms, in the column order of ``evaluate``'s ``terms``.
REWARD_TERMS = ("position", "precision", "alive", "tilt", "rate", "action_change", "crash")
_TERMS = Layout(*((k, 1) for k in REWARD_TERMS))
_T_POS, _T_PREC, _T_ALIVE, _T_TILT, _T_RATE, _T_ACT, _T_CRASH = (
    _TERMS.offset(k) for k in REWARD_TERMS)
_N_TERMS = _TERMS.size

#: The weight vector the kernel reads, laid out from :class:`RewardParams`' own fields
#: (so the kernel reads each weight by name, whatever the field order).
REWARD_WEIGHTS = Layout(*((f.name, 1) for f in dataclasses.fields(RewardParams)))
_W_POS, _W_POS_SCALE, _W_PREC, _W_PREC_SCALE, _W_ALIVE, _W_TILT, _W_RATE, _W_RATE_SCALE, \
    _W_ACT, _W_CRASH = (REWARD_WEIGHTS.offset(k) for k in (
        "position", "position_scale", "precision", "precision_scale", "alive", "tilt", "rate",
        "rate_scale", "action_change", "crash"))
#: The limit vector the kernel reads, laid out from :class:`TerminationParams`' fields.
LIMITS = Layout(*((f.name, 1) for f in dataclasses.fields(TerminationParams)))
_L_TILT, _L_XY, _L_ZMAX, _L_ZMIN, _L_SPEED, _L_RATE = (LIMITS.offset(k) for k in (
    "max_tilt", "xy_bound", "z_max", "z_min", "max_speed", "max_body_rate"))

#: States beyond this magnitude count as non-finite (they would overflow float32).
_FINITE_LIMIT = 1e30


def _pack(layout: Layout, params: object) -> np.ndarray:
    out = np.empty(layout.size, dtype=np.float64)
    for name in layout:
        out[layout.offset(name)] = getattr(params, name)
    return out


def reward_vector(params: RewardParams) -> np.ndarray:
    """``(REWARD_WEIGHTS.size,)`` float64 weights for :func:`evaluate`, by name."""
    return _pack(REWARD_WEIGHTS, params)


def limit_vector(params: TerminationParams) -> np.ndarray:
    """``(LIMITS.size,)`` float64 limits for :func:`evaluate`, by name."""
    return _pack(LIMITS, params)


def observation_high(term: TerminationParams) -> np.ndarray:
    """Upper bounds of the observation space (the lower ones are their negatives).

    Twice the termination limits (position error: twice the box span), so a
    crash step rarely needs clipping.

    Returns:
        ``(OBS_DIM,)`` float32.
    """
    high = np.empty(OBS_DIM, dtype=np.float32)
    span_xy, span_z = 2.0 * term.xy_bound, term.z_max - term.z_min
    high[OBS_POS_ERROR] = (2 * span_xy, 2 * span_xy, 2 * span_z)
    high[OBS_VEL] = 2.0 * term.max_speed
    high[OBS_ROTMAT] = 1.0
    high[OBS_RATE] = 2.0 * term.max_body_rate
    high[OBS_PREV_ACTION] = 1.0
    return high


@njit(**INLINE_OPTIONS)
def _observe_into(
    x: np.ndarray, target: np.ndarray, action: np.ndarray, r: np.ndarray, obs: np.ndarray
) -> None:
    """Observation of one env into ``obs`` (OBS_DIM,); ``r`` must hold R(q)."""
    for k in range(3):
        obs[_O_POS + k] = x[_POS + k] - target[k]
        obs[_O_VEL + k] = x[_VEL + k]
        obs[_O_RATE + k] = x[_RATE + k]
        for m in range(3):
            obs[_O_ROT + 3 * k + m] = r[k, m]
    for k in range(4):
        obs[_O_ACT + k] = action[k]


@njit(**INLINE_OPTIONS)
def _termination_code(x: np.ndarray, tilt: float, limits: np.ndarray, prior: int,
                      model: int) -> int:
    """Termination code of one env: ``prior`` (a repaired state) first, then the limits in
    table order, then the physics model's own code."""
    if prior != 0:
        return prior
    px, py, pz = x[_POS], x[_POS + 1], x[_POS + 2]
    if tilt > limits[_L_TILT]:
        return TILT
    if abs(px) > limits[_L_XY] or abs(py) > limits[_L_XY] or pz > limits[_L_ZMAX]:
        return OUT_OF_BOUNDS
    if pz < limits[_L_ZMIN]:
        return TOO_DEEP
    v2 = x[_VEL] ** 2 + x[_VEL + 1] ** 2 + x[_VEL + 2] ** 2
    w2 = x[_RATE] ** 2 + x[_RATE + 1] ** 2 + x[_RATE + 2] ** 2
    if v2 > limits[_L_SPEED] * limits[_L_SPEED] or w2 > limits[_L_RATE] * limits[_L_RATE]:
        return OVERSPEED
    return model


@njit(**INLINE_OPTIONS)
def _reward_into(x: np.ndarray, target: np.ndarray, action: np.ndarray,
                 prev_action: np.ndarray, tilt: float, crashed: bool, reward_w: np.ndarray,
                 limits: np.ndarray, terms: np.ndarray) -> float:
    """The reward terms of one env into ``terms`` (``REWARD_TERMS`` order); returns their
    sum."""
    d2 = 0.0
    da2 = 0.0
    for k in range(3):
        e = x[_POS + k] - target[k]
        d2 += e * e
    for k in range(4):
        da = action[k] - prev_action[k]
        da2 += da * da
    w2 = x[_RATE] ** 2 + x[_RATE + 1] ** 2 + x[_RATE + 2] ** 2
    d = math.sqrt(d2)
    terms[_T_POS] = reward_w[_W_POS] * math.exp(-reward_w[_W_POS_SCALE] * d)
    terms[_T_PREC] = reward_w[_W_PREC] * math.exp(-reward_w[_W_PREC_SCALE] * d)
    terms[_T_ALIVE] = 0.0 if crashed else reward_w[_W_ALIVE]
    terms[_T_TILT] = -reward_w[_W_TILT] * min(tilt / limits[_L_TILT], 1.0)
    terms[_T_RATE] = -reward_w[_W_RATE] * min(
        w2 / (reward_w[_W_RATE_SCALE] * reward_w[_W_RATE_SCALE]), 1.0)
    terms[_T_ACT] = -reward_w[_W_ACT] * da2 / 16.0
    terms[_T_CRASH] = -reward_w[_W_CRASH] if crashed else 0.0
    s = 0.0
    for k in range(_N_TERMS):
        s += terms[k]
    return s


@njit(**INLINE_OPTIONS)
def repair_into(x_new: np.ndarray, x_old: np.ndarray) -> int:
    """Replace one env's state ``x_new`` in place by ``x_old`` (its last finite state) if
    an entry is not finite or beyond 1e30 (which would overflow the float32 observation),
    so no NaN or inf reaches a caller.

    Returns:
        ``non_finite`` if the state was repaired, else 0.
    """
    finite = True
    for j in range(x_new.shape[0]):
        if not abs(x_new[j]) < _FINITE_LIMIT:  # also catches NaN
            finite = False
    if finite:
        return 0
    for j in range(x_new.shape[0]):
        x_new[j] = x_old[j]
    return NON_FINITE


@njit(**INLINE_OPTIONS)
def evaluate_into(xi: np.ndarray, target: np.ndarray, action: np.ndarray,
                  prev_action: np.ndarray, reward_w: np.ndarray, limits: np.ndarray,
                  obs_high: np.ndarray, prior_code: int, model_code: int, r: np.ndarray,
                  obs: np.ndarray, terms: np.ndarray, euler: np.ndarray) -> tuple[float, int]:
    """:func:`evaluate` of one env: writes ``obs`` (OBS_DIM,) float32, ``terms`` (7,) and
    ``euler`` (3,); returns ``(reward, code)``; ``r`` (3, 3) scratch."""
    rotmat_into(xi[_QUAT:_QUAT + 4], r)
    euler_from_quat_into(xi[_QUAT:_QUAT + 4], euler)
    tilt = math.acos(min(1.0, max(-1.0, r[2, 2])))
    code = _termination_code(xi, tilt, limits, prior_code, model_code)
    _observe_into(xi, target, action, r, obs)
    if code != 0:
        for j in range(OBS_DIM):
            obs[j] = min(obs_high[j], max(-obs_high[j], obs[j]))
    reward = _reward_into(xi, target, action, prev_action, tilt, code != 0, reward_w, limits,
                          terms)
    return reward, code


@njit(**JIT_OPTIONS)
def evaluate(
    x: np.ndarray,
    target: np.ndarray,
    action: np.ndarray,
    prev_action: np.ndarray,
    reward_w: np.ndarray,
    limits: np.ndarray,
    obs_high: np.ndarray,
    prior_code: np.ndarray,
    model_code: np.ndarray,
):
    """Observation, reward and termination after a step, for ``n`` envs (reads its
    inputs only).

    The observation of a terminating step is clipped to ``[-obs_high, obs_high]``
    (the observation space) so that it stays in the space even after a violent
    crash; every other observation is exact.

    Args:
        x: ``(n, state_dim)`` finite states after the step (see :func:`repair_into`).
        target: ``(n, 3)`` targets [m].
        action: ``(n, 4)`` clipped actions of this step.
        prev_action: ``(n, 4)`` clipped actions of the step before.
        reward_w: from :func:`reward_vector`.
        limits: from :func:`limit_vector`.
        obs_high: ``(OBS_DIM,)`` float32 from :func:`observation_high`.
        prior_code: ``(n,)`` int64 codes already decided: ``non_finite`` (taking
            precedence over every limit) or 0.
        model_code: ``(n,)`` int64 codes the physics model raised between steps (0:
            none), used where no other reason applies.

    Returns:
        ``obs`` (n, OBS_DIM) float32, ``reward`` (n,), ``terms`` (n, 7),
        ``code`` (n,) int64 termination codes, ``euler`` (n, 3) [rad].
    """
    n = x.shape[0]
    obs = np.empty((n, OBS_DIM), dtype=np.float32)
    reward = np.empty(n)
    terms = np.zeros((n, _N_TERMS))
    code = np.zeros(n, dtype=np.int64)
    euler = np.empty((n, 3))
    r = np.empty((3, 3))
    for i in range(n):
        reward[i], code[i] = evaluate_into(x[i], target[i], action[i], prev_action[i],
                                           reward_w, limits, obs_high, prior_code[i],
                                           model_code[i], r, obs[i], terms[i], euler[i])
    return obs, reward, terms, code, euler


@njit(**JIT_OPTIONS)
def observe(x: np.ndarray, target: np.ndarray, prev_action: np.ndarray) -> np.ndarray:
    """Observation of states ``x`` (n, STATE_DIM) at reset, ``(n, OBS_DIM)`` float32."""
    n = x.shape[0]
    obs = np.empty((n, OBS_DIM), dtype=np.float32)
    r = np.empty((3, 3))
    for i in range(n):
        rotmat_into(x[i, _QUAT:_QUAT + 4], r)
        _observe_into(x[i], target[i], prev_action[i], r, obs[i])
    return obs
