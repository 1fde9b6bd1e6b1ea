"""CleanRL's ppo_continuous_action.py env construction, with the module-qualified env id
and the one change Gymnasium 1.x needs (docs/integrations.md). CleanRL is a set of
scripts, not a package; its make_env is restated here with that change."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from tests.clients.commands import PAGE


def make_env(env_id, idx, capture_video, run_name, gamma):
    """CleanRL's make_env (ppo_continuous_action.py) with Gymnasium 1.x's
    TransformObservation signature."""

    def thunk():
        if capture_video and idx == 0:
            env = gym.make(env_id, render_mode="rgb_array")
            env = gym.wrappers.RecordVideo(env, f"videos/{run_name}")
        else:
            env = gym.make(env_id)
        env = gym.wrappers.FlattenObservation(env)
        env = gym.wrappers.RecordEpisodeStatistics(env)
        env = gym.wrappers.ClipAction(env)
        env = gym.wrappers.NormalizeObservation(env)
        env = gym.wrappers.TransformObservation(env, lambda obs: np.clip(obs, -10, 10),
                                                env.observation_space)
        env = gym.wrappers.NormalizeReward(env, gamma=gamma)
        env = gym.wrappers.TransformReward(env, lambda reward: np.clip(reward, -10, 10))
        return env

    return thunk


def test_cleanrl_env_construction_with_the_module_qualified_id():
    assert "--env-id hauq_env:HAUQTakeoff-v0" in PAGE.read_text()
    envs = gym.vector.SyncVectorEnv([make_env("hauq_env:HAUQTakeoff-v0", i, False, "t", 0.99)
                                     for i in range(2)])
    assert isinstance(envs.single_action_space, gym.spaces.Box)
    obs, _ = envs.reset(seed=1)
    episodes = 0
    rng = np.random.default_rng(0)
    for _ in range(700):
        obs, reward, term, trunc, infos = envs.step(rng.uniform(-1, 1, (2, 4)))
        assert np.isfinite(obs).all() and np.isfinite(reward).all()
        assert "final_info" not in infos  # Gymnasium 1.x: NEXT_STEP has no final_info
        if "episode" in infos:
            episodes += int(infos["_episode"].sum())
    assert episodes >= 2  # the statistics CleanRL logs, under infos["episode"]


def test_the_unchanged_transform_observation_call_fails_on_gymnasium_1():
    import pytest

    env = gym.make("hauq_env:HAUQTakeoff-v0")
    with pytest.raises(TypeError):
        gym.wrappers.TransformObservation(env, lambda obs: obs)  # CleanRL's 0.29 call
