"""The trained models shipped in models/ load and take off (a quick check: the
100-episode evaluation is in the README)."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest
import yaml

from agents.policy import LearnedPolicy
from hauq_env.evaluation import metrics, run_episodes

MODELS = Path(__file__).resolve().parents[2] / "models"


def _fly(folder_name: str, algo: str, scenario: str) -> list[dict[str, float]]:
    folder = MODELS / folder_name
    policy = LearnedPolicy.load(folder, algo=algo)
    assert policy.normalizer is not None  # trained with VecNormalize: statistics ship too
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
    ("ppo-physical", "ppo", "physical")])
def test_shipped_model_takes_off(folder, algo, scenario):
    results = _fly(folder, algo, scenario)
    assert sum(r["success"] for r in results) >= 5, [r["success"] for r in results]
    assert not any(r["crashed"] for r in results)
