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


def record_info(sim: TakeoffSimulation, mask: np.ndarray) -> dict[str, np.ndarray]:
    """The episode records of the envs in ``mask`` in vector-env form: name -> ``(n,)``
    values (zeros outside ``mask``) and ``_name`` -> a copy of ``mask``.

    Args:
        sim: the simulation.
        mask: ``(n,)`` bool, the envs that reset.
    """
    block = sim.record_block
    if mask.all():
        values = block.copy()
    else:
        values = np.zeros_like(block)
        index = np.flatnonzero(mask)
        values[:, index] = block[:, index]
    out: dict[str, np.ndarray] = dict(zip(sim.record_names, values, strict=True))
    out.update({"_" + k: mask.copy() for k in sim.record_names})
    return out


def merge_rows(parts: list[tuple[dict[str, Any], np.ndarray]], n: int) -> dict[str, Any]:
    """One vector-env info from batched parts, as Gymnasium's ``SyncVectorEnv`` builds it
    from per-env dicts: each part gives its keys' rows where its mask is true; a key is
    present if any part has it, its ``_key`` mask is where a part gave it, and the other
    rows are zeros (``None`` for objects). Nested dicts merge the same way.

    Args:
        parts: ``(batched info, (n,) bool mask)`` pairs with disjoint masks; ``_key``
            entries are ignored.
        n: number of envs.
    """
    rows = [_Rows(values, mask) for values, mask in parts if mask.any()]
    if len(rows) == 1 and rows[0].count == n:  # every env from one part: no copies needed
        values, mask = rows[0].values, rows[0].mask
        whole = {k: merge_rows([(v, mask)], n) if isinstance(v, dict) else v
                 for k, v in values.items() if not k.startswith("_")}
        whole.update({"_" + k: np.ones(n, dtype=bool) for k in list(whole)})
        return whole
    return _merge(rows, n)


class _Rows:
    """One part of a merge: its values, its mask and the mask's row indices."""

    def __init__(self, values: dict[str, Any], mask: np.ndarray) -> None:
        self.values = values
        self.mask = mask
        self.index = np.flatnonzero(mask)
        self.count = self.index.size
        self._outside: np.ndarray | None = None

    @property
    def outside(self) -> np.ndarray:
        """Indices of the rows this part does not give."""
        if self._outside is None:
            self._outside = np.flatnonzero(~self.mask)
        return self._outside


def _merge(rows: list[_Rows], n: int) -> dict[str, Any]:
    """:func:`merge_rows` of parts that each give some rows (indices precomputed)."""
    keys: dict[str, list[_Rows]] = {}
    for part in rows:
        for key in part.values:
            if not key.startswith("_"):
                keys.setdefault(key, []).append(part)
    out: dict[str, Any] = {}
    masks: dict[str, np.ndarray] = {}
    for key, given in keys.items():
        if isinstance(given[0].values[key], dict):
            out[key] = _merge([_Rows(p.values[key], p.mask) for p in given], n)
        else:
            out[key] = _merge_array(key, given, n)
        masks[key] = (given[0].mask.copy() if len(given) == 1
                      else np.logical_or.reduce([p.mask for p in given]))
    for key in list(out):
        out["_" + key] = masks[key]
    return out


def _merge_array(key: str, given: list[_Rows], n: int) -> np.ndarray:
    """One key's array: each part's rows, zeros (``None``) elsewhere. The part giving the
    most rows is copied whole and its other rows overwritten (cheaper than copying
    most rows one by one)."""
    base = max(given, key=lambda p: p.count)
    value = base.values[key]
    empty = None if value.dtype == object else 0
    if 2 * base.count >= n:
        out = value.copy()
        out[base.outside] = empty
    else:
        out = np.full(value.shape, empty, dtype=value.dtype)
        out[base.index] = value[base.index]
    for part in given:
        if part is not base:
            out[part.index] = part.values[key][part.index]
    return out
