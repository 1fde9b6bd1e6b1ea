"""Side-view frames (x-z plane) of the vehicle, the water line and the target.

Pure numpy rasterisation, no display or extra dependency: each frame is an
``(height, width, 3)`` uint8 array, as Gymnasium's ``rgb_array`` mode and its
``RecordVideo`` wrapper expect.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hauq_env.sim.rotations import quat_to_rotmat
from hauq_env.sim.state import POS, QUAT

if TYPE_CHECKING:
    from hauq_env.envs.simulation import TakeoffSimulation

__all__ = ["render_side_view", "render_env"]

_SKY = np.array([205, 228, 245], dtype=np.uint8)
_WATER = np.array([40, 95, 160], dtype=np.uint8)
_HULL_DRY = np.array([70, 70, 70], dtype=np.float64)
_HULL_WET = np.array([20, 60, 120], dtype=np.float64)
_ARM = np.array([30, 30, 30], dtype=np.uint8)
_ROTOR = np.array([200, 60, 40], dtype=np.uint8)
_TARGET = np.array([20, 150, 40], dtype=np.uint8)

#: Visual hull half-length and radius [m] (drawing only; the paper's model has
#: no hull geometry).
_HULL_HALF_LENGTH = 0.4
_HULL_RADIUS = 0.06
_ROTOR_HALF_SPAN = 0.15
_MAST = 0.12


def _segment(img: np.ndarray, to_px, p0, p1, width_m: float, color) -> None:
    """Draw a thick segment between world points ``p0, p1`` (x, z) [m]."""
    (c0, r0), (c1, r1) = to_px(p0), to_px(p1)
    half = max(width_m * to_px.scale / 2.0, 0.75)
    h, w = img.shape[:2]
    cmin = int(max(min(c0, c1) - half - 1, 0))
    cmax = int(min(max(c0, c1) + half + 2, w))
    rmin = int(max(min(r0, r1) - half - 1, 0))
    rmax = int(min(max(r0, r1) + half + 2, h))
    if cmin >= cmax or rmin >= rmax:
        return
    cc, rr = np.meshgrid(np.arange(cmin, cmax) + 0.5, np.arange(rmin, rmax) + 0.5)
    dc, dr = c1 - c0, r1 - r0
    ll = dc * dc + dr * dr
    s = np.clip(((cc - c0) * dc + (rr - r0) * dr) / ll, 0.0, 1.0) if ll > 0 else 0.0
    dist2 = (cc - (c0 + s * dc)) ** 2 + (rr - (r0 + s * dr)) ** 2
    img[rmin:rmax, cmin:cmax][dist2 <= half * half] = color


class _ToPixels:
    def __init__(self, center_x: float, width: int, height: int, scale: float, z_top: float):
        self.center_x, self.width, self.height = center_x, width, height
        self.scale, self.z_top = scale, z_top

    def __call__(self, p) -> tuple[float, float]:
        return (
            (p[0] - self.center_x) * self.scale + self.width / 2.0,
            (self.z_top - p[1]) * self.scale,
        )


def render_side_view(
    position: np.ndarray,
    rotmat: np.ndarray,
    target: np.ndarray,
    arm_length: float,
    water_fraction: float,
    width: int = 480,
    height: int = 360,
) -> np.ndarray:
    """One frame of the vehicle seen from the side (looking along +y).

    Args:
        position: ``(3,)`` centre of mass [m].
        rotmat: ``(3, 3)`` body-to-world rotation.
        target: ``(3,)`` target [m].
        arm_length: rotor arm l [m].
        water_fraction: water aboard over the maximum, in [0, 1] (hull colour).
        width: frame width [px].
        height: frame height [px].

    Returns:
        ``(height, width, 3)`` uint8 frame.
    """
    span_z = (-1.5, 1.5)
    scale = height / (span_z[1] - span_z[0])
    to_px = _ToPixels(0.0, width, height, scale, span_z[1])
    img = np.empty((height, width, 3), dtype=np.uint8)
    water_row = int(np.clip(round(to_px((0.0, 0.0))[1]), 0, height))
    img[:water_row] = _SKY
    img[water_row:] = _WATER
    p = np.asarray(position, dtype=float)
    r = np.asarray(rotmat, dtype=float)
    xz = lambda v: (v[0], v[2])  # noqa: E731
    b1, b3 = r[:, 0], r[:, 2]
    frac = float(np.clip(water_fraction, 0.0, 1.0))
    hull_color = (frac * _HULL_WET + (1 - frac) * _HULL_DRY).astype(np.uint8)
    t = np.asarray(target, dtype=float)
    for arm in (np.array([0.06, 0.0, 0.0]), np.array([0.0, 0.0, 0.06])):
        _segment(img, to_px, xz(t - arm), xz(t + arm), 0.02, _TARGET)
    _segment(img, to_px, xz(p - _HULL_HALF_LENGTH * b1), xz(p + _HULL_HALF_LENGTH * b1),
             2 * _HULL_RADIUS, hull_color)
    for sx in (-1.0, 1.0):
        hub = p + sx * arm_length * b1 + _MAST * b3
        _segment(img, to_px, xz(p), xz(hub), 0.02, _ARM)
        _segment(img, to_px, xz(hub - _ROTOR_HALF_SPAN * b1), xz(hub + _ROTOR_HALF_SPAN * b1),
                 0.03, _ROTOR)
    return img


def render_env(sim: TakeoffSimulation, i: int) -> np.ndarray:
    """Side view of env ``i`` of a simulation, ``(H, W, 3)`` uint8."""
    x = sim.state[i : i + 1]
    rot = quat_to_rotmat(x[:, QUAT])[0]
    max_w = sim.vehicle.max_water_mass
    frac = float(sim.water_mass()[i] / max_w) if max_w > 0 else 0.0
    return render_side_view(
        x[0, POS], rot, sim.target[i], sim.vehicle.arm_length, frac
    )
