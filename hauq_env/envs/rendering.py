"""Side-view frames (x-z plane) of a take-off: the vehicle, its rotor forces, the water
line, the target and a read-out of time, water aboard and rotor forces.

The camera fits the whole flight envelope (|x| up to ``xy_bound``, z from ``z_min`` to
``z_max``, the termination limits), so the vehicle stays in view for every state an
episode can reach, and frames of different policies share one scale. Frames are drawn
with Pillow (a dependency of matplotlib) and returned as ``(height, width, 3)`` uint8
arrays, as Gymnasium's ``rgb_array`` mode and ``RecordVideo`` expect.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from hauq_env.sim.mixer import ROTOR_POSITIONS
from hauq_env.sim.rotations import quat_to_rotmat
from hauq_env.sim.state import POS, QUAT

if TYPE_CHECKING:
    from hauq_env.envs.simulation import TakeoffSimulation

__all__ = ["SideView", "render_side_view", "render_env", "hull_color", "FRAME_SIZE",
           "world_to_pixel"]

#: Frame size (width, height) [px]: the world on the left, the read-out panel on the right.
FRAME_SIZE = (640, 480)
#: Width of the read-out panel [px] (outside the world view: it never hides the vehicle).
PANEL_WIDTH = 160
PANEL = (236, 240, 244)
_BAR_W, _BAR_H = 24, 120  # the force bars [px]

SKY = (205, 228, 245)
WATER = (40, 95, 160)
WATER_LINE = (20, 50, 100)
GRID = (175, 198, 218)
ARM = (30, 30, 30)
ROTOR = (200, 60, 40)
ROTOR_FAR = (150, 95, 85)
FORCE = (230, 140, 20)
TARGET = (20, 150, 40)
TEXT = (15, 15, 15)
_HULL_DRY = np.array([70, 70, 70], dtype=np.float64)
_HULL_WET = np.array([20, 60, 120], dtype=np.float64)

#: Drawing sizes [m] (the paper's model has no hull geometry; the physical mode's hull
#: is longer, 0.8 m is drawn for both).
HULL_HALF_LENGTH = 0.4
HULL_RADIUS = 0.06
ROTOR_HALF_SPAN = 0.12
MAST = 0.12
#: Length of a rotor's force arrow at the maximum rotor force [m].
FORCE_ARROW = 0.6
#: Space kept around the flight envelope [m]: a vehicle whose centre is on the
#: envelope's edge (where an episode ends) is still drawn whole.
MARGIN = HULL_HALF_LENGTH + 0.2


@dataclass(frozen=True)
class SideView:
    """What one frame shows (SI units, world frame, z up).

    Attributes:
        position: ``(3,)`` centre of mass [m].
        rotmat: ``(3, 3)`` body-to-world rotation.
        target: ``(3,)`` target position [m].
        arm_length: rotor arm l [m].
        rotor_forces: ``(4,)`` forces the rotors produce [N].
        max_rotor_force: F_max [N] (the arrows' and bars' full scale).
        water_mass: water aboard [kg].
        max_water_mass: most water aboard [kg] (hull colour: wet to dry).
        time: time since the episode's start [s].
        xy_bound: the envelope's largest |x| [m].
        z_min: the envelope's lowest z [m].
        z_max: the envelope's highest z [m].
    """

    position: np.ndarray
    rotmat: np.ndarray
    target: np.ndarray
    arm_length: float
    rotor_forces: np.ndarray
    max_rotor_force: float
    water_mass: float
    max_water_mass: float
    time: float
    xy_bound: float = 3.0
    z_min: float = -2.0
    z_max: float = 4.0


def hull_color(water_fraction: float) -> tuple[int, int, int]:
    """The hull's colour for a water fraction in [0, 1] (blue when flooded, grey dry)."""
    f = float(np.clip(water_fraction, 0.0, 1.0)) if np.isfinite(water_fraction) else 0.0
    return tuple(int(c) for c in (f * _HULL_WET + (1 - f) * _HULL_DRY).astype(np.uint8))


