"""Attitude helpers on SO(3): unit quaternions ``(w, x, y, z)``, body to world.

The scalar kernels (``*_into``) are compiled with numba and used inside the
dynamics; the batched wrappers are for Python callers and tests. World frame:
z up. Euler angles: ZYX (yaw psi, pitch theta, roll phi), as in the paper.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from hauq_env.sim.jit import INLINE_OPTIONS, JIT_OPTIONS

__all__ = [
    "quat_to_rotmat",
    "quat_from_euler",
    "euler_from_quat",
    "rotmat_into",
    "quat_derivative_into",
    "euler_from_quat_into",
    "cross",
]


@njit(**JIT_OPTIONS)
def rotmat_into(q: np.ndarray, out: np.ndarray) -> None:
    """Rotation matrix of the unit quaternion ``q`` (4,) into ``out`` (3, 3)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    out[0, 1] = 2.0 * (x * y - w * z)
    out[0, 2] = 2.0 * (x * z + w * y)
    out[1, 0] = 2.0 * (x * y + w * z)
    out[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    out[1, 2] = 2.0 * (y * z - w * x)
    out[2, 0] = 2.0 * (x * z - w * y)
    out[2, 1] = 2.0 * (y * z + w * x)
    out[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(**JIT_OPTIONS)
def quat_derivative_into(q: np.ndarray, w: np.ndarray, out: np.ndarray) -> None:
    """``q_dot = 0.5 q (x) (0, omega)`` with body rates ``w`` (3,) [rad/s]."""
    qw, qx, qy, qz = q[0], q[1], q[2], q[3]
    out[0] = 0.5 * (-qx * w[0] - qy * w[1] - qz * w[2])
    out[1] = 0.5 * (qw * w[0] + qy * w[2] - qz * w[1])
    out[2] = 0.5 * (qw * w[1] + qz * w[0] - qx * w[2])
    out[3] = 0.5 * (qw * w[2] + qx * w[1] - qy * w[0])


@njit(**JIT_OPTIONS)
def _quat_to_rotmat_batch(q: np.ndarray) -> np.ndarray:
    n = q.shape[0]
    out = np.empty((n, 3, 3))
    for i in range(n):
        rotmat_into(q[i], out[i])
    return out


def quat_to_rotmat(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of unit quaternions.

    Args:
        q: ``(n, 4)`` quaternions ``(w, x, y, z)``.

    Returns:
        ``(n, 3, 3)`` body-to-world rotation matrices.
    """
    return _quat_to_rotmat_batch(np.ascontiguousarray(q, dtype=np.float64))


def quat_from_euler(euler: np.ndarray) -> np.ndarray:
    """Unit quaternions from ZYX Euler angles.

    Args:
        euler: ``(n, 3)`` roll, pitch, yaw [rad].

    Returns:
        ``(n, 4)`` quaternions ``(w, x, y, z)``.
    """
    e = np.asarray(euler, dtype=np.float64)
    cr, sr = np.cos(e[:, 0] / 2), np.sin(e[:, 0] / 2)
    cp, sp = np.cos(e[:, 1] / 2), np.sin(e[:, 1] / 2)
    cy, sy = np.cos(e[:, 2] / 2), np.sin(e[:, 2] / 2)
    return np.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        axis=-1,
    )


@njit(**JIT_OPTIONS)
def euler_from_quat_into(q: np.ndarray, out: np.ndarray) -> None:
    """ZYX Euler angles (roll, pitch, yaw) [rad] of ``q`` (4,) into ``out`` (3,)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0] = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    s = min(1.0, max(-1.0, s))
    out[1] = math.asin(s)
    out[2] = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


@njit(**JIT_OPTIONS)
def _euler_batch(q: np.ndarray) -> np.ndarray:
    n = q.shape[0]
    out = np.empty((n, 3))
    for i in range(n):
        euler_from_quat_into(q[i], out[i])
    return out


def euler_from_quat(q: np.ndarray) -> np.ndarray:
    """ZYX Euler angles of unit quaternions.

    Args:
        q: ``(n, 4)`` quaternions ``(w, x, y, z)``.

    Returns:
        ``(n, 3)`` roll, pitch, yaw [rad].
    """
    return _euler_batch(np.ascontiguousarray(q, dtype=np.float64))


@njit(**INLINE_OPTIONS)
def cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float):
    """``a x b`` of two 3-vectors given by components."""
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
