"""Videos of evaluation episodes: several policies' frames side by side, as MP4.

The frames are drawn by the env's renderer (:mod:`hauq_env.envs.rendering`) from a
recorded :class:`~hauq_env.evaluation.metrics.Trajectory`: the video shows exactly the
episode that was scored, one frame per control step. MP4 is written with imageio's
ffmpeg plugin and the static ffmpeg binary of ``imageio-ffmpeg`` (H.264, yuv420p: plays
in browsers and players; the ``veryfast`` preset, about 4x faster than the default).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from hauq_env.envs.rendering import SideView, render_side_view
from hauq_env.evaluation.metrics import Trajectory
from hauq_env.fileio import atomic_save
from hauq_env.params import TerminationParams
from hauq_env.sim.rotations import quat_from_euler, quat_to_rotmat

__all__ = ["trajectory_frames", "side_by_side", "write_mp4", "LABEL_HEIGHT"]

#: Height of the label strip above each panel [px] (keeps 480-px frames a multiple of 16).
LABEL_HEIGHT = 32
_BACKGROUND = (250, 250, 250)
_TEXT = (20, 20, 20)


def trajectory_frames(traj: Trajectory, arm_length: float, max_water_mass: float,
                      limits: TerminationParams | None = None) -> Iterator[np.ndarray]:
    """The side-view frame of every step of a recorded episode (drawn lazily).

    Args:
        traj: the episode.
        arm_length: rotor arm l [m] (the vehicle's nominal one).
        max_water_mass: most water aboard [kg] (the hull colour's scale).
        limits: the episode's termination limits (the camera's envelope); defaults.
    """
    lim = limits or TerminationParams()
    rot = quat_to_rotmat(quat_from_euler(np.asarray(traj.attitude, dtype=float)))
    for k in range(len(traj.time)):
        yield render_side_view(SideView(
            position=traj.position[k], rotmat=rot[k], target=traj.target,
            arm_length=arm_length, rotor_forces=traj.rotor_forces[k],
            max_rotor_force=traj.max_rotor_force, water_mass=float(traj.water_mass[k]),
            max_water_mass=max_water_mass, time=float(traj.time[k]),
            xy_bound=lim.xy_bound, z_min=lim.z_min, z_max=lim.z_max))


def _label(text: str, width: int) -> np.ndarray:
    img = Image.new("RGB", (width, LABEL_HEIGHT), _BACKGROUND)
    ImageDraw.Draw(img).text((8, 10), text, fill=_TEXT, font=ImageFont.load_default())
    return np.asarray(img, dtype=np.uint8)


def side_by_side(frames: Mapping[str, Iterable[np.ndarray]]) -> Iterator[np.ndarray]:
    """One canvas per time step: each policy's frame under its name, left to right.

    The frames are consumed lazily (one per policy in memory). Episodes that ended early
    (a crash) hold their last frame, labelled "episode ended".

    Args:
        frames: policy name -> its episode's frames, each ``(H, W, 3)`` uint8, all of
            one size.

    Yields:
        ``(LABEL_HEIGHT + H, len(frames) * W, 3)`` uint8 canvases, as many as the longest
        episode has frames.

    Raises:
        ValueError: no policies, an episode without frames, or frames of different sizes.
    """
    if not frames:
        raise ValueError("side_by_side needs the frames of at least one policy")
    streams = {name: iter(seq) for name, seq in frames.items()}
    last: dict[str, np.ndarray] = {}
    for name, it in streams.items():
        first = next(it, None)
        if first is None:
            raise ValueError(f"side_by_side: the episode of {name!r} has no frames")
        last[name] = first
    shapes = {f.shape for f in last.values()}
    if len(shapes) != 1:
        raise ValueError(f"every policy needs frames of one size; got sizes {sorted(shapes)}")
    (_, w, _), = shapes
    labels = {name: _label(name, w) for name in frames}
    ended = {name: _label(f"{name} (episode ended)", w) for name in frames}
    live = dict.fromkeys(frames, True)
    while True:
        yield np.concatenate([np.concatenate([labels[n] if live[n] else ended[n], last[n]],
                                             axis=0) for n in frames], axis=1)
        for name, it in streams.items():
            if live[name]:
                nxt = next(it, None)
                if nxt is None:
                    live[name] = False
                elif nxt.shape != last[name].shape:
                    raise ValueError(f"side_by_side: {name!r} changed its frame size")
                else:
                    last[name] = nxt
        if not any(live.values()):
            return


def write_mp4(path: Path | str, frames: Iterator[np.ndarray] | Sequence[np.ndarray],
              fps: float) -> int:
    """Write ``frames`` as an H.264 MP4 (atomically: a temporary file, then a rename).

    Returns:
        The number of frames written.

    Raises:
        ValueError: no frames.
    """
    import imageio.v2 as imageio

    count = 0

    def write(tmp: Path) -> None:
        nonlocal count
        with imageio.get_writer(str(tmp), format="FFMPEG", fps=fps, codec="libx264",
                                pixelformat="yuv420p", macro_block_size=16,
                                ffmpeg_log_level="error",
                                ffmpeg_params=["-preset", "veryfast"]) as writer:
            for frame in frames:
                writer.append_data(frame)
                count += 1
        if count == 0:
            raise ValueError(f"{path}: no frames to write")

    atomic_save(path, write)  # the temporary name keeps .mp4 (ffmpeg picks the format)
    return count
