"""The native vector env's infos are what Gymnasium's SyncVectorEnv builds from single envs
with the same seeds: the same keys, masks, dtypes and values (masked rows zero or None, no
stale values), nested dicts included, in every autoreset mode."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv


def _assert_same(a: dict, b: dict, where: str) -> None:
    assert sorted(a) == sorted(b), (where, sorted(set(a) ^ set(b)))
    for key in a:
        va, vb = a[key], b[key]
        if isinstance(va, dict):
            _assert_same(va, vb, f"{where}.{key}")
        elif key == "final_obs":
            for x, y in zip(va, vb, strict=True):
                assert (x is None and y is None) or np.array_equal(x, y), (where, key)
        else:
            va, vb = np.asarray(va), np.asarray(vb)
            assert va.shape == vb.shape, (where, key, va.shape, vb.shape)
            if va.dtype == object or vb.dtype == object:
                assert va.tolist() == vb.tolist(), (where, key, va, vb)
            else:
                assert va.dtype == vb.dtype, (where, key, va.dtype, vb.dtype)
                np.testing.assert_array_equal(va, vb, err_msg=f"{where}.{key}")


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
@pytest.mark.parametrize("scenario", ["randomized", "physical"])
def test_vector_infos_equal_sync_vector_env(mode, scenario):
    n, steps = 4, 40
    sync = SyncVectorEnv([lambda: gym.make("HAUQTakeoff-v0", scenario=scenario,
                                           max_episode_steps=9) for _ in range(n)],
                         autoreset_mode=mode)
    native = gym.make_vec("HAUQTakeoff-v0", num_envs=n, vectorization_mode="vector_entry_point",
                          scenario=scenario, max_episode_steps=9, autoreset_mode=mode)
    _, ia = sync.reset(seed=10)
    _, ib = native.reset(seed=10)
    _assert_same(ia, ib, "reset")
    rng = np.random.default_rng(0)
    ends = 0
    for t in range(steps):
        # strong random commands: crashes and time limits at different steps per env
        action = rng.uniform(-1.0, 1.0, size=(n, 4)).astype(np.float32) * (t % 7 < 4)
        ra, rb = sync.step(action), native.step(action)
        for k in range(4):
            np.testing.assert_array_equal(ra[k], rb[k])
        _assert_same(ra[4], rb[4], f"step {t}")
        ends += int(np.sum(ra[2] | ra[3]))
    assert ends >= n  # episodes ended, so autoreset rows were compared


@pytest.mark.parametrize("scenario", ["randomized", "physical"])
def test_disabled_autoreset_with_reset_mask_equals_sync_vector_env(scenario):
    """AutoresetMode.DISABLED: the caller resets finished envs with a reset mask (fresh
    seeds for some, the envs' own generators for others); observations, rewards, flags and
    infos equal SyncVectorEnv's, and stepping a finished env is refused."""
    n = 4
    mode = AutoresetMode.DISABLED
    sync = SyncVectorEnv([lambda: gym.make("HAUQTakeoff-v0", scenario=scenario,
                                           max_episode_steps=9) for _ in range(n)],
                         autoreset_mode=mode)
    native = gym.make_vec("HAUQTakeoff-v0", num_envs=n, vectorization_mode="vector_entry_point",
                          scenario=scenario, max_episode_steps=9, autoreset_mode=mode)
    ra, rb = sync.reset(seed=3), native.reset(seed=3)
    np.testing.assert_array_equal(ra[0], rb[0])
    _assert_same(ra[1], rb[1], "reset")
    rng = np.random.default_rng(1)
    resets = 0
    for t in range(40):
        action = rng.uniform(-1.0, 1.0, size=(n, 4)).astype(np.float32) * (t % 7 < 4)
        ra, rb = sync.step(action), native.step(action)
        for k in range(4):
            np.testing.assert_array_equal(ra[k], rb[k])
        _assert_same(ra[4], rb[4], f"step {t}")
        done = ra[2] | ra[3]
        if done.any():
            if resets == 0:
                with pytest.raises(gym.error.ResetNeeded, match="reset_mask"):
                    native.step(action)
            seed = [100 + t + i if i % 2 else None for i in range(n)]  # seeded and not
            ra = sync.reset(seed=seed, options={"reset_mask": done.copy()})
            rb = native.reset(seed=seed, options={"reset_mask": done.copy()})
            np.testing.assert_array_equal(ra[0], rb[0])
            _assert_same(ra[1], rb[1], f"partial reset {t}")
            resets += 1
    assert resets >= 2


@pytest.mark.parametrize("mask, error, fragment", [
    ([True, False], TypeError, "must be a numpy array"),
    (np.ones(3, dtype=bool), ValueError, "must have shape `(2,)`"),
    (np.ones(2, dtype=int), TypeError, "must have `dtype=np.bool_`"),
    (np.zeros(2, dtype=bool), ValueError, "at least one True value"),
])
def test_bad_reset_mask_is_refused(mask, error, fragment):
    from hauq_env.envs.vector import HAUQTakeoffVectorEnv

    env = HAUQTakeoffVectorEnv(2, autoreset_mode="Disabled")
    env.reset(seed=0)
    with pytest.raises(error) as err:
        env.reset(options={"reset_mask": mask})
    assert fragment in str(err.value)
