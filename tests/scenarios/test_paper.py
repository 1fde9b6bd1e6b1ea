"""The paper model's scenarios: the paper's Section 3, the nominal case, per-seed draws and
their replay."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from hauq_env.scenarios import make_scenario, overrides_from_record
from tests.rollouts import _rollout


def test_different_seeds_give_different_draws_and_trajectories():
    env = gym.make("HAUQTakeoff-v0")  # randomized
    _, p0 = env.reset(seed=0)
    _, p1 = env.reset(seed=1)
    differing = [k for k in p0["scenario_params"]
                 if p0["scenario_params"][k] != p1["scenario_params"][k]]
    assert {"drain_base", "water_mass0", "wave_amplitude", "wave_frequency", "wave_phase",
            "gust_force_amplitude", "gust_frequency", "gust_phase", "start_position_x"} <= set(
        differing)
    a, _, _ = _rollout(env, seed=0)
    b, _, _ = _rollout(env, seed=1)
    assert not np.array_equal(a[: min(len(a), len(b))], b[: min(len(a), len(b))])


def test_paper_scenario_is_the_papers_section_3_and_only_its_noise_follows_the_seed():
    env = gym.make("HAUQTakeoff-v0", scenario="paper")
    _, info = env.reset(seed=0)
    p = info["scenario_params"]
    assert p["water_mass0"] == 2.0 and p["drain_base"] == 0.005
    assert (p["start_position_x"], p["start_position_y"], p["start_position_z"]) == (0, 0, -0.5)
    assert (p["target_x"], p["target_y"], p["target_z"]) == (0, 0, 0.5)
    assert p["wave_amplitude"] == 0.25 and p["wave_frequency"] == pytest.approx(0.75 * np.pi)
    assert p["gust_force_amplitude"] == 0.0005 and p["gust_frequency"] == pytest.approx(
        0.25 * np.pi)
    assert p["force_noise_std"] == pytest.approx(np.sqrt(2))
    assert info["water_mass"] == 2.0
    np.testing.assert_array_equal(info["position"], (0, 0, -0.5))
    _, info1 = env.reset(seed=1)
    assert info1["scenario_params"] == p
    a, _, _ = _rollout(env, seed=0, n=50)
    b, _, _ = _rollout(env, seed=1, n=50)
    assert not np.array_equal(a, b)
    quiet = gym.make("HAUQTakeoff-v0", scenario="paper", force_noise_std=0.0, rate_noise_std=0.0)
    c, _, _ = _rollout(quiet, seed=0, n=50)
    d, _, _ = _rollout(quiet, seed=1, n=50)
    np.testing.assert_array_equal(c, d)


def test_nominal_scenario_has_no_water_and_no_disturbance():
    env = gym.make("HAUQTakeoff-v0", scenario="nominal")
    _, info = env.reset(seed=0)
    assert info["water_mass"] == 0.0
    for _ in range(30):
        _, _, _, _, info = env.step(np.zeros(4, dtype=np.float32))
        assert info["water_mass"] == 0.0
        np.testing.assert_array_equal(info["disturbance"], np.zeros(6))


def test_replaying_a_draw_by_overrides_gives_the_same_episode():
    env = gym.make("HAUQTakeoff-v0", force_noise_std=0.0, rate_noise_std=0.0)
    a, _, infos = _rollout(env, seed=11, n=60)
    fixed = gym.make("HAUQTakeoff-v0", **overrides_from_record(infos[0]["scenario_params"]))
    b, _, _ = _rollout(fixed, seed=99, n=60)
    np.testing.assert_array_equal(a, b)
    assert make_scenario("randomized", **overrides_from_record(infos[0]["scenario_params"]))
