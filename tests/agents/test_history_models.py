"""Models trained with observation history (``frame_stack: k``): the run folder records
``k``, the loaded policy stacks one-frame observations itself exactly as the history env
does, evaluate.py and safe loading fly it, a damaged record is refused, and the zoo's own
enjoy flies its export."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from agents.policy import LearnedPolicy
from hauq_env.envs.vector import HAUQTakeoffVectorEnv

ROOT = Path(__file__).resolve().parents[2]
K = 3
TINY = ["--eval-freq", "256", "--eval-episodes", "2", "--checkpoint-freq", "256",
        "--no-progress"]


@pytest.fixture(scope="module")
def history_run(tmp_path_factory) -> Path:
    import train

    run = tmp_path_factory.mktemp("runs") / "ppo_history"
    assert train.main(["--algo", "ppo", "--total-timesteps", "512", "--n-envs", "4", "--set",
                       f"frame_stack={K}", "n_steps=64", "batch_size=64", "n_epochs=1",
                       "--run-dir", str(run), *TINY]) == 0
    return run


def test_the_run_records_its_history_and_the_model_reads_k_frames(history_run):
    policy = LearnedPolicy.load(history_run, "ppo")
    assert policy.history == K
    assert policy.model.observation_space.shape == (K * 22,)
    assert policy.files.history == K
    assert policy.normalization.obs_mean.shape == (K * 22,)


def test_the_policy_stacks_one_frame_observations_as_the_history_env_does(history_run):
    """Flown on the plain env (as evaluate.py and the sweep fly every policy), its
    actions equal the model's own on the history env's stacked observations, across
    autoresets."""
    policy = LearnedPolicy.load(history_run, "ppo")
    n = 4
    same = {"autoreset_mode": AutoresetMode.SAME_STEP}  # a done step returns the new episode
    plain = HAUQTakeoffVectorEnv(n, "randomized", **same)
    stacked = HAUQTakeoffVectorEnv(n, "randomized", history=K, **same)
    o1, _ = plain.reset(seed=3)
    o2, _ = stacked.reset(seed=3)
    start = np.ones(n, dtype=bool)
    ends = 0
    for _ in range(600):
        a1, _ = policy.predict(o1, episode_start=start, deterministic=True)
        a2, _ = policy.model.predict(policy.normalize(o2), deterministic=True)
        np.testing.assert_array_equal(a1, a2)
        a2b, _ = policy.predict(o2, episode_start=start)  # stacked input passes through
        np.testing.assert_array_equal(a2b, a2)
        o1, _, t1, u1, _ = plain.step(a1)
        o2, _, t2, u2, _ = stacked.step(a1)
        start = t1 | u1  # the observation is a new episode's
        np.testing.assert_array_equal(start, t2 | u2)
        ends += int(start.sum())
    assert ends >= n  # crossed episode ends


def test_a_batch_of_unknown_history_needs_episode_start(history_run):
    policy = LearnedPolicy.load(history_run, "ppo")
    obs = np.zeros((2, 22), dtype=np.float32)
    with pytest.raises(ValueError, match="earlier frames are unknown"):
        policy.predict(obs, episode_start=np.array([True, False]))
    with pytest.raises(ValueError, match=r"expected \(22,\) or \(n, 22\) or \(66,\)"):
        policy.predict(np.zeros((2, 30), dtype=np.float32))


def test_evaluate_and_safe_loading_fly_the_history_model(history_run, tmp_path):
    import evaluate

    assert evaluate.main(["--policy", "ppo", "pid", "--model", str(history_run),
                          "--episodes", "2", "--gust", "none", "--no-plots", "--no-progress",
                          "--out", str(tmp_path / "ev")]) == 0
    assert (tmp_path / "ev" / "summary.json").is_file()
    plain = LearnedPolicy.load(history_run, "ppo")
    safe = LearnedPolicy.load(history_run, "ppo", safe=True)
    obs = np.random.default_rng(0).normal(size=(5, 22)).astype(np.float32)
    start = np.ones(5, dtype=bool)
    np.testing.assert_array_equal(plain.predict(obs, episode_start=start)[0],
                                  safe.predict(obs, episode_start=start)[0])


def test_a_manifest_contradicting_the_model_is_a_one_line_error(history_run, tmp_path):
    import shutil

    from agents.bundle import newest_bundle

    folder, _ = newest_bundle(history_run / "best")
    copy = tmp_path / "bundle"
    shutil.copytree(folder, copy)
    manifest = json.loads((copy / "manifest.json").read_text())
    manifest["history"] = 2
    (copy / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match="reads 3 observation frames but its manifest "
                                         "records history=2") as exc:
        LearnedPolicy.load(copy, "ppo")
    assert "\n" not in str(exc.value)


def test_the_zoo_flies_the_export_of_a_history_model(history_run, tmp_path):
    import yaml

    out = tmp_path / "zoo-models"
    from agents.zoo_export import export_zoo

    exp = export_zoo(history_run, out)
    args = yaml.safe_load((exp / "HAUQTakeoff-v0" / "args.yml").read_text())
    config = yaml.safe_load((exp / "HAUQTakeoff-v0" / "config.yml").read_text())
    assert args["env_kwargs"]["history"] == K and "frame_stack" not in config
    res = subprocess.run([sys.executable, "-m", "rl_zoo3.enjoy", "--algo", "ppo", "--env",
                          "HAUQTakeoff-v0", "--gym-packages", "hauq_env", "-f", str(out),
                          "--exp-id", "1", "--load-best", "--no-render", "-n", "300"],
                         capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "Loading running average" in res.stdout
    assert re.search(r"Episode Reward: -?[\d.]+", res.stdout)
