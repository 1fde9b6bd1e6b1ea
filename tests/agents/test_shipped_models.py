"""The trained models shipped in models/ load and take off (a quick check: the
100-episode evaluation is in docs/results.md)."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest
import yaml

from agents.policy import LearnedPolicy, check_shipped, load_learned
from hauq_env.evaluation import metrics, run_episodes

MODELS = Path(__file__).resolve().parents[2] / "models"


def _fly(folder_name: str, algo: str, scenario: str) -> list[dict[str, float]]:
    folder = MODELS / folder_name
    check_shipped(folder)  # the files match models/SHA256SUMS
    policy = LearnedPolicy.load(folder, algo=algo)
    assert policy.normalization is not None  # trained with VecNormalize: statistics ship too
    assert policy.files.scenario == scenario
    cfg = yaml.safe_load((folder / "config.yml").read_text())
    assert cfg["algo"] == algo and cfg["env_id"] == "HAUQTakeoff-v0"
    assert cfg["scenario"] == scenario
    command = (folder / "command.txt").read_text()
    assert command.startswith(f"python train.py --algo {algo}")
    assert ("--scenario" in command) == (scenario != "randomized")
    trajs = run_episodes(policy, lambda i: gym.make("HAUQTakeoff-v0", scenario=scenario),
                         [5000 + i for i in range(6)])
    return [metrics.episode_metrics(t) for t in trajs]


@pytest.mark.parametrize(("folder", "algo", "scenario"), [
    ("ppo", "ppo", "randomized"), ("sac", "sac", "randomized"),
    # JAX in this process: run last (tests/conftest.py)
    pytest.param("sac_jax", "sac_jax", "randomized", marks=pytest.mark.jax),
    ("ppo-physical", "ppo", "physical")])
def test_shipped_model_takes_off(folder, algo, scenario):
    results = _fly(folder, algo, scenario)
    assert sum(r["success"] for r in results) >= 5, [r["success"] for r in results]
    assert not any(r["crashed"] for r in results)


def test_a_damaged_shipped_model_is_refused(tmp_path, monkeypatch):
    import shutil

    import agents.policy as policy_module

    copy = tmp_path / "models"
    shutil.copytree(MODELS, copy)
    monkeypatch.setattr(policy_module, "SHIPPED_MODELS", copy)
    monkeypatch.setattr(policy_module, "SHIPPED_SUMS", copy / "SHA256SUMS")
    assert load_learned(algo="ppo", name="ppo").normalization is not None
    stats = copy / "ppo" / "vecnormalize.npz"
    stats.write_bytes(stats.read_bytes()[:-10])
    with pytest.raises(ValueError, match=r"does not match .*SHA256SUMS"):
        load_learned(algo="ppo", name="ppo")


def test_safe_loading_replaces_every_pickle_and_gives_the_same_actions():
    import numpy as np

    obs = np.random.default_rng(3).normal(size=(8, 22)).astype(np.float32)
    for folder, algo in (("ppo", "ppo"), ("sac", "sac")):
        plain = LearnedPolicy.load(MODELS / folder, algo=algo)
        safe = LearnedPolicy.load(MODELS / folder, algo=algo, safe=True)
        np.testing.assert_array_equal(plain.predict(obs)[0], safe.predict(obs)[0])


@pytest.mark.parametrize("normalize", [None, False])
def test_a_model_folder_whose_manifest_drops_its_statistics_is_refused(tmp_path, normalize):
    """A manifest edited to say the model has no statistics (the key removed, or false)
    would fly the model on raw observations (success 1.0 -> 0.0): refused, with and without
    safe loading; a shipped folder given by path is checked against SHA256SUMS too."""
    import json
    import shutil

    folder = tmp_path / "ppo"
    shutil.copytree(MODELS / "ppo", folder)
    manifest = json.loads((folder / "manifest.json").read_text())
    if normalize is None:
        del manifest["normalize"]
    else:
        manifest["normalize"] = normalize
    manifest["files"].pop("vecnormalize.npz")
    (folder / "manifest.json").write_text(json.dumps(manifest))
    for safe in (False, True):
        with pytest.raises(ValueError, match=r"holds vecnormalize\.npz, which its manifest"):
            load_learned(algo="ppo", path=folder, safe=safe)
    manifest["files"]["vecnormalize.npz"] = json.loads(
        (MODELS / "ppo" / "manifest.json").read_text())["files"]["vecnormalize.npz"]
    (folder / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match=r"lists vecnormalize\.npz but says normalize"):
        load_learned(algo="ppo", path=folder)


def test_a_shipped_folder_given_by_path_is_checked_against_the_sums(tmp_path, monkeypatch):
    import shutil

    import agents.policy as policy_module

    copy = tmp_path / "models"
    shutil.copytree(MODELS, copy)
    monkeypatch.setattr(policy_module, "SHIPPED_MODELS", copy)
    monkeypatch.setattr(policy_module, "SHIPPED_SUMS", copy / "SHA256SUMS")
    manifest = copy / "ppo" / "manifest.json"
    manifest.write_text(manifest.read_text().replace('"timesteps"', '"timesteps" ', 1))
    with pytest.raises(ValueError, match=r"manifest.json does not match .*SHA256SUMS"):
        load_learned(algo="ppo", path=copy / "ppo")


def test_shipped_generalist_flies_both_models_with_its_history():
    """models/ppo-all-scenarios: trained once on every scenario with 4 frames of history;
    loaded from its folder (history and statistics) it takes off on both models."""
    folder = MODELS / "ppo-all-scenarios"
    check_shipped(folder)
    policy = load_learned(algo="ppo", path=folder)
    assert policy.history == 4 and policy.files.scenario == "all-scenarios"
    assert "--scenario all-scenarios" in (folder / "command.txt").read_text()
    for scenario in ("randomized", "physical"):
        trajs = run_episodes(policy, lambda i, s=scenario: gym.make("HAUQTakeoff-v0",
                                                                     scenario=s),
                             [5000 + i for i in range(6)])
        assert sum(metrics.episode_metrics(t)["success"] for t in trajs) >= 5, scenario
