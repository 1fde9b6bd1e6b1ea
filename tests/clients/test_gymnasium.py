"""Gymnasium's own vector modes and RecordVideo on the env (docs/integrations.md)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hauq_env  # noqa: F401


@pytest.mark.parametrize("mode", ["vector_entry_point", "sync", "async"])
def test_make_vec_modes_give_the_same_episodes(mode):
    ref = gym.make_vec("HAUQTakeoff-v0", num_envs=2, vectorization_mode="sync")
    env = gym.make_vec("hauq_env:HAUQTakeoff-v0" if mode == "async" else "HAUQTakeoff-v0",
                       num_envs=2, vectorization_mode=mode)
    try:
        np.testing.assert_array_equal(ref.reset(seed=5)[0], env.reset(seed=5)[0])
        action = np.full((2, 4), 0.3, dtype=np.float32)
        for _ in range(10):
            a, b = ref.step(action), env.step(action)
            for k in range(4):
                np.testing.assert_array_equal(a[k], b[k])
    finally:
        env.close()
        ref.close()


def test_record_video_writes_an_mp4_of_the_episode(tmp_path):
    env = gym.wrappers.RecordVideo(gym.make("HAUQTakeoff-v0", render_mode="rgb_array",
                                            max_episode_steps=40), str(tmp_path / "v"),
                                   episode_trigger=lambda e: e == 0)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(np.zeros(4, dtype=np.float32))
        done = term or trunc
    env.close()
    videos = list((tmp_path / "v").glob("*.mp4"))
    assert len(videos) == 1
    import imageio

    with imageio.get_reader(videos[0]) as reader:
        assert reader.count_frames() == 41
