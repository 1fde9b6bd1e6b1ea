"""PerEnv values: each env of a batch replays its own recorded draw, as the evaluation's
quiet run on the native vector env needs."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import hauq_env  # noqa: F401
from hauq_env.envs.vector import HAUQTakeoffVectorEnv
from hauq_env.scenarios import PerEnv, make_scenario


@pytest.mark.parametrize("scenario", ["randomized", "physical-sea-state-2"])
def test_per_env_replay_equals_single_env_replays(scenario):
    seeds = [3, 4, 5]
    venv = HAUQTakeoffVectorEnv(3, scenario)
    _, info = venv.reset(seed=seeds)
    records = [{k: float(v[i]) for k, v in info["scenario_params"].items()
                if not k.startswith("_")} for i in range(3)]
    cls = type(make_scenario(scenario))
    off = cls.DISTURBANCES_OFF
    replay = HAUQTakeoffVectorEnv(3, scenario, **{**cls.overrides_from_records(records), **off})
    obs_v, info_v = replay.reset(seed=seeds)
    actions = np.full((3, 4), 0.2, dtype=np.float32)
    steps_v = [replay.step(actions) for _ in range(30)]
    for i, s in enumerate(seeds):
        single = gym.make("HAUQTakeoff-v0", scenario=scenario,
                          **{**cls.overrides_from_record(records[i]), **off})
        obs, info_s = single.reset(seed=s)
        np.testing.assert_array_equal(obs, obs_v[i])
        assert info_s["scenario_params"] == {k: float(v[i]) for k, v in
                                             info_v["scenario_params"].items()
                                             if not k.startswith("_")}
        for step in steps_v:
            o, r, *_ = single.step(actions[i])
            np.testing.assert_array_equal(o, step[0][i])
            assert r == step[1][i]


def test_fields_equal_in_every_record_stay_plain_values():
    cls = type(make_scenario("randomized"))
    venv = HAUQTakeoffVectorEnv(2, "randomized")
    _, info = venv.reset(seed=0)
    records = [{k: float(v[i]) for k, v in info["scenario_params"].items()
                if not k.startswith("_")} for i in range(2)]
    over = cls.overrides_from_records(records)
    assert isinstance(over["water_mass0"], PerEnv) and len(over["water_mass0"]) == 2
    assert over["target"] == (0.0, 0.0, 0.5)  # the same in both: a plain value


def test_bad_per_env_values_are_refused():
    with pytest.raises(ValueError, match="non-empty tuple"):
        PerEnv(())
    with pytest.raises(ValueError, match="2 entries for 3 envs"):
        HAUQTakeoffVectorEnv(3, "randomized", water_mass0=PerEnv((1.0, 2.0))).reset(seed=0)
    with pytest.raises(ValueError, match="water_mass0"):
        make_scenario("randomized", water_mass0=PerEnv((1.0, -5.0)))  # outside its range
    with pytest.raises(TypeError, match="water_mass0"):
        make_scenario("randomized", water_mass0=PerEnv((1.0, "2")))
    with pytest.raises(ValueError, match="target"):
        HAUQTakeoffVectorEnv(2, "randomized", target=PerEnv(((0, 0, 0.5), (0, 0, 9.0))))


def test_an_autoreset_of_some_envs_takes_their_own_entries():
    """NEXT_STEP autoreset of the envs that ended: each restarts from its own PerEnv entry
    (a crash in env 0 only; the replayed water mass of env 1 must not leak into env 0)."""
    venv = HAUQTakeoffVectorEnv(2, "randomized", water_mass0=PerEnv((1.5, 0.5)),
                                max_episode_steps=500)
    _, info = venv.reset(seed=[0, 1])
    assert info["scenario_params"]["water_mass0"].tolist() == [1.5, 0.5]
    actions = np.array([[-1.0] * 4, [0.0] * 4], dtype=np.float32)  # env 0: rotors off
    for _ in range(400):
        _, _, term, _, info = venv.step(actions)
        if info.get("_scenario_params", np.zeros(2, bool))[0]:
            break  # env 0 was reset (the step after its crash)
    else:
        raise AssertionError("env 0 never crashed")
    assert info["_scenario_params"].tolist() == [True, False]
    assert info["scenario_params"]["water_mass0"][0] == 1.5


def test_one_generator_call_per_env_draws_what_a_call_per_field_draws():
    """Every kind of distribution, mixed with fixed values: the batched draw equals
    ``sample(rng, 1)`` field after field, bit for bit, and leaves the generators in the
    same state."""
    import math

    from hauq_env.scenarios import LogUniform, Uniform, UniformVector, UnitVector
    from hauq_env.scenarios.distributions import _draw_distributions

    fields = {"a": Uniform(0.1, 0.9), "b": 2.0, "c": LogUniform(0.01, 3.0),
              "d": UniformVector((0, -1, 2), (1, 1, 2)), "e": UnitVector(math.pi / 3),
              "f": (1.0, 2.0, 3.0), "g": Uniform(5.0, 5.0)}
    batched_rngs = [np.random.default_rng(s) for s in range(4)]
    single_rngs = [np.random.default_rng(s) for s in range(4)]
    batched = _draw_distributions(fields, batched_rngs)
    assert set(batched) == {"a", "c", "d", "e", "g"}
    for name, value in fields.items():  # field after field, one sample per env
        if name in batched:
            one = np.concatenate([value.sample(rng, 1) for rng in single_rngs])
            np.testing.assert_array_equal(batched[name], one, err_msg=name)
    for a, b in zip(batched_rngs, single_rngs, strict=True):
        assert a.random() == b.random()  # the same number of doubles consumed
