"""The side view: the camera keeps the vehicle in the frame over the whole flight envelope,
and the frame shows the water line, the target, the rotor forces, time and water mass."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hauq_env  # noqa: F401
from hauq_env.envs.rendering import (
    FORCE,
    FRAME_SIZE,
    PANEL_WIDTH,
    TARGET,
    WATER,
    SideView,
    hull_color,
    render_side_view,
    world_to_pixel,
)


def _view(**kw) -> SideView:
    base = dict(position=np.zeros(3), rotmat=np.eye(3), target=np.array([0.0, 0.0, 0.5]),
                arm_length=0.3, rotor_forces=np.full(4, 20.0), max_rotor_force=44.1,
                water_mass=1.0, max_water_mass=2.0, time=1.0)
    return SideView(**{**base, **kw})


def _hull_pixels(frame: np.ndarray, view: SideView) -> np.ndarray:
    frac = view.water_mass / view.max_water_mass
    return np.argwhere((frame == np.array(hull_color(frac), dtype=np.uint8)).all(axis=-1))


def test_a_climb_to_the_top_of_the_envelope_stays_in_the_frame():
    """Full thrust from the water to z = 4 m (the out-of-bounds limit): every frame shows
    the hull whole, away from the frame's edges and left of the panel."""
    env = gym.make("HAUQTakeoff-v0", scenario="nominal", render_mode="rgb_array")
    env.reset(seed=0)
    sim = env.unwrapped.sim
    heights, done = [], False
    while not done:
        _, _, term, trunc, info = env.step(np.full(4, 0.9, dtype=np.float32))
        done = term or trunc
        frame = env.render()
        view_frac = sim.water_mass()[0] / sim.vehicle.max_water_mass
        hull = np.argwhere((frame == np.array(hull_color(view_frac), np.uint8)).all(-1))
        assert len(hull) > 150, info["position"]  # the hull is drawn, not clipped away
        rows, cols = hull[:, 0], hull[:, 1]
        assert rows.min() > 0 and rows.max() < FRAME_SIZE[1] - 1
        assert cols.min() > 0 and cols.max() < FRAME_SIZE[0] - PANEL_WIDTH - 1
        heights.append(info["position"][2])
    assert max(heights) >= 4.0 and term  # it did reach the top (and ended out of bounds)


@pytest.mark.parametrize("x, z, roll", [(-3.0, -2.0, 0.0), (3.0, -2.0, 0.8), (-3.0, 4.0, -0.8),
                                        (3.0, 4.0, 0.0), (0.0, 0.0, 1.0)])
def test_the_envelope_corners_are_in_view(x, z, roll):
    c, s = np.cos(roll), np.sin(roll)
    view = _view(position=np.array([x, 0.0, z]),
                 rotmat=np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]]))
    frame = render_side_view(view)
    hull = _hull_pixels(frame, view)
    assert len(hull) > 150
    assert hull[:, 1].max() < FRAME_SIZE[0] - PANEL_WIDTH - 1 and hull[:, 1].min() > 0
    assert hull[:, 0].min() > 0 and hull[:, 0].max() < FRAME_SIZE[1] - 1


def test_water_line_target_and_force_arrows_are_where_the_state_says():
    view = _view(position=np.array([1.0, 0.0, 2.0]), target=np.array([-1.0, 0.0, 1.5]))
    frame = render_side_view(view)
    to_px, scale = world_to_pixel(view, FRAME_SIZE[0] - PANEL_WIDTH, FRAME_SIZE[1])
    _, water_row = to_px(0.0, 0.0)
    col = 100  # between the envelope side (x = -3 m) and the target
    assert (frame[int(water_row) + 5, col] == WATER).all()  # water below the line
    assert not (frame[int(water_row) - 5, col] == WATER).all()  # sky above
    tc, tr = to_px(-1.0, 1.5)
    patch = frame[int(tr) - 3:int(tr) + 4, int(tc) - 3:int(tc) + 4]
    assert (patch == TARGET).all(-1).any()  # the target mark
    # force arrows: orange pixels above the hubs in the world view, scaled by the force
    world = frame[:, : FRAME_SIZE[0] - PANEL_WIDTH]
    strong = (world == FORCE).all(-1).sum()
    weak = (render_side_view(_view(position=np.array([1.0, 0.0, 2.0]),
                                   rotor_forces=np.full(4, 5.0)))[:, :480] == FORCE
            ).all(-1).sum()
    assert strong > 2 * weak > 0


def test_the_panel_shows_time_water_and_forces():
    a = render_side_view(_view(time=1.0))
    b = render_side_view(_view(time=2.5))
    c = render_side_view(_view(water_mass=0.2))
    d = render_side_view(_view(rotor_forces=np.array([40.0, 5.0, 20.0, 0.0])))
    panel = slice(FRAME_SIZE[0] - PANEL_WIDTH, None)
    assert not np.array_equal(a[:, panel], b[:, panel])  # the time read-out
    assert not np.array_equal(a[:, panel], c[:, panel])  # the water read-out
    bars = (d[:, panel] == FORCE).all(-1).sum(axis=0)  # bar heights per panel column
    assert bars.max() > 0 and len(set(bars[bars > 0])) >= 3  # four different bars


def test_non_finite_forces_draw_without_error():
    frame = render_side_view(_view(rotor_forces=np.array([np.nan, np.inf, 1.0, 2.0])))
    assert frame.shape == (FRAME_SIZE[1], FRAME_SIZE[0], 3)
