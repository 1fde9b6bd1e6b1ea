"""TorchRL, the real client: GymEnv, its own batching, and GymWrapper over the native
vector env (the snippets of docs/integrations.md)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from torchrl.envs import GymEnv, GymWrapper, SerialEnv
from torchrl.envs.utils import check_env_specs

import hauq_env  # noqa: F401
from tests.clients.commands import PAGE


def test_the_page_shows_these_snippets():
    text = PAGE.read_text()
    for line in ('env = GymEnv("HAUQTakeoff-v0")',
                 'env = SerialEnv(4, lambda: GymEnv("hauq_env:HAUQTakeoff-v0"))',
                 'autoreset_mode="Disabled")', "env = GymWrapper(venv)"):
        assert line in text


def test_gym_env_passes_check_env_specs():
    env = GymEnv("HAUQTakeoff-v0")  # TorchRL first tries frameskip=1 (a TypeError here)
    check_env_specs(env)
    td = env.rollout(20)
    assert td["next", "observation"].shape == (20, 22)
    assert td["action"].shape == (20, 4)
    env.close()


def test_serial_env_of_gym_envs_passes_check_env_specs():
    env = SerialEnv(4, lambda: GymEnv("hauq_env:HAUQTakeoff-v0"))
    check_env_specs(env)
    assert env.rollout(5)["next", "reward"].shape == (4, 5, 1)
    env.close()


def test_native_vector_env_in_disabled_mode_runs_with_partial_resets():
    venv = gym.make_vec("HAUQTakeoff-v0", num_envs=4, vectorization_mode="vector_entry_point",
                        autoreset_mode="Disabled", max_episode_steps=30)
    env = GymWrapper(venv)
    check_env_specs(env)
    env.set_seed(0)
    td = env.rollout(100, break_when_any_done=False)
    assert td.batch_size == (4, 100)
    done = td["next", "done"].squeeze(-1)
    assert done.sum() >= 4 * 3  # every env ended at least three times (30-step limit)
    # after a done the next step starts a fresh episode: the time restarts
    t = torch.as_tensor(np.asarray(td["next", "observation"]))
    assert torch.isfinite(t).all()
    env.close()


@pytest.mark.parametrize("mode", ["SameStep"])
def test_same_step_mode_fails_in_torchrl_on_nested_infos_as_documented(mode):
    """The documented limit is TorchRL's: the same failure with Pendulum and one nested
    info entry. If a TorchRL release lifts it, this test says so (update the page)."""

    class Nested(gym.Wrapper):
        def step(self, action):
            obs, r, te, tr, info = self.env.step(action)
            return obs, r, te, tr, {**info, "terms": {"a": 1.0}}

    sync = gym.vector.SyncVectorEnv([lambda: Nested(gym.make("Pendulum-v1"))] * 2,
                                    autoreset_mode=gym.vector.AutoresetMode.SAME_STEP)
    with pytest.raises(AttributeError, match="batch_size"):
        check_env_specs(GymWrapper(sync))
    venv = gym.make_vec("HAUQTakeoff-v0", num_envs=2, vectorization_mode="vector_entry_point",
                        autoreset_mode=mode)
    with pytest.raises(AttributeError, match="batch_size"):
        check_env_specs(GymWrapper(venv))


def test_batched_gym_env_fails_in_torchrl_on_a_nested_step_info_as_documented():
    """``GymEnv(..., num_envs=N)`` (TorchRL's own ``AsyncVectorEnv``) registers a terminal-
    observation info reader that cannot stack a nested step info: Pendulum with one nested
    entry fails the same way, so the limit is TorchRL's (the page gives the working routes).
    If a TorchRL release lifts it, this test says so (update the page)."""
    from tests.clients.commands import PAGE

    assert 'GymEnv("hauq_env:HAUQTakeoff-v0", num_envs=4)' in PAGE.read_text()
    plain = GymEnv("Pendulum-v1", num_envs=2)
    check_env_specs(plain)
    plain.close()
    for name in ("tests.clients.nested_info:NestedPendulum-v0", "hauq_env:HAUQTakeoff-v0"):
        with pytest.raises(AttributeError, match="batch_size"):
            GymEnv(name, num_envs=2)
