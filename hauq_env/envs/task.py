"""The take-off task: observation, reward and termination from the physics state.

dm_control's split: :mod:`hauq_env.sim.paper` is the physics, this module is the
task, the env owns time and sub-stepping. One compiled kernel,
:func:`evaluate`, computes everything a step needs for a batch of envs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.params import TerminationParams
from hauq_env.sim.jit import INLINE_OPTIONS, JIT_OPTIONS
from hauq_env.sim.paper import _POS, _QUAT, _RATE, _VEL
from hauq_env.sim.rotations import euler_from_quat_into, rotmat_into

__all__ = [
    "OBS_DIM",
    "OBS_POS_ERROR",
    "OBS_VEL",
    "OBS_ROTMAT",
    "OBS_RATE",
    "OBS_PREV_ACTION",
    "REWARD_TERMS",
    "TERMINATION_REASONS",
    "evaluate",
    "observe",
    "observation_high",
]

#: Observation layout (float32): position error p - p_target [m] (world),
#: velocity [m/s] (world), rotation matrix body->world (row-major, 9),
#: body rates [rad/s], previous (clipped) action [-1, 1].
_O_POS, _O_VEL, _O_ROT, _O_RATE, _O_ACT = 0, 3, 6, 15, 18
OBS_POS_ERROR = slice(_O_POS, _O_POS + 3)
OBS_VEL = slice(_O_VEL, _O_VEL + 3)
OBS_ROTMAT = slice(_O_ROT, _O_ROT + 9)
OBS_RATE = slice(_O_RATE, _O_RATE + 3)
OBS_PREV_ACTION = slice(_O_ACT, _O_ACT + 4)
OBS_DIM = 22

#: Names of the reward terms, in the column order of ``evaluate``'s ``terms``.
REWARD_TERMS = ("position", "precision", "alive", "tilt", "rate", "action_change", "crash")
_N_TERMS = 7
#: States beyond this magnitude count as non-finite (they would overflow float32).
_FINITE_LIMIT = 1e30
#: Termination code -> reason (code 0: not terminated).
TERMINATION_REASONS = (None, "non_finite", "tilt", "out_of_bounds", "too_deep", "overspeed",
                       "rotor_immersed")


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


@njit(**JIT_OPTIONS)
def evaluate(
    x_new: np.ndarray,
    x_old: np.ndarray,
    target: np.ndarray,
    action: np.ndarray,
    prev_action: np.ndarray,
    reward_w: np.ndarray,
    limits: np.ndarray,
    obs_high: np.ndarray,
    model_code: np.ndarray,
):
    """Observation, reward and termination after a step, for ``n`` envs.

    The observation of a terminating step is clipped to ``[-obs_high, obs_high]``
    (the observation space) so that it stays in the space even after a violent
    crash; every other observation is exact.

    A row of ``x_new`` that is not finite (or beyond 1e30, which would overflow the
    float32 observation) is replaced in place by ``x_old``
    (the last finite state) and terminates with reason ``"non_finite"``, so no
    NaN or inf reaches a caller.

    Args:
        x_new: ``(n, STATE_DIM)`` states after the step (may be repaired).
        x_old: ``(n, STATE_DIM)`` states before the step.
        target: ``(n, 3)`` targets [m].
        action: ``(n, 4)`` clipped actions of this step.
        prev_action: ``(n, 4)`` clipped actions of the step before.
        reward_w: ``(10,)`` from ``RewardParams.as_array``.
        limits: ``(6,)`` from ``TerminationParams.as_array``.
        obs_high: ``(OBS_DIM,)`` float32 from :func:`observation_high`.
        model_code: ``(n,)`` int64 termination codes the physics model raised
            between steps (0: none), used where no other reason applies.

    Returns:
        ``obs`` (n, OBS_DIM) float32, ``reward`` (n,), ``terms`` (n, 7),
        ``code`` (n,) int64 termination codes, ``euler`` (n, 3) [rad].
    """
    n = x_new.shape[0]
    obs = np.empty((n, OBS_DIM), dtype=np.float32)
    reward = np.empty(n)
    terms = np.zeros((n, _N_TERMS))
    code = np.zeros(n, dtype=np.int64)
    euler = np.empty((n, 3))
    r = np.empty((3, 3))
    for i in range(n):
        finite = True
        for j in range(x_new.shape[1]):
            if not abs(x_new[i, j]) < _FINITE_LIMIT:  # also catches NaN
                finite = False
        if not finite:
            for j in range(x_new.shape[1]):
                x_new[i, j] = x_old[i, j]
            code[i] = 1
        x = x_new[i]
        rotmat_into(x[_QUAT:_QUAT + 4], r)
        euler_from_quat_into(x[_QUAT:_QUAT + 4], euler[i])
        tilt = math.acos(min(1.0, max(-1.0, r[2, 2])))
        px, py, pz = x[_POS], x[_POS + 1], x[_POS + 2]
        if code[i] == 0:
            if tilt > limits[0]:
                code[i] = 2
            elif abs(px) > limits[1] or abs(py) > limits[1] or pz > limits[2]:
                code[i] = 3
            elif pz < limits[3]:
                code[i] = 4
            else:
                v2 = x[_VEL] ** 2 + x[_VEL + 1] ** 2 + x[_VEL + 2] ** 2
                w2 = x[_RATE] ** 2 + x[_RATE + 1] ** 2 + x[_RATE + 2] ** 2
                if v2 > limits[4] * limits[4] or w2 > limits[5] * limits[5]:
                    code[i] = 5
                elif model_code[i] != 0:
                    code[i] = model_code[i]
        _observe_into(x, target[i], action[i], r, obs[i])
        if code[i] != 0:
            for j in range(OBS_DIM):
                obs[i, j] = min(obs_high[j], max(-obs_high[j], obs[i, j]))
        d2 = 0.0
        da2 = 0.0
        for k in range(3):
            e = x[_POS + k] - target[i, k]
            d2 += e * e
        for k in range(4):
            da = action[i, k] - prev_action[i, k]
            da2 += da * da
        w2 = x[_RATE] ** 2 + x[_RATE + 1] ** 2 + x[_RATE + 2] ** 2
        d = math.sqrt(d2)
        crashed = code[i] != 0
        terms[i, 0] = reward_w[0] * math.exp(-reward_w[1] * d)
        terms[i, 1] = reward_w[2] * math.exp(-reward_w[3] * d)
        terms[i, 2] = 0.0 if crashed else reward_w[4]
        terms[i, 3] = -reward_w[5] * min(tilt / limits[0], 1.0)
        terms[i, 4] = -reward_w[6] * min(w2 / (reward_w[7] * reward_w[7]), 1.0)
        terms[i, 5] = -reward_w[8] * da2 / 16.0
        terms[i, 6] = -reward_w[9] if crashed else 0.0
        s = 0.0
        for k in range(_N_TERMS):
            s += terms[i, k]
        reward[i] = s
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