def world_to_pixel(view: SideView, width: int, height: int):
    """The map (x, z) [m] -> (column, row) [px] of the world view (``width`` x ``height``
    px, the frame without its panel), and its scale [px/m]."""
    span_x = 2 * (view.xy_bound + MARGIN)
    span_z = view.z_max - view.z_min + 2 * MARGIN
    scale = min(width / span_x, height / span_z)
    z_top = view.z_max + MARGIN + (height / scale - span_z) / 2

    def to_px(x: float, z: float) -> tuple[float, float]:
        return (x * scale + width / 2.0, (z_top - z) * scale)

    return to_px, scale


def _font() -> ImageFont.ImageFont:
    return ImageFont.load_default()


@functools.lru_cache(maxsize=8)
def _background(width: int, height: int, xy_bound: float, z_min: float, z_max: float,
                max_rotor_force: float) -> Image.Image:
    """What every frame of one envelope shows: sky, water, the 1 m grid, the envelope's
    sides and the panel's fixed labels (drawn once; text is the costly part)."""
    world_w = width - PANEL_WIDTH
    probe = SideView(np.zeros(3), np.eye(3), np.zeros(3), 0.0, np.zeros(4), 1.0, 0.0, 0.0,
                     0.0, xy_bound, z_min, z_max)
    to_px, _ = world_to_pixel(probe, world_w, height)
    img = Image.new("RGB", (width, height), SKY)
    draw = ImageDraw.Draw(img)
    font = _font()
    _, water_row = to_px(0.0, 0.0)
    draw.rectangle((0, water_row, world_w, height), fill=WATER)
    for z in range(math.ceil(z_min), math.floor(z_max) + 1):  # 1 m grid
        _, row = to_px(0.0, float(z))
        if z != 0:
            draw.line((0, row, 10, row), fill=GRID if z > 0 else WATER_LINE, width=1)
            draw.text((13, row - 6), f"{z:+d} m", fill=GRID if z > 0 else SKY, font=font)
    draw.line((0, water_row, world_w, water_row), fill=WATER_LINE, width=2)
    for x in (-xy_bound, xy_bound):  # the envelope's sides
        c, _ = to_px(x, 0.0)
        draw.line((c, to_px(0, z_max)[1], c, to_px(0, z_min)[1]), fill=GRID, width=1)
    draw.rectangle((world_w, 0, width, height), fill=PANEL)
    draw.line((world_w, 0, world_w, height), fill=GRID, width=1)
    x0, y = world_w + 12, 12
    for k, label in enumerate(("t", "water", "x", "z")):
        draw.text((x0, y + 16 * k), label, fill=TEXT, font=font)
    draw.text((x0, y + 64), "target", fill=TARGET, font=font)
    top, bar_w, bar_h = y + 96, _BAR_W, _BAR_H
    draw.text((x0, top - 16), "rotor forces", fill=TEXT, font=font)
    for i in range(4):
        c = x0 + i * (bar_w + 10)
        draw.rectangle((c, top, c + bar_w, top + bar_h), outline=GRID, fill=(250, 250, 250))
        draw.text((c + 4, top + bar_h + 4), f"F{i + 1}", fill=TEXT, font=font)
    draw.text((x0, top + bar_h + 20), f"full scale {max_rotor_force:.0f} N", fill=TEXT,
              font=font)
    return img


