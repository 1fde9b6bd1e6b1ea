"""The native vector env: same physics as N single envs, autoreset, truncation, infos."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from hauq_env.envs.simulation import PARALLEL_MIN_ENVS
from hauq_env.envs.vector import HAUQTakeoffVectorEnv
from hauq_env.scenarios import overrides_from_record
from hauq_env.sim.termination import code_of

QUIET = {"force_noise_std": 0.0, "rate_noise_std": 0.0}


def make_vec(n: int, **kwargs) -> HAUQTakeoffVectorEnv:
    return gym.make_vec("HAUQTakeoff-v0", num_envs=n, vectorization_mode="vector_entry_point",
                        **kwargs)


def test_make_vec_builds_the_native_vector_env():
    envs = make_vec(8)
    assert isinstance(envs.unwrapped, HAUQTakeoffVectorEnv)
    assert envs.max_episode_steps == 500  # from the registration
    obs, info = envs.reset(seed=0)
    assert obs.shape == (8, 22) and obs.dtype == np.float32
    assert envs.observation_space.shape == (8, 22)
    assert envs.single_action_space.shape == (4,)
    assert info["position"].shape == (8, 3) and info["_position"].all()
    sp = info["scenario_params"]
    assert sp["drain_base"].shape == (8,) and sp["_drain_base"].all()
    assert len(np.unique(sp["drain_base"])) == 8  # per-env draws


def _record_of(info, i):
    return {k: float(v[i]) for k, v in info["scenario_params"].items() if not k.startswith("_")}


@pytest.mark.parametrize("n", [4, PARALLEL_MIN_ENVS + 8])
def test_vector_env_matches_single_envs_given_the_same_episode_parameters(n):
    envs = make_vec(n, **QUIET)
    obs, info = envs.reset(seed=123)
    singles = [gym.make("HAUQTakeoff-v0", **overrides_from_record(_record_of(info, i)))
               for i in range(n)]
    single_obs = np.array([e.reset(seed=i)[0] for i, e in enumerate(singles)])
    np.testing.assert_array_equal(obs, single_obs)
    rng = np.random.default_rng(0)
    for _ in range(120):
        actions = rng.uniform(-0.25, 0.35, size=(n, 4)).astype(np.float32)
        obs, rew, term, trunc, info = envs.step(actions)
        outs = [e.step(actions[i]) for i, e in enumerate(singles)]
        np.testing.assert_array_equal(obs, np.array([o[0] for o in outs]))
        np.testing.assert_array_equal(rew, np.array([o[1] for o in outs]))
        np.testing.assert_array_equal(term, np.array([o[2] for o in outs]))
        np.testing.assert_array_equal(info["water_mass"],
                                      np.array([o[4]["water_mass"] for o in outs]))
        np.testing.assert_array_equal(info["disturbance"],
                                      np.array([o[4]["disturbance"] for o in outs]))
        if term.any():
            break


@pytest.mark.parametrize(("n", "scenario", "limit"),
                         [(5, "randomized", 60), (3, "randomized", 64),
                          (PARALLEL_MIN_ENVS + 3, "paper", 60), (4, "physical", 64),
                          (PARALLEL_MIN_ENVS + 3, "physical-sea-state-2", 60)])
def test_env_i_is_the_single_env_seeded_seed_plus_i(n, scenario, limit):
    """Noise on: per-env generators make env i replay reset(seed=seed + i), autoresets too
    (limit 64: the discarded autoreset step falls on a noise-block refill)."""
    envs = make_vec(n, scenario=scenario, max_episode_steps=limit)
    obs, _ = envs.reset(seed=40)
    singles = [gym.make("HAUQTakeoff-v0", scenario=scenario, max_episode_steps=limit)
               for _ in range(n)]
    np.testing.assert_array_equal(obs, [e.reset(seed=40 + i)[0] for i, e in enumerate(singles)])
    rng = np.random.default_rng(3)
    restart = [False] * n  # NEXT_STEP autoreset, by hand for the single envs
    for _ in range(150):  # crosses two time limits and the 64-step noise blocks
        actions = rng.uniform(-0.3, 0.3, size=(n, 4)).astype(np.float32)
        obs, rew, term, trunc, _ = envs.step(actions)
        outs = []
        for i, e in enumerate(singles):
            if restart[i]:
                o, _ = e.reset()
                restart[i] = False
                outs.append((o, 0.0, False, False))
                continue
            o, r, te, tr, _ = e.step(actions[i])
            restart[i] = te or tr
            outs.append((o, r, te, tr))
        np.testing.assert_array_equal(obs, np.array([o[0] for o in outs]))
        np.testing.assert_array_equal(rew, np.array([o[1] for o in outs]))
        np.testing.assert_array_equal(term, np.array([o[2] for o in outs]))
        np.testing.assert_array_equal(trunc, np.array([o[3] for o in outs]))


def test_vector_reset_seed_list():
    envs = make_vec(3)
    obs, _ = envs.reset(seed=[7, None, 9])
    single = gym.make("HAUQTakeoff-v0")
    np.testing.assert_array_equal(obs[0], single.reset(seed=7)[0])
    np.testing.assert_array_equal(obs[2], single.reset(seed=9)[0])
    with pytest.raises(ValueError, match="seed has 2 entries; expected num_envs=3"):
        envs.reset(seed=[1, 2])


def test_same_seed_same_vector_trajectory():
    def run():
        envs = make_vec(6)
        obs, _ = envs.reset(seed=5)
        rng = np.random.default_rng(1)
        out = [obs]
        for _ in range(80):
            obs, *_ = envs.step(rng.uniform(-1, 1, size=(6, 4)))
            out.append(obs)
        return np.array(out)

    np.testing.assert_array_equal(run(), run())


def _until_done(envs, action):
    for k in range(1, 400):
        obs, rew, term, trunc, info = envs.step(action)
        if term.any() or trunc.any():
            return k, obs, rew, term, trunc, info
    raise AssertionError("no env finished")


def test_next_step_autoreset():
    envs = make_vec(3, scenario="paper")
    envs.reset(seed=0)
    action = np.zeros((3, 4))
    action[1] = -1.0  # env 1 falls and crashes; the others hover-ish
    k, obs, rew, term, trunc, info = _until_done(envs, action)
    assert term.tolist() == [False, True, False]
    assert info["termination"][1] == code_of("too_deep")
    # The next step resets env 1: its reward is 0, flags False, obs is a start obs.
    obs, rew, term, trunc, info = envs.step(action)
    assert rew[1] == 0.0 and not term[1] and not trunc[1]
    np.testing.assert_allclose(obs[1, :3], [0.0, 0.0, -1.0], atol=1e-6)
    assert info["_scenario_params"].tolist() == [False, True, False]
    assert info["time"][1] == 0.0 and info["time"][0] == pytest.approx(0.01 * (k + 1))
    assert not info["_rotor_forces"][1] and info["_rotor_forces"][0]


def test_same_step_autoreset_reports_the_final_observation():
    envs = make_vec(3, scenario="paper", autoreset_mode=AutoresetMode.SAME_STEP)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    envs.reset(seed=0)
    action = np.zeros((3, 4))
    action[2] = -1.0
    _, obs, rew, term, trunc, info = _until_done(envs, action)
    assert term.tolist() == [False, False, True]
    assert info["_final_obs"].tolist() == [False, False, True]
    final = info["final_obs"][2]
    assert final[2] < -1.0  # it had sunk below z_min (relative to the target)
    np.testing.assert_allclose(obs[2, :3], [0.0, 0.0, -1.0], atol=1e-6)  # already reset
    assert info["final_info"]["termination"][2] == code_of("too_deep")
    assert rew[2] == pytest.approx(info["final_info"]["reward_terms"]["crash"][2]
                                   + sum(info["final_info"]["reward_terms"][t][2]
                                         for t in ("position", "precision", "alive", "tilt",
                                                   "rate", "action_change")))
    # main info, as SyncVectorEnv builds it: the reset env's row is its reset info
    assert info["reward_terms"]["_position"].tolist() == [True, True, False]
    assert info["_scenario_params"].tolist() == [False, False, True]
    assert info["final_info"]["reward_terms"]["_position"].tolist() == [False, False, True]
    obs2, rew2, *_ = envs.step(action)
    assert rew2[2] != 0.0  # no wasted step in SAME_STEP mode


def test_vector_truncation():
    envs = make_vec(2, scenario="nominal", max_episode_steps=15)
    envs.reset(seed=0)
    for _ in range(14):
        _, _, term, trunc, _ = envs.step(np.full((2, 4), -0.2))
        assert not trunc.any()
    _, _, term, trunc, _ = envs.step(np.full((2, 4), -0.2))
    assert trunc.all() and not term.any()


def test_vector_bad_arguments():
    envs = make_vec(3)
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(4,\); expected \(3, 4\)"):
        envs.step(np.zeros(4))
    with pytest.raises(ValueError, match="NaN or inf"):
        envs.step(np.full((3, 4), np.nan))
    with pytest.raises(ValueError, match=r"num_envs=0 is outside"):
        HAUQTakeoffVectorEnv(num_envs=0)
    with pytest.raises(ValueError, match=r"autoreset_mode='sometimes' is not supported"):
        HAUQTakeoffVectorEnv(num_envs=2, autoreset_mode="sometimes")
    with pytest.raises(ValueError, match=r"max_episode_steps=0"):
        HAUQTakeoffVectorEnv(num_envs=2, max_episode_steps=0)


def test_vector_render():
    envs = make_vec(2, render_mode="rgb_array")
    envs.reset(seed=0)
    frame = envs.render()
    assert frame.shape == (480, 640, 3)
    single = gym.make("HAUQTakeoff-v0", render_mode="rgb_array")
    single.reset(seed=0)  # env 0 of the vector env is the single env with the same seed
    np.testing.assert_array_equal(frame, single.render())


def test_physical_autoreset_of_one_env_while_the_others_fly_on():
    """One env crashes early (rotors off) and resets while the others are mid-block."""
    n = 6
    envs = make_vec(n, scenario="physical")
    envs.reset(seed=0)
    singles = [gym.make("HAUQTakeoff-v0", scenario="physical") for _ in range(n)]
    for i, e in enumerate(singles):
        e.reset(seed=i)
    restarted, ended = False, [False] * n
    for _ in range(140):  # past the 64-step noise blocks
        actions = np.full((n, 4), 0.02, dtype=np.float32)
        actions[0] = -1.0
        obs, _, term, trunc, _ = envs.step(actions)
        assert np.isfinite(obs).all()
        for i in range(1, n):  # the others are untouched by env 0's resets
            if not ended[i]:
                o, _, te, tr, _ = singles[i].step(actions[i])
                np.testing.assert_array_equal(obs[i], o)
                ended[i] = te or tr
        restarted |= bool(term[0])
    assert restarted
    assert sum(ended) < n - 1  # some flew through the whole comparison
