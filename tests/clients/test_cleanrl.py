"""CleanRL's continuous-action PPO env set-up on the module-qualified env id, with the one
change Gymnasium 1.x needs (docs/integrations.md). CleanRL is a set of single-file
scripts, not a package: its wrapper chain is rebuilt here from the list of wrappers its
``ppo_continuous_action.py`` applies, in that order."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from tests.clients.commands import PAGE

W = gym.wrappers
#: The wrapper chain of CleanRL's ppo_continuous_action.py, innermost first; the
#: observation clip passes the observation space, as Gymnasium 1.x requires.
CHAIN = (
    W.FlattenObservation,
    W.RecordEpisodeStatistics,
    W.ClipAction,
    W.NormalizeObservation,
    lambda env: W.TransformObservation(env, lambda o: np.clip(o, -10, 10), env.observation_space),
    lambda env: W.NormalizeReward(env, gamma=0.99),
    lambda env: W.TransformReward(env, lambda r: np.clip(r, -10, 10)),
)


def make_env(env_id: str):
    def build() -> gym.Env:
        env = gym.make(env_id)
        for wrap in CHAIN:
            env = wrap(env)
        return env

    return build


def test_cleanrl_env_construction_with_the_module_qualified_id():
    assert "--env-id hauq_env:HAUQTakeoff-v0" in PAGE.read_text()
    envs = gym.vector.SyncVectorEnv([make_env("hauq_env:HAUQTakeoff-v0") for _ in range(2)])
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
