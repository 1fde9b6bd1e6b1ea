"""The X-layout rotor mixer: rotor forces <-> collective thrust and body torques.

The paper's mixer ``L`` (after eq. 3) has a roll row equal to ``l/C`` times its
yaw row, so ``[1; L]`` has rank 3 (docs/paper-model.md). We use the geometric
X mixer instead: rotors at body (x, y) = (-l, -l), (-l, +l), (+l, +l),
(+l, -l), thrust along body +z, diagonal pairs (1, 3) and (2, 4) spinning the
same way::

    T     = F1 + F2 + F3 + F4
    tau_x = l (-F1 + F2 + F3 - F4)      (roll,  = sum y_i F_i)
    tau_y = l ( F1 + F2 - F3 - F4)      (pitch, = -sum x_i F_i)
    tau_z = C (-F1 + F2 - F3 + F4)      (yaw)

:func:`wrench_into` is the one place this geometry is written; the dynamics
call it, :func:`mixer_matrix` is built from it, and :func:`allocate` inverts it
with rotor limits for controllers. :func:`action_to_force` and :func:`force_to_action`
are the env's action map and its inverse, the one place that map is written.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from hauq_env.sim.jit import JIT_OPTIONS

__all__ = ["wrench_into", "mixer_matrix", "allocate", "ROTOR_POSITIONS", "action_to_force",
           "force_to_action"]

#: Rotor positions in units of the arm length, body frame (x, y), shape (4, 2).
ROTOR_POSITIONS = np.array([[-1.0, -1.0], [-1.0, 1.0], [1.0, 1.0], [1.0, -1.0]])


@njit(**JIT_OPTIONS)
def wrench_into(forces: np.ndarray, arm: float, yaw_coeff: float, out: np.ndarray) -> None:
    """Collective thrust and body torques of four rotor forces.

    Args:
        forces: ``(4,)`` rotor forces [N].
        arm: l [m].
        yaw_coeff: C [m].
        out: ``(4,)`` receives ``(T [N], tau_x, tau_y, tau_z [N m])``.
    """
    f1, f2, f3, f4 = forces[0], forces[1], forces[2], forces[3]
    out[0] = f1 + f2 + f3 + f4
    out[1] = arm * (-f1 + f2 + f3 - f4)
    out[2] = arm * (f1 + f2 - f3 - f4)
    out[3] = yaw_coeff * (-f1 + f2 - f3 + f4)


def mixer_matrix(arm: float, yaw_coeff: float) -> np.ndarray:
    """The ``(4, 4)`` matrix with ``[T, tau_x, tau_y, tau_z] = Mix @ F``."""
    mix = np.empty((4, 4))
    col = np.empty(4)
    for j, unit in enumerate(np.eye(4)):
        wrench_into(unit, float(arm), float(yaw_coeff), col)
        mix[:, j] = col
    return mix


def allocate(
    wrench: np.ndarray, arm: float, yaw_coeff: float, max_force: float
) -> np.ndarray:
    """Rotor forces in ``[0, max_force]`` for a demanded thrust and torque.

    Exact (``Mix @ F == wrench``) whenever the demand is feasible. When it is
    not, priorities are, highest first: roll/pitch torque, collective thrust,
    yaw torque. Roll/pitch is scaled down only if its spread alone exceeds the
    rotor range; the collective is then moved as little as possible to fit it;
    yaw is scaled into what is left.

    Args:
        wrench: ``(n, 4)`` or ``(4,)`` demands ``(T [N], tau_x, tau_y, tau_z [N m])``.
        arm: l [m].
        yaw_coeff: C [m].
        max_force: F_max [N].

    Returns:
        Rotor forces [N], the shape of ``wrench``.
    """
    w = np.asarray(wrench, dtype=np.float64)
    single = w.ndim == 1
    w = np.atleast_2d(w)
    inv = np.linalg.inv(mixer_matrix(arm, yaw_coeff))
    # Per-rotor contributions of each wrench component: columns of inv.
    rp = w[:, 1:3] @ inv[:, 1:3].T  # (n, 4) roll/pitch part
    yaw = w[:, 3:4] * inv[:, 3][None, :]  # (n, 4)
    spread = rp.max(axis=1) - rp.min(axis=1)
    scale = np.where(spread > max_force, max_force / np.maximum(spread, 1e-12), 1.0)
    rp = rp * scale[:, None]
    # Collective per rotor, moved into the interval that keeps every rotor in range.
    lo = -rp.min(axis=1)
    hi = max_force - rp.max(axis=1)
    base = np.clip(w[:, 0] / 4.0, lo, hi)
    f = base[:, None] + rp
    # Largest yaw fraction in [0, 1] that keeps 0 <= f + s*yaw <= max_force.
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(yaw > 0, (max_force - f) / yaw, np.where(yaw < 0, -f / yaw, np.inf))
    s = np.clip(room.min(axis=1), 0.0, 1.0)
    out = np.clip(f + s[:, None] * yaw, 0.0, max_force)
    return out[0] if single else out


def action_to_force(action: np.ndarray, max_force: float) -> np.ndarray:
    """The env's action map: actions in ``[-1, 1]`` -> rotor forces ``(a + 1) F_max / 2``
    in ``[0, F_max]`` [N] (same shape; ``action`` already clipped)."""
    return (action + 1.0) * (0.5 * max_force)


def force_to_action(forces: np.ndarray, max_force: float) -> np.ndarray:
    """Inverse of :func:`action_to_force`: rotor forces [N] -> actions, clipped to
    ``[-1, 1]`` (float64, same shape)."""
    return np.clip(2.0 * forces / max_force - 1.0, -1.0, 1.0)
