"""Observation history (the env option ``history=k``): its layout, and equality with
stable-baselines3's ``VecFrameStack`` and Gymnasium's ``FrameStackObservation`` over the
one-frame env on the same seeds."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import VecFrameStack

from agents.vec_env import SB3VecEnvAdapter
from hauq_env.envs import task
from hauq_env.envs.history import FrameHistory
from hauq_env.envs.vector import HAUQTakeoffVectorEnv
from tests.vec_compare import assert_same_vec_envs

K = 4


def _actions(rng: np.random.Generator, n: int) -> np.ndarray:
    # wild enough that episodes crash (autoresets inside the run), tame enough to fly a bit
    return rng.uniform(-0.6, 0.9, (n, 4)).astype(np.float32)


@pytest.mark.parametrize("scenario", ["randomized", "physical"])
def test_adapter_history_equals_vec_frame_stack_over_the_one_frame_env(scenario):
    ours = SB3VecEnvAdapter(3, scenario=scenario, history=K)
    theirs = VecFrameStack(SB3VecEnvAdapter(3, scenario=scenario), K)
    rng = np.random.default_rng(0)
    ends = assert_same_vec_envs(ours, theirs, lambda _: _actions(rng, 3), 400, seed=7)
    assert ends >= 3  # the comparison crossed episode ends
    assert ours.observation_space.shape == theirs.observation_space.shape == (K * 22,)


def test_single_env_history_equals_gymnasium_frame_stack():
    ours = gym.make("HAUQTakeoff-v0", scenario="physical", history=K)
    theirs = gym.wrappers.FrameStackObservation(gym.make("HAUQTakeoff-v0",
                                                         scenario="physical"), K,
                                                padding_type="zero")
    rng = np.random.default_rng(1)
    for seed in (3, 4):
        o1, _ = ours.reset(seed=seed)
        o2, _ = theirs.reset(seed=seed)
        np.testing.assert_array_equal(o1, np.asarray(o2).reshape(-1))
        done = False
        while not done:
            a = _actions(rng, 1)[0]
            o1, r1, t1, u1, _ = ours.step(a)
            o2, r2, t2, u2, _ = theirs.step(a)
            np.testing.assert_array_equal(o1, np.asarray(o2).reshape(-1))
            assert (r1, t1, u1) == (r2, t2, u2)
            done = t1 or u1
        assert ours.observation_space.contains(o1)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vector_env_history_row_is_the_single_env_with_history(mode):
    n = 3
    venv = HAUQTakeoffVectorEnv(n, "randomized", history=K, autoreset_mode=mode)
    singles = [gym.make("HAUQTakeoff-v0", history=K) for _ in range(n)]
    obs, _ = venv.reset(seed=10)
    single = [e.reset(seed=10 + i)[0] for i, e in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.stack(single))
    rng = np.random.default_rng(2)
    ended = np.zeros(n, dtype=bool)
    for _ in range(200):
        a = _actions(rng, n)
        obs, _, term, trunc, info = venv.step(a)
        for i, e in enumerate(singles):
            if ended[i]:
                continue  # the single env has no autoreset: compare up to the first end
            o, _, t, u, _ = e.step(a[i])
            if mode == AutoresetMode.SAME_STEP and (t or u):
                np.testing.assert_array_equal(info["final_obs"][i], o)
            else:
                np.testing.assert_array_equal(obs[i], o)
            ended[i] = t or u
    assert ended.any()


def test_layout_frames_oldest_first_zeros_before_the_first_step():
    env = gym.make("HAUQTakeoff-v0", history=3)
    plain = gym.make("HAUQTakeoff-v0")
    o, _ = env.reset(seed=0)
    p0, _ = plain.reset(seed=0)
    d = task.OBS_DIM
    assert o.shape == (3 * d,)
    np.testing.assert_array_equal(o[:2 * d], 0.0)
    np.testing.assert_array_equal(o[2 * d:], p0)
    a = np.full(4, 0.1, dtype=np.float32)
    o, *_ = env.step(a)
    p1, *_ = plain.step(a)
    np.testing.assert_array_equal(o[:d], 0.0)
    np.testing.assert_array_equal(o[d:2 * d], p0)
    np.testing.assert_array_equal(o[2 * d:], p1)
    # each frame's previous action is the action before it: a history of actions too
    np.testing.assert_array_equal(o[2 * d:][task.OBS_PREV_ACTION], a)
    # bounds: each frame's own (VecFrameStack np.repeat-s them element-wise instead)
    high = env.observation_space.high
    for j in range(3):
        np.testing.assert_array_equal(high[j * d:(j + 1) * d], plain.observation_space.high)


def test_history_one_is_the_plain_observation():
    a, b = gym.make("HAUQTakeoff-v0", history=1), gym.make("HAUQTakeoff-v0")
    np.testing.assert_array_equal(a.reset(seed=5)[0], b.reset(seed=5)[0])
    assert a.observation_space == b.observation_space


@pytest.mark.parametrize("bad, error", [(0, ValueError), (-2, ValueError), (2.0, TypeError),
                                        (True, TypeError), ("4", TypeError)])
def test_bad_history_is_a_one_line_error_naming_it(bad, error):
    with pytest.raises(error, match=r"history=") as exc:
        gym.make("HAUQTakeoff-v0", history=bad)
    assert "\n" not in str(exc.value)


def test_frame_history_resets_only_the_masked_rows():
    h = FrameHistory(2, 2, 3)
    h.reset(np.ones((2, 3)))
    out = h.push(np.full((2, 3), 2.0))
    np.testing.assert_array_equal(out, [[1, 1, 1, 2, 2, 2]] * 2)
    out = h.reset(np.full((2, 3), 5.0), np.array([False, True]))
    np.testing.assert_array_equal(out, [[1, 1, 1, 2, 2, 2], [0, 0, 0, 5, 5, 5]])
