"""Training across scenarios and both physics models: the mixed vector env (env ``i``
flies scenario ``i mod m``) against single envs, its seeding, autoreset, infos and
replay, and the SB3 adapter over it against ``DummyVecEnv``."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import DummyVecEnv

from agents.vec_env import SB3VecEnvAdapter
from hauq_env import ENV_ID
from hauq_env.envs.mixed import HAUQTakeoffMixedVectorEnv, make_vector_env, scatter_infos
from hauq_env.envs.vector import HAUQTakeoffVectorEnv
from hauq_env.scenarios import SCENARIO_MIXES, make_scenario, make_scenarios, mixture_of
from tests.vec_compare import assert_same_vec_envs

MIX = ("randomized", "physical-gusty", "nominal")


def _row(info: dict, i: int) -> dict:
    """Env ``i``'s entries of a vector info (those its masks give), nested dicts too."""
    out = {}
    for k, v in info.items():
        if k.startswith("_") or not info["_" + k][i]:
            continue
        out[k] = _row(v, i) if isinstance(v, dict) else v[i]
    return out


def _assert_same(a, b, path=""):
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            _assert_same(a[k], b[k], f"{path}.{k}")
    else:
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=path)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_env_i_is_the_single_env_of_its_scenario_seeded_seed_plus_i(mode):
    n = 7
    env = HAUQTakeoffMixedVectorEnv(n, MIX, autoreset_mode=mode)
    singles = [gym.make(ENV_ID, scenario=MIX[i % 3]) for i in range(n)]
    obs, info = env.reset(seed=100)
    first = [e.reset(seed=100 + i) for i, e in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.stack([o for o, _ in first]))
    for i, (_, info_s) in enumerate(first):
        row = _row(info, i)
        assert row["scenario_params"].pop("scenario") == MIX[i % 3]
        _assert_same(row, info_s)  # the model's own parameters only, no other's
    rng = np.random.default_rng(0)
    ended = np.zeros(n, dtype=bool)
    for _ in range(300):
        a = rng.uniform(-0.3, 0.5, (n, 4)).astype(np.float32)
        obs, rew, term, trunc, info = env.step(a)
        for i, e in enumerate(singles):
            if ended[i]:
                continue  # a single env does not autoreset: compare to the first end
            o, r, t, u, info_s = e.step(a[i])
            done = t or u
            if mode == AutoresetMode.SAME_STEP and done:
                np.testing.assert_array_equal(info["final_obs"][i], o)
                _assert_same(_row(info["final_info"], i), info_s)
            else:
                np.testing.assert_array_equal(obs[i], o)
                _assert_same(_row(info, i), info_s)
            assert rew[i] == r and term[i] == t
            ended[i] = done
    assert ended.all()


def test_a_reset_names_the_scenario_and_its_record_replays_the_episode():
    env = HAUQTakeoffMixedVectorEnv(4, ("uneven-drainage", "physical"))
    obs, info = env.reset(seed=5)
    for i in range(4):
        row = _row(info, i)["scenario_params"]
        name = row.pop("scenario")
        assert name == ("uneven-drainage", "physical")[i % 2]
        record = {k: float(v) for k, v in row.items()}
        cls = type(make_scenario(name))
        replay = gym.make(ENV_ID, scenario=name, **cls.overrides_from_record(record))
        o, info_r = replay.reset(seed=5 + i)
        assert info_r["scenario_params"] == record  # every drawn parameter fixed by it
        if name == "uneven-drainage":  # no sensor noise: the same first observation
            np.testing.assert_array_equal(o, obs[i])


def test_reset_mask_resets_only_those_envs():
    env = HAUQTakeoffMixedVectorEnv(4, ("randomized", "physical"),
                                    autoreset_mode=AutoresetMode.DISABLED)
    obs0, _ = env.reset(seed=0)
    a = np.zeros((4, 4), dtype=np.float32)
    obs1, *_ = env.step(a)
    mask = np.array([False, True, False, False])
    obs2, info = env.reset(seed=50, options={"reset_mask": mask})
    np.testing.assert_array_equal(obs2[~mask], obs1[~mask])
    single = gym.make(ENV_ID, scenario="physical")
    np.testing.assert_array_equal(obs2[1], single.reset(seed=51)[0])
    assert info["_scenario_params"].tolist() == mask.tolist()
    assert info["scenario_params"]["scenario"][1] == "physical"


def test_sb3_adapter_over_a_mixture_behaves_like_dummy_vec_env():
    n = 4
    ours = SB3VecEnvAdapter(n, max_episode_steps=15, scenario="randomized+physical")
    ref = DummyVecEnv([lambda s=s: gym.make(ENV_ID, scenario=s, max_episode_steps=15)
                       for s in ("randomized", "physical") * 2])
    rng = np.random.default_rng(0)
    ends = assert_same_vec_envs(
        ours, ref, lambda _: rng.uniform(-1, 1, size=(n, 4)).astype(np.float32), 40, seed=11)
    assert ends >= n


def test_observations_and_actions_mean_the_same_in_both_models():
    """Same observation space and layout, same action space: one policy flies both."""
    paper, physical = (HAUQTakeoffVectorEnv(1, s) for s in ("randomized", "physical"))
    assert paper.single_observation_space == physical.single_observation_space
    assert paper.single_action_space == physical.single_action_space
    assert paper.sim.vehicle.max_rotor_force == physical.sim.vehicle.max_rotor_force
    f = np.array([[-1.0, 0.0, 0.5, 1.0]])
    np.testing.assert_array_equal(paper.sim.forces_from_action(f),
                                  physical.sim.forces_from_action(f))


def test_mixture_names_and_their_errors():
    assert mixture_of("both-models") == SCENARIO_MIXES["both-models"]
    assert mixture_of("randomized + physical") == ("randomized", "physical")
    assert mixture_of("randomized") is None
    assert len(SCENARIO_MIXES["all-scenarios"]) == 10
    assert len(make_scenarios("all-scenarios")) == 10
    with pytest.raises(ValueError, match="'nope' is not a scenario"):
        mixture_of("randomized+nope")
    with pytest.raises(ValueError, match="names a scenario twice"):
        mixture_of("physical+physical")
    with pytest.raises(ValueError, match="at least the 3 scenarios"):
        HAUQTakeoffMixedVectorEnv(2, MIX)
    env = HAUQTakeoffMixedVectorEnv(4, ("randomized", "physical"))
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action has shape \(4, 3\); expected \(4, 4\)"):
        env.step(np.zeros((4, 3), dtype=np.float32))
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(np.full((4, 4), np.nan, dtype=np.float32))
    assert isinstance(make_vector_env(2, "randomized"), HAUQTakeoffVectorEnv)
    assert isinstance(make_vector_env(2, "both-models"), HAUQTakeoffMixedVectorEnv)


def test_scatter_refuses_a_key_of_two_shapes():
    a = ({"x": np.zeros((1, 3)), "_x": np.ones(1, dtype=bool)}, np.array([0]))
    b = ({"x": np.zeros((1, 2)), "_x": np.ones(1, dtype=bool)}, np.array([1]))
    with pytest.raises(ValueError, match=r"info\['x'\] has per-env shape"):
        scatter_infos([a, b], 2)
