"""The SB3 adapter, hyperparameter loading, learned-policy loading."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from agents.bundle import Normalization, save_bundle
from agents.config import apply_overrides, load_hyperparams, split_hyperparams
from agents.policy import LearnedPolicy
from agents.vec_env import SB3VecEnvAdapter
from hauq_env import ENV_ID
from tests.vec_compare import assert_same_vec_envs


@pytest.mark.parametrize("scenario", ["randomized", "paper", "physical"])
def test_adapter_behaves_like_dummy_vec_env_over_single_envs(scenario):
    n, steps = 4, 40
    ours = SB3VecEnvAdapter(n, max_episode_steps=15, scenario=scenario)
    ref = DummyVecEnv([lambda: __import__("gymnasium").make(ENV_ID, scenario=scenario,
                                                           max_episode_steps=15)] * n)
    rng = np.random.default_rng(0)

    def actions(k):
        a = rng.uniform(-1, 1, size=(n, 4)).astype(np.float32)
        if k == 5:
            a[1] = -1.0  # rotors off: this one crashes before the time limit
        return a

    ends = assert_same_vec_envs(ours, ref, actions, steps, seed=11)
    assert ends >= n  # every env ended at least once (time limit 15 steps)


def test_hyperparams_load_and_override(tmp_path):
    params = load_hyperparams("ppo", ENV_ID)
    assert params["n_envs"] == 32 and params["policy"] == "MlpPolicy"
    over = apply_overrides(params, ["learning_rate=1e-4", "policy_kwargs.log_std_init=-1",
                                    "normalize.norm_reward=false"])
    assert over["learning_rate"] == 1e-4 and over["policy_kwargs"]["log_std_init"] == -1
    assert over["normalize"]["norm_reward"] is False and params["learning_rate"] == 3e-4
    zoo, kwargs = split_hyperparams(over)
    assert zoo["n_timesteps"] == params["n_timesteps"] and "n_envs" not in kwargs
    assert kwargs["policy_kwargs"]["activation_fn"].__name__ == "Tanh"
    with pytest.raises(ValueError, match="unknown algorithm 'dqn'"):
        load_hyperparams("dqn", ENV_ID)
    with pytest.raises(ValueError, match="must look like key=value"):
        apply_overrides(params, ["learning_rate"])
    bad = tmp_path / "h.yml"
    bad.write_text(yaml.safe_dump({"Other-v0": {}}))
    with pytest.raises(ValueError, match="has no entry for 'HAUQTakeoff-v0'"):
        load_hyperparams("ppo", ENV_ID, bad)
    with pytest.raises(ValueError, match="activation_fn='swish' is unknown"):
        split_hyperparams(apply_overrides(params, ["policy_kwargs.activation_fn=swish"]))
    with pytest.raises(ValueError, match="does not exist"):
        load_hyperparams("ppo", ENV_ID, tmp_path / "missing.yml")
    code = tmp_path / "code.yml"
    code.write_text("HAUQTakeoff-v0: !!python/object/apply:os.system ['true']\n")
    with pytest.raises(ValueError, match="not valid YAML"):
        load_hyperparams("ppo", ENV_ID, code)  # safe_load refuses Python tags


def test_learned_policy_applies_the_normalisation(tmp_path):
    venv = VecNormalize(SB3VecEnvAdapter(4, scenario="randomized"), norm_reward=False)
    venv.seed(0)
    venv.reset()
    for _ in range(50):  # gather some statistics
        venv.step(np.random.default_rng(0).uniform(-1, 1, size=(4, 4)))
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=32, seed=0, device="cpu")
    save_bundle(tmp_path / "bundle", model, Normalization.from_vecnormalize(venv), algo="ppo",
                scenario="randomized")
    obs = np.random.default_rng(1).normal(size=(6, 22)).astype(np.float32)
    expected, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    loaded = LearnedPolicy.load(tmp_path / "bundle", algo="ppo")
    got, _ = loaded.predict(obs, deterministic=True)
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(loaded.normalize(obs), venv.normalize_obs(obs))  # bit for bit
    raw, _ = model.predict(obs, deterministic=True)
    assert not np.allclose(got, raw)  # dropping the statistics would change the actions
    (tmp_path / "bundle" / "vecnormalize.npz").unlink()
    with pytest.raises(ValueError, match=r"vecnormalize\.npz is missing"):
        LearnedPolicy.load(tmp_path / "bundle", algo="ppo")
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ValueError, match="holds no model"):
        LearnedPolicy.load(empty, algo="ppo")


def test_learned_policy_rejects_incompatible_models(tmp_path):
    other = sb3_make_vec_env("Pendulum-v1", n_envs=1)
    PPO("MlpPolicy", other, n_steps=16, batch_size=16, device="cpu").save(tmp_path / "model.zip")
    with pytest.raises(ValueError, match=r"trained on observations \(3,\)"):
        LearnedPolicy.load(tmp_path / "model.zip", algo="ppo")
    with pytest.raises(ValueError, match="cannot tell the algorithm"):
        LearnedPolicy.load(tmp_path / "model.zip")
    (tmp_path / "junk.zip").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a loadable ppo model"):
        LearnedPolicy.load(tmp_path / "junk.zip", algo="ppo")
    with pytest.raises(ValueError, match="does not exist"):
        LearnedPolicy.load(tmp_path / "nothing", algo="ppo")


def test_stop_at_success_ends_training_at_the_first_good_evaluation(tmp_path, monkeypatch):
    from agents.callbacks import SuccessEvalCallback

    rates = iter([0.5, 0.85, 0.9, 1.0])
    cb = SuccessEvalCallback(tmp_path, "randomized", "ppo", eval_freq=10, n_episodes=2,
                             stop_at_success=0.9)
    monkeypatch.setattr(cb, "evaluate", lambda: {"success_rate": next(rates)})
    cb.num_timesteps, cb._last = 0, 0
    results = []
    for t in range(10, 50, 10):
        cb.num_timesteps = t
        results.append(cb._on_step())
    assert results == [True, True, False, False] and cb.reached
    never = SuccessEvalCallback(tmp_path, "randomized", "ppo", eval_freq=10, n_episodes=2)
    monkeypatch.setattr(never, "evaluate", lambda: {"success_rate": 1.0})
    never.num_timesteps, never._last = 10, 0
    assert never._on_step() and not never.reached
