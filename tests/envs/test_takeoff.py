"""The single env: API checkers, determinism, info, termination, truncation, rendering."""

from __future__ import annotations

import dataclasses
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import hauq_env
from hauq_env.envs.simulation import PARALLEL_MIN_ENVS
from hauq_env.params import RewardParams
from hauq_env.sim.paper import PARAM_SLICES
from hauq_env.sim.termination import TERMINATION_REASONS, code_of
from tests.conftest import SCENARIO_NAMES
from tests.rollouts import _rollout

STATE_KEYS = ("time", "position", "velocity", "attitude", "body_rates", "water_mass")
STEP_KEYS = (*STATE_KEYS, "rotor_forces", "disturbance", "reward_terms", "termination")


@pytest.mark.parametrize("scenario", SCENARIO_NAMES)
def test_gymnasium_check_env_passes_without_warnings(scenario):
    env = gym.make("HAUQTakeoff-v0", scenario=scenario, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped, skip_render_check=False)


@pytest.mark.parametrize("scenario", SCENARIO_NAMES)
def test_sb3_check_env_passes_without_warnings(scenario):
    env = gym.make("HAUQTakeoff-v0", scenario=scenario)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(env.unwrapped, warn=True)


def test_registration():
    spec = gym.spec("HAUQTakeoff-v0")
    assert spec.max_episode_steps == hauq_env.MAX_EPISODE_STEPS == 500
    assert spec.entry_point == "hauq_env.envs.takeoff:HAUQTakeoffEnv"
    assert spec.vector_entry_point == "hauq_env.envs.vector:HAUQTakeoffVectorEnv"
    env = gym.make("HAUQTakeoff-v0")
    assert env.unwrapped.sim.scenario.name == "randomized"  # the default
    assert env.action_space == gym.spaces.Box(-1, 1, (4,), np.float32)
    assert env.observation_space.shape == (22,)
    assert env.observation_space.dtype == np.float32




@pytest.mark.parametrize("scenario", SCENARIO_NAMES)
def test_same_seed_gives_identical_trajectories(scenario):
    a_obs, a_r, a_info = _rollout(gym.make("HAUQTakeoff-v0", scenario=scenario), seed=7)
    b_obs, b_r, b_info = _rollout(gym.make("HAUQTakeoff-v0", scenario=scenario), seed=7)
    np.testing.assert_array_equal(a_obs, b_obs)
    np.testing.assert_array_equal(a_r, b_r)
    for x, y in zip(a_info, b_info, strict=True):
        np.testing.assert_array_equal(x["position"], y["position"])
        np.testing.assert_array_equal(x["water_mass"], y["water_mass"])
    # Re-seeding the same env object gives the same trajectory again.
    env = gym.make("HAUQTakeoff-v0", scenario=scenario)
    _rollout(env, seed=1)
    c_obs, _, _ = _rollout(env, seed=7)
    np.testing.assert_array_equal(a_obs, c_obs)








def test_info_carries_the_true_state_and_reward_terms():
    env = gym.make("HAUQTakeoff-v0", scenario="randomized")
    obs, info = env.reset(seed=3)
    assert set(STATE_KEYS) <= set(info) and "scenario_params" in info
    assert all(isinstance(v, float) for v in info["scenario_params"].values())
    p = info["scenario_params"]
    m0, b = p["water_mass0"], p["drain_base"]
    target = np.array([p["target_x"], p["target_y"], p["target_z"]])
    low, high = RewardParams().bounds
    for k in range(1, 40):
        a = np.full(4, 0.1, dtype=np.float32)
        obs, r, term, trunc, info = env.step(a)
        assert set(STEP_KEYS) <= set(info)
        assert info["time"] == pytest.approx(0.01 * k)
        assert info["water_mass"] == pytest.approx(m0 * b ** (0.01 * k), rel=1e-12)
        np.testing.assert_allclose(obs[:3], info["position"] - target, atol=1e-6)
        np.testing.assert_allclose(obs[3:6], info["velocity"], atol=1e-6)
        np.testing.assert_allclose(obs[18:22], a)
        np.testing.assert_allclose(info["rotor_forces"], (0.1 + 1) / 2 * 44.1)
        assert info["disturbance"].shape == (6,)
        assert r == pytest.approx(sum(info["reward_terms"].values()))
        assert low <= r <= high
        assert info["termination"] == 0  # "none"
        assert not term and not trunc
        rot = obs[6:15].reshape(3, 3)
        np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-5)


def test_out_of_range_actions_are_clipped():
    env = gym.make("HAUQTakeoff-v0", scenario="nominal")
    env.reset(seed=0)
    obs, _, _, _, info = env.step(np.array([5.0, -3.0, 1.0, -1.0]))
    np.testing.assert_allclose(info["rotor_forces"], [44.1, 0.0, 44.1, 0.0])
    np.testing.assert_allclose(obs[18:22], [1.0, -1.0, 1.0, -1.0])


