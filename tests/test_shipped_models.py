"""The trained models shipped in models/ load and take off (a quick check: the
100-episode evaluation is in the README)."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest
import yaml

from agents.policy import LearnedPolicy
from hauq_env import metrics
from hauq_env.evaluation import run_episodes

MODELS = Path(__file__).resolve().parents[1] / "models"


def _fly(algo: str) -> list[dict[str, float]]:
    folder = MODELS / algo
    policy = LearnedPolicy.load(folder, algo=algo)
    assert policy.normalizer is not None  # trained with VecNormalize: statistics ship too
    cfg = yaml.safe_load((folder / "config.yml").read_text())
    assert cfg["algo"] == algo and cfg["env_id"] == "HAUQTakeoff-v0"
    assert (folder / "command.txt").read_text().startswith(f"python train.py --algo {algo}")
    trajs = run_episodes(policy, lambda i: gym.make("HAUQTakeoff-v0", scenario="randomized"),
                         [5000 + i for i in range(6)])
    return [metrics.episode_metrics(t) for t in trajs]


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_shipped_model_takes_off(algo):
    results = _fly(algo)
    assert sum(r["success"] for r in results) >= 5, [r["success"] for r in results]
    assert not any(r["crashed"] for r in results)
