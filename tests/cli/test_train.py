"""train.py as a subprocess with tiny budgets: run folders, resume, errors; and evaluate.py
on the result."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.policy import LearnedPolicy

ROOT = Path(__file__).resolve().parents[2]
TINY = ["--eval-freq", "256", "--eval-episodes", "2", "--checkpoint-freq", "256",
        "--no-progress"]


def _run(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / script), *args], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory) -> Path:
    run = tmp_path_factory.mktemp("runs") / "ppo_tiny"
    res = _run("train.py", "--algo", "ppo", "--total-timesteps", "512", "--n-envs", "4",
               "--set", "n_steps=64", "batch_size=64", "n_epochs=1", "--run-dir", str(run),
               *TINY)
    assert res.returncode == 0, res.stderr
    assert "held-out take-off success" in res.stdout
    return run


def test_ppo_run_folder_is_complete(ppo_run):
    for name in ("model.zip", "vecnormalize.pkl", "config.yml", "args.yml", "command.txt",
                 "best_model.zip", "best_vecnormalize.pkl", "evaluations.csv"):
        assert (ppo_run / name).is_file(), name
    assert any((ppo_run / "tb").rglob("events.out.tfevents.*"))
    assert any((ppo_run / "checkpoints").glob("rl_model_*_steps.zip"))
    cfg = yaml.safe_load((ppo_run / "config.yml").read_text())
    assert cfg["algo"] == "ppo" and cfg["hyperparams"]["n_steps"] == 64
    assert cfg["hyperparams"]["n_envs"] == 4
    assert (ppo_run / "command.txt").read_text().startswith("python train.py --algo ppo")


def test_sac_run_folder_has_a_replay_buffer_checkpoint(tmp_path):
    run = tmp_path / "sac_tiny"
    res = _run("train.py", "--algo", "sac", "--total-timesteps", "300", "--n-envs", "2",
               "--set", "learning_starts=100", "buffer_size=1000", "batch_size=32",
               "--run-dir", str(run), *TINY)
    assert res.returncode == 0, res.stderr
    assert (run / "model.zip").is_file() and (run / "best_model.zip").is_file()
    assert any((run / "checkpoints").glob("rl_model_replay_buffer_*_steps.pkl"))
    res = _run("evaluate.py", "--policy", "sac", "--model", str(run), "--episodes", "2",
               "--gust", "none", "--no-plots", "--out", str(tmp_path / "ev"), "--no-progress")
    assert res.returncode == 0, res.stderr


def test_evaluate_runs_a_trained_folder(ppo_run, tmp_path):
    res = _run("evaluate.py", "--policy", "ppo", "dob", "--model", str(ppo_run), "--episodes",
               "2", "--scenario", "randomized", "--no-plots", "--out", str(tmp_path / "ev"),
               "--no-progress")
    assert res.returncode == 0, res.stderr
    assert "ppo" in res.stdout and (tmp_path / "ev" / "summary.json").is_file()


def test_save_load_gives_identical_deterministic_actions(ppo_run):
    a = LearnedPolicy.load(ppo_run, which="final")
    b = LearnedPolicy.load(ppo_run / "model.zip", algo="ppo")
    obs = np.random.default_rng(0).normal(size=(16, 22)).astype(np.float32)
    np.testing.assert_array_equal(a.predict(obs)[0], b.predict(obs)[0])
    np.testing.assert_array_equal(a.predict(obs)[0], a.predict(obs)[0])


def test_resume_continues_the_timestep_count(ppo_run):
    from stable_baselines3 import PPO

    before = PPO.load(ppo_run / "model.zip").num_timesteps
    res = _run("train.py", "--algo", "ppo", "--resume", str(ppo_run), "--total-timesteps",
               str(before + 512), *TINY)
    assert res.returncode == 0, res.stderr
    after = PPO.load(ppo_run / "model.zip").num_timesteps
    assert after >= before + 512 - 256 and after > before
    rows = list(csv.DictReader((ppo_run / "evaluations.csv").open()))
    steps = [float(r["timesteps"]) for r in rows]
    walls = [float(r["wall_time_s"]) for r in rows]
    assert steps == sorted(steps) and walls == sorted(walls)  # one curve across the resume
    # The resumed part evaluates at its own frequency, not right after the restart.
    resumed = [s for s in steps if s > before]
    assert resumed and min(resumed) >= before + 256


def test_train_rejects_bad_arguments(ppo_run, tmp_path):
    cases = [
        (["--algo", "dqn"], "invalid choice: 'dqn'"),
        (["--algo", "ppo", "--total-timesteps", "0"], "--total-timesteps=0 is outside"),
        (["--algo", "ppo", "--scenario", "ocean"], "invalid choice: 'ocean'"),
        (["--algo", "ppo", "--run-dir", str(ppo_run)], "exists; pass --force"),
        (["--algo", "sac", "--resume", str(ppo_run)], "is a ppo run, not sac"),
        (["--algo", "ppo", "--resume", str(tmp_path)], "not a run folder"),
        (["--algo", "ppo", "--set", "learning_rate"], "must look like key=value"),
        (["--algo", "ppo", "--hyperparams", str(tmp_path / "none.yml")], "does not exist"),
        (["--algo", "ppo", "--set", "policy_kwargs.activation_fn=swish", "--run-dir",
          str(tmp_path / "r")], "activation_fn='swish' is unknown"),
    ]
    for args, msg in cases:
        res = _run("train.py", *args, "--no-progress")
        assert res.returncode == 2 and msg in res.stderr, (args, res.stderr[-500:])


def test_train_and_evaluate_on_the_physical_mode(tmp_path):
    run = tmp_path / "ppo_physical"
    res = _run("train.py", "--algo", "ppo", "--scenario", "physical", "--total-timesteps", "256",
               "--n-envs", "4", "--set", "n_steps=64", "batch_size=64", "n_epochs=1",
               "--run-dir", str(run), *TINY)
    assert res.returncode == 0, res.stderr
    assert yaml.safe_load((run / "args.yml").read_text())["scenario"] == "physical"
    res = _run("evaluate.py", "--policy", "ppo", "pid", "--model", str(run), "--episodes", "2",
               "--scenario", "physical-sea-state-2", "--no-plots", "--out", str(tmp_path / "ev"))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "ev" / "summary.json").is_file()