def test_action_check_clips_as_numpy_does():
    from hauq_env.envs.simulation import check_action

    rng = np.random.default_rng(0)
    edges = np.array([-0.0, 0.0, -1.0, 1.0, np.nextafter(1.0, 2.0), -1e308, 1e308, 0.5])
    for a in [rng.normal(scale=2.0, size=4), edges[:4], edges[4:],
              rng.normal(size=4).astype(np.float32), np.array([2, -2, 0, 1])]:
        out = check_action(a, None)
        expected = np.clip(np.asarray(a, dtype=np.float64), -1.0, 1.0).reshape(1, 4)
        assert out.dtype == np.float64 and out.shape == (1, 4)
        assert out.tobytes() == expected.tobytes()  # bit for bit, signed zeros included
    batch = rng.normal(scale=2.0, size=(5, 4))
    assert check_action(batch, 5).tobytes() == np.clip(batch, -1.0, 1.0).tobytes()
    fortran = np.asfortranarray(batch)  # a layout other than C order
    assert check_action(fortran, 5).tobytes() == np.clip(batch, -1.0, 1.0).tobytes()


@pytest.mark.parametrize(
    ("action", "pattern"),
    [
        (np.array([0.0, np.nan, 0.0, 0.0]), "contains NaN or inf"),
        (np.array([0.0, 0.0, np.inf, 0.0]), "contains NaN or inf"),
        (np.zeros(3), r"shape \(3,\); expected \(4,\)"),
        (np.zeros((1, 4)), r"shape \(1, 4\); expected \(4,\)"),
    ],
)
def test_bad_actions_raise(action, pattern):
    env = gym.make("HAUQTakeoff-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=pattern):
        env.step(action)


@pytest.mark.parametrize(
    ("action", "overrides", "reason"),
    [
        (-1.0, {}, "too_deep"),  # rotors off: free fall below z_min
        (1.0, {}, "out_of_bounds"),  # full thrust: above z_max
        (np.array([1.0, -1.0, -1.0, 1.0]), {}, "tilt"),  # roll torque
        (0.0, {"velocity_coupling_scale": 40.0}, "overspeed"),  # unstable velocity coupling
    ],
)
def test_crash_terminates_with_a_reason(action, overrides, reason):
    env = gym.make("HAUQTakeoff-v0", scenario="paper", **overrides)
    env.reset(seed=0)
    a = np.broadcast_to(np.asarray(action, dtype=np.float32), (4,))
    for _ in range(500):
        obs, _, term, trunc, info = env.step(a)
        if term or trunc:
            break
    assert term and not trunc
    assert TERMINATION_REASONS[info["termination"]] == reason
    assert info["reward_terms"]["crash"] == -RewardParams().crash
    assert np.all(np.isfinite(obs))


def test_non_finite_state_terminates_and_reports_the_last_finite_state():
    env = gym.make("HAUQTakeoff-v0", scenario="paper")
    env.reset(seed=0)
    sim = env.unwrapped.sim
    for _ in range(5):
        env.step(np.zeros(4, dtype=np.float32))
    # A massless vehicle: 1/m = inf, the integration yields inf/NaN.
    sim.theta[0, PARAM_SLICES["dry_mass"]] = 0.0
    sim.theta[0, PARAM_SLICES["water_mass0"]] = 0.0
    before = sim.state.copy()
    obs, r, term, trunc, info = env.step(np.zeros(4, dtype=np.float32))
    assert term and not trunc and info["termination"] == code_of("non_finite")
    assert np.all(np.isfinite(obs)) and np.isfinite(r)
    np.testing.assert_array_equal(sim.state, before)


def test_truncation_only_through_the_time_limit():
    env = gym.make("HAUQTakeoff-v0", scenario="nominal", max_episode_steps=20)
    env.reset(seed=0)
    for _ in range(20):
        _, _, term, trunc, _ = env.step(np.full(4, -0.2, dtype=np.float32))
        assert not term
    assert trunc
    unlimited = gym.make("HAUQTakeoff-v0", max_episode_steps=-1).unwrapped
    unlimited.reset(seed=0)
    assert unlimited.step(np.zeros(4))[3] is False




def test_render_rgb_array():
    env = gym.make("HAUQTakeoff-v0", scenario="paper", render_mode="rgb_array")
    env.reset(seed=0)
    f0 = env.render()
    assert f0.shape == (480, 640, 3) and f0.dtype == np.uint8
    for _ in range(40):
        env.step(np.full(4, 0.6, dtype=np.float32))
    f1 = env.render()
    assert not np.array_equal(f0, f1)
    # Water below the surface line, sky above (top-left and bottom-left pixels).
    assert f0[-1, 0, 2] > f0[-1, 0, 0] and f0[0, 0, 2] > 200
    plain = gym.make("HAUQTakeoff-v0").unwrapped
    plain.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert plain.render() is None


def test_render_works_with_gymnasium_frame_wrappers():
    env = gym.wrappers.RenderCollection(
        gym.make("HAUQTakeoff-v0", scenario="nominal", render_mode="rgb_array"))
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.zeros(4, dtype=np.float32))
    frames = env.render()
    assert len(frames) == 6 and all(f.shape == (480, 640, 3) for f in frames)


