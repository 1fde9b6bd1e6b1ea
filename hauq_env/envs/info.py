"""The ``info`` dicts of both envs, built once in batched form.

Everything here is the true state for logging and scoring; policies never read it.
The vector env returns the batched dicts (with Gymnasium's ``_key`` masks), the single
env the entries of its one env (``i=0``), from the same builder.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hauq_env.envs import task
from hauq_env.envs.simulation import StepResult, TakeoffSimulation
from hauq_env.sim.rotations import euler_from_quat
from hauq_env.sim.state import POS, QUAT, RATE, VEL

__all__ = ["STEP_ONLY_KEYS", "euler_of", "state_info", "step_info", "masked_record", "mask_all"]

#: Info keys that describe a step taken, absent for envs that were just reset.
STEP_ONLY_KEYS = ("rotor_forces", "disturbance", "reward_terms", "termination")


def euler_of(state: np.ndarray) -> np.ndarray:
    """``(n, 3)`` roll, pitch, yaw [rad] of ``(n, state_dim)`` states."""
    return euler_from_quat(state[:, QUAT])


def state_info(sim: TakeoffSimulation, euler: np.ndarray,
               i: int | None = None) -> dict[str, Any]:
    """True state: time [s], position [m], velocity [m/s], attitude (roll, pitch, yaw)
    [rad], body rates [rad/s], water aboard [kg].

    Args:
        sim: the simulation.
        euler: ``(n, 3)`` attitude of every env.
        i: ``None`` for the batched form (arrays over envs), or the env whose entries
            to give (floats and 1-D arrays).
    """
    x = sim.state if i is None else sim.state[i]
    return {
        "time": _pick(sim.time, i, copy=True),
        "position": x[..., POS].copy(),
        "velocity": x[..., VEL].copy(),
        "attitude": euler if i is None else euler[i],
        "body_rates": x[..., RATE].copy(),
        "water_mass": _pick(sim.water_mass(), i),
    }


def step_info(sim: TakeoffSimulation, res: StepResult, i: int | None = None) -> dict[str, Any]:
    """Info of a step: :func:`state_info` plus rotor forces [N], the true lumped
    disturbance, the reward terms and the termination reason (``i`` as there)."""
    info = state_info(sim, res.euler, i)
    info["rotor_forces"] = _pick(sim.rotor_forces(res.forces), i)
    info["disturbance"] = _pick(res.disturbance, i)
    if i is None:
        info["reward_terms"] = {k: res.terms[:, j] for j, k in enumerate(task.REWARD_TERMS)}
        info["termination"] = _REASONS[res.code]
    else:
        info["reward_terms"] = dict(zip(task.REWARD_TERMS, res.terms[i].tolist(), strict=True))
        info["termination"] = task.TERMINATION_REASONS[res.code[i]]
    return info


#: The termination reasons as an object array, for the batched ``info["termination"]``.
_REASONS = np.array(task.TERMINATION_REASONS, dtype=object)


def _pick(values: np.ndarray, i: int | None, copy: bool = False) -> Any:
    """``values`` (batched over envs) as given (copied if asked), or env ``i``'s entry (a
    float for a per-env scalar)."""
    if i is None:
        return values.copy() if copy else values
    return float(values[i]) if values.ndim == 1 else values[i]


def masked_record(sim: TakeoffSimulation, mask: np.ndarray) -> dict[str, np.ndarray]:
    rec = {k: np.where(mask, v, 0.0) for k, v in sim.record.items()}
    for k in list(rec):
        rec["_" + k] = mask.copy()
    return rec


def mask_all(info: dict[str, Any], mask: np.ndarray) -> None:
    """Add Gymnasium's ``_key`` masks for every key that has none yet."""
    for k in [k for k in info if not k.startswith("_")]:
        if "_" + k not in info:
            info["_" + k] = mask.copy()
        if isinstance(info[k], dict) and k not in ("final_info",):
            mask_all(info[k], mask)
