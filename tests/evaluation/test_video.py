"""Side-by-side canvases and the MP4 writer."""

from __future__ import annotations

import numpy as np
import pytest

from hauq_env.evaluation.video import LABEL_HEIGHT, side_by_side, write_mp4


def _frames(n: int, value: int, shape=(48, 64, 3)):
    return [np.full(shape, value + i, dtype=np.uint8) for i in range(n)]


def test_shorter_episodes_hold_their_last_frame():
    canvases = list(side_by_side({"a": _frames(3, 0), "b": iter(_frames(5, 100))}))
    assert len(canvases) == 5
    assert canvases[0].shape == (LABEL_HEIGHT + 48, 128, 3)
    body = LABEL_HEIGHT + 10
    assert [int(c[body, 0, 0]) for c in canvases] == [0, 1, 2, 2, 2]
    assert [int(c[body, 64, 0]) for c in canvases] == [100, 101, 102, 103, 104]
    assert not np.array_equal(canvases[2][:LABEL_HEIGHT, :64], canvases[3][:LABEL_HEIGHT, :64])


@pytest.mark.parametrize("frames, fragment", [
    ({}, "at least one policy"),
    ({"a": []}, "has no frames"),
    ({"a": _frames(2, 0), "b": _frames(2, 0, (48, 32, 3))}, "frames of one size"),
])
def test_bad_frame_sets_are_refused(frames, fragment):
    with pytest.raises(ValueError, match=fragment):
        list(side_by_side(frames))


def test_write_mp4_writes_every_frame_atomically(tmp_path):
    import imageio.v2 as imageio

    path = tmp_path / "v.mp4"
    assert write_mp4(path, iter(_frames(30, 10, (64, 96, 3))), fps=25) == 30
    with imageio.get_reader(str(path)) as reader:
        assert reader.count_frames() == 30 and reader.get_meta_data()["fps"] == 25.0
    with pytest.raises(ValueError, match="no frames"):
        write_mp4(tmp_path / "empty.mp4", iter([]), fps=25)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.mp4"]  # no temporary left