@pytest.mark.parametrize("scenario", SCENARIO_NAMES)
def test_env_pickles_and_the_copy_continues_the_same_trajectory(scenario):
    import pickle

    env = gym.make("HAUQTakeoff-v0", scenario=scenario)
    env.reset(seed=4)
    action = np.full(4, 0.1, dtype=np.float32)
    env.step(action)
    twin = pickle.loads(pickle.dumps(env))
    for _ in range(5):
        a, b = env.step(action), twin.step(action)
        np.testing.assert_array_equal(a[0], b[0])
        assert a[1] == b[1]
    assert twin.unwrapped.sim.model is env.unwrapped.sim.model  # models pickle by reference


@pytest.mark.parametrize(("scenario", "n"), [("physical", 3), ("paper", PARALLEL_MIN_ENVS)])
def test_vector_env_pickles_without_its_compiled_kernel(scenario, n):
    """A checkpoint pickles the training env: the pickle holds no numba kernel (an unpickled
    kernel compiles afresh, bypassing numba's cache); the copy takes its kernel from the
    model, serial or threaded as the original, and continues the same trajectory."""
    import pickle

    envs = gym.make_vec("HAUQTakeoff-v0", num_envs=n, vectorization_mode="vector_entry_point",
                        scenario=scenario)
    envs.reset(seed=0)
    data = pickle.dumps(envs)
    assert b"numba" not in data
    twin = pickle.loads(data)
    assert twin.unwrapped.sim._step is envs.unwrapped.sim._step
    actions = np.full((n, 4), 0.1, dtype=np.float32)
    for _ in range(3):
        np.testing.assert_array_equal(envs.step(actions)[0], twin.step(actions)[0])


def test_subproc_vec_env_worker_returns_the_unwrapped_env():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    envs = SubprocVecEnv([lambda: gym.make("hauq_env:HAUQTakeoff-v0", scenario="paper"),
                          lambda: gym.make("hauq_env:HAUQTakeoff-v0", scenario="physical")],
                         start_method="spawn")
    try:
        envs.seed(3)
        envs.reset()
        unwrapped = envs.get_attr("unwrapped")
        assert [u.sim.scenario.name for u in unwrapped] == ["paper", "physical"]
        assert [u.sim.model.name for u in unwrapped] == ["paper", "physical"]
    finally:
        envs.close()


def test_gym_make_accepts_any_scenario_config_object():
    from hauq_env import HullParams, PaperScenarioConfig, PhysicalScenarioConfig

    physical = PhysicalScenarioConfig(name="mine", hull=HullParams(n_strips=8),
                                      significant_wave_height=0.05)
    env = gym.make("HAUQTakeoff-v0", scenario=physical, fill_fraction=0.5)
    obs, info = env.reset(seed=0)
    assert env.unwrapped.sim.model.name == "physical"
    assert info["scenario_params"]["fill_fraction"] == 0.5
    assert info["scenario_params"]["significant_wave_height"] == 0.05
    paper = PaperScenarioConfig(name="custom", drain_base=0.1)
    env = gym.make("HAUQTakeoff-v0", scenario=paper)
    assert env.reset(seed=0)[1]["scenario_params"]["drain_base"] == 0.1
    with pytest.raises(ValueError, match="or a scenario config object"):
        gym.make("HAUQTakeoff-v0", scenario=3)


@pytest.mark.parametrize("scenario", ["paper", "physical"])
def test_the_env_publishes_what_tools_need_in_its_metadata(scenario):
    """The nominal vehicle, the control period and the rotor limit, on the single and the
    vector env, wrapped or not; the class's own metadata stays as it was."""
    from baselines import NominalModel

    env = gym.make("HAUQTakeoff-v0", scenario=scenario, control_dt=0.02)
    sim = env.unwrapped.sim
    meta = env.metadata  # through gym.make's wrappers
    assert meta["control_dt"] == 0.02 and meta["vehicle"] == sim.vehicle
    assert meta["max_rotor_force"] == sim.vehicle.max_rotor_force
    assert meta["render_fps"] == type(env.unwrapped).metadata["render_fps"]
    assert "vehicle" not in type(env.unwrapped).metadata
    vec = gym.make_vec("HAUQTakeoff-v0", num_envs=3, vectorization_mode="vector_entry_point",
                       scenario=scenario)
    assert vec.metadata["vehicle"] == gym.make("HAUQTakeoff-v0", scenario=scenario).metadata[
        "vehicle"] and vec.metadata["control_dt"] == 0.01
    assert "autoreset_mode" in vec.metadata
    a, b = NominalModel.from_scenario(scenario), NominalModel.from_env(vec)
    for f in dataclasses.fields(a):
        assert np.array_equal(getattr(a, f.name), getattr(b, f.name)), f.name