def render_side_view(view: SideView, width: int = FRAME_SIZE[0],
                     height: int = FRAME_SIZE[1]) -> np.ndarray:
    """One frame of the vehicle seen from the side (camera on -y, looking along +y).

    Returns:
        ``(height, width, 3)`` uint8 frame.
    """
    world_w = width - PANEL_WIDTH
    if world_w < 16 or height < 16:
        raise ValueError(f"frame size {width}x{height} px is too small (the panel takes "
                         f"{PANEL_WIDTH} px)")
    to_px, scale = world_to_pixel(view, world_w, height)
    img = _background(width, height, float(view.xy_bound), float(view.z_min),
                      float(view.z_max), float(view.max_rotor_force)).copy()
    draw = ImageDraw.Draw(img)
    font = _font()

    def line(p0, p1, width_m: float, color) -> None:
        (c0, r0), (c1, r1) = to_px(p0[0], p0[2]), to_px(p1[0], p1[2])
        draw.line((c0, r0, c1, r1), fill=color, width=max(1, round(width_m * scale)))

    t = np.asarray(view.target, dtype=float)
    tc, tr = to_px(t[0], t[2])
    arm_px = 0.08 * scale
    draw.line((tc - arm_px, tr, tc + arm_px, tr), fill=TARGET, width=2)
    draw.line((tc, tr - arm_px, tc, tr + arm_px), fill=TARGET, width=2)
    draw.ellipse((tc - arm_px, tr - arm_px, tc + arm_px, tr + arm_px), outline=TARGET, width=1)

    p = np.asarray(view.position, dtype=float)
    r = np.asarray(view.rotmat, dtype=float)
    b1, b2, b3 = r[:, 0], r[:, 1], r[:, 2]
    forces = np.nan_to_num(np.asarray(view.rotor_forces, dtype=float))
    fmax = max(float(view.max_rotor_force), 1e-9)
    hubs = [p + view.arm_length * (x * b1 + y * b2) + MAST * b3 for x, y in ROTOR_POSITIONS]
    far_first = np.argsort([-h[1] for h in hubs])  # larger y is farther from the camera
    near = [i for i in far_first if hubs[i][1] <= p[1]]
    for i in far_first:  # rotors behind the hull, the hull, then the rotors in front
        if i in near:
            continue
        _rotor(line, p, hubs[i], b1, b3, forces[i] / fmax, far=True)
    fw = view.max_water_mass
    frac = view.water_mass / fw if fw > 0 else 0.0
    line(p - HULL_HALF_LENGTH * b1, p + HULL_HALF_LENGTH * b1, 2 * HULL_RADIUS, hull_color(frac))
    for i in near:
        _rotor(line, p, hubs[i], b1, b3, forces[i] / fmax, far=False)
    _readout(draw, font, view, forces, world_w, width, height)
    return np.asarray(img, dtype=np.uint8)


def _rotor(line, p, hub, b1, b3, fraction: float, far: bool) -> None:
    line(p, hub, 0.02, ARM)
    line(hub - ROTOR_HALF_SPAN * b1, hub + ROTOR_HALF_SPAN * b1, 0.03,
         ROTOR_FAR if far else ROTOR)
    f = float(np.clip(fraction, 0.0, 1.0))
    if f > 0:
        line(hub, hub + FORCE_ARROW * f * b3, 0.025, FORCE)


def _readout(draw: ImageDraw.ImageDraw, font, view: SideView, forces: np.ndarray,
             left: int, width: int, height: int) -> None:
    """The panel's values (its labels are in the background): time, water aboard,
    position, target height and the rotor forces as bars."""
    x0, y = left + 12 + 44, 12
    p = np.asarray(view.position, dtype=float)
    for k, text in enumerate((f"{view.time:6.2f} s", f"{view.water_mass:6.2f} kg",
                              f"{p[0]:+6.2f} m", f"{p[2]:+6.2f} m")):
        draw.text((x0, y + 16 * k), text, fill=TEXT, font=font)
    draw.text((x0, y + 64), f"{view.target[2]:+6.2f} m", fill=TARGET, font=font)
    top = y + 96
    fmax = max(float(view.max_rotor_force), 1e-9)
    for i, f in enumerate(forces):
        c = left + 12 + i * (_BAR_W + 10)
        h = float(np.clip(f / fmax, 0.0, 1.0)) * _BAR_H
        if h > 0:
            draw.rectangle((c, top + _BAR_H - h, c + _BAR_W, top + _BAR_H), fill=FORCE)


def render_env(sim: TakeoffSimulation, i: int) -> np.ndarray:
    """Side view of env ``i`` of a simulation, ``(H, W, 3)`` uint8."""
    x = sim.state[i : i + 1]
    commanded = sim.forces_from_action(np.clip(sim.prev_action, -1.0, 1.0))
    lim = sim.termination
    view = SideView(
        position=x[0, POS], rotmat=quat_to_rotmat(x[:, QUAT])[0], target=sim.target[i],
        arm_length=sim.vehicle.arm_length, rotor_forces=sim.rotor_forces(commanded)[i],
        max_rotor_force=sim.vehicle.max_rotor_force, water_mass=float(sim.water_mass()[i]),
        max_water_mass=sim.vehicle.max_water_mass, time=float(sim.time[i]),
        xy_bound=lim.xy_bound, z_min=lim.z_min, z_max=lim.z_max)
    return render_side_view(view)
