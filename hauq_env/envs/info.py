"""The ``info`` dicts of both envs, built once in batched form.

Everything here is the true state for logging and scoring; policies never read it.
The vector env returns the batched dicts (with Gymnasium's ``_key`` masks), the single
env one row of them (:func:`row`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hauq_env.envs import task
from hauq_env.envs.simulation import StepResult, TakeoffSimulation
from hauq_env.sim.rotations import euler_from_quat
from hauq_env.sim.state import POS, QUAT, RATE, VEL

__all__ = ["STEP_ONLY_KEYS", "euler_of", "state_info", "step_info", "row", "masked_record",
           "mask_all"]

#: Info keys that describe a step taken, absent for envs that were just reset.
STEP_ONLY_KEYS = ("rotor_forces", "disturbance", "reward_terms", "termination")


def euler_of(state: np.ndarray) -> np.ndarray:
    """``(n, 3)`` roll, pitch, yaw [rad] of ``(n, state_dim)`` states."""
    return euler_from_quat(state[:, QUAT])


def state_info(sim: TakeoffSimulation, euler: np.ndarray) -> dict[str, np.ndarray]:
    """Batched true state: time [s], position [m], velocity [m/s], attitude [rad], body
    rates [rad/s], water aboard [kg]."""
    x = sim.state
    return {
        "time": sim.time.copy(),
        "position": x[:, POS].copy(),
        "velocity": x[:, VEL].copy(),
        "attitude": euler,
        "body_rates": x[:, RATE].copy(),
        "water_mass": sim.water_mass(),
    }


def step_info(sim: TakeoffSimulation, res: StepResult) -> dict[str, Any]:
    """Batched info of a step: :func:`state_info` plus rotor forces [N], the true lumped
    disturbance, the reward terms and the termination reason."""
    info: dict[str, Any] = state_info(sim, res.euler)
    info["rotor_forces"] = sim.rotor_forces(res.forces)
    info["disturbance"] = res.disturbance
    info["reward_terms"] = {k: res.terms[:, j] for j, k in enumerate(task.REWARD_TERMS)}
    info["termination"] = np.array(task.TERMINATION_REASONS, dtype=object)[res.code]
    return info


def row(info: dict[str, Any], i: int) -> dict[str, Any]:
    """Env ``i``'s entries of a batched info: ``(n,)`` columns become Python scalars
    (floats, or the object itself), wider ones their row ``i``."""
    out: dict[str, Any] = {}
    for k, v in info.items():
        if isinstance(v, dict):
            out[k] = row(v, i)
        elif v.ndim == 1:
            out[k] = v[i] if v.dtype == object else float(v[i])
        else:
            out[k] = v[i]
    return out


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
