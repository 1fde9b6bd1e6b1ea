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

__all__ = ["euler_of", "state_info", "step_info", "record_info", "merge_rows"]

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
    disturbance, the reward terms and the termination code (``i`` as there; names in
    ``TERMINATION_REASONS``)."""
    info = state_info(sim, res.euler, i)
    info["rotor_forces"] = _pick(sim.rotor_forces(res.forces), i)
    info["disturbance"] = _pick(res.disturbance, i)
    if i is None:
        info["reward_terms"] = {k: res.terms[:, j] for j, k in enumerate(task.REWARD_TERMS)}
        info["termination"] = res.code.astype(np.int64)
    else:
        info["reward_terms"] = dict(zip(task.REWARD_TERMS, res.terms[i].tolist(), strict=True))
        info["termination"] = int(res.code[i])
    return info


def _pick(values: np.ndarray, i: int | None, copy: bool = False) -> Any:
    """``values`` (batched over envs) as given (copied if asked), or env ``i``'s entry (a
    float for a per-env scalar)."""
    if i is None:
        return values.copy() if copy else values
    return float(values[i]) if values.ndim == 1 else values[i]


def record_info(sim: TakeoffSimulation) -> dict[str, np.ndarray]:
    """A copy of every env's episode record, batched (``merge_rows`` masks the rows)."""
    return {k: v.copy() for k, v in sim.record.items()}


def merge_rows(parts: list[tuple[dict[str, Any], np.ndarray]], n: int) -> dict[str, Any]:
    """One vector-env info from batched parts, as Gymnasium's ``SyncVectorEnv`` builds it
    from per-env dicts: each part gives its keys' rows where its mask is true; a key is
    present if any part has it, its ``_key`` mask is where a part gave it, and the other
    rows are zeros (``None`` for objects). Nested dicts merge the same way.

    Args:
        parts: ``(batched info, (n,) bool mask)`` pairs; ``_key`` entries are ignored.
        n: number of envs.
    """
    parts = [(values, mask) for values, mask in parts if mask.any()]
    if len(parts) == 1 and parts[0][1].all():  # every env from one part: no copies needed
        values = parts[0][0]
        whole = {k: merge_rows([(v, parts[0][1])], n) if isinstance(v, dict) else v
                 for k, v in values.items() if not k.startswith("_")}
        whole.update({"_" + k: np.ones(n, dtype=bool) for k in list(whole)})
        return whole
    out: dict[str, Any] = {}
    masks: dict[str, np.ndarray] = {}
    nested: dict[str, list[tuple[dict[str, Any], np.ndarray]]] = {}
    for values, mask in parts:
        for key, value in values.items():
            if key.startswith("_"):
                continue
            if isinstance(value, dict):
                nested.setdefault(key, []).append((value, mask))
                continue
            if key not in out:
                out[key] = (np.full(value.shape, None, dtype=object) if value.dtype == object
                            else np.zeros_like(value))
                masks[key] = np.zeros(n, dtype=bool)
            out[key][mask] = value[mask]
            masks[key] |= mask
    for key, sub in nested.items():
        out[key] = merge_rows(sub, n)
        masks[key] = np.logical_or.reduce([m for _, m in sub])
    for key in list(out):
        out["_" + key] = masks[key]
    return out
