"""train.py with tiny budgets: run folders, resume, errors; and evaluate.py
on the result."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.bundle import verify_bundle
from agents.policy import LearnedPolicy
from tests.programs import Completed, run_cli

ROOT = Path(__file__).resolve().parents[2]
TINY = ["--eval-freq", "256", "--eval-episodes", "2", "--checkpoint-freq", "256",
        "--no-progress"]


def _run(script: str, *args: str) -> Completed:
    """The CLI in this process (:mod:`tests.programs`)."""
    return run_cli(script, *args)


def _process(script: str, *args: str) -> subprocess.CompletedProcess:
    """The CLI as a program of its own."""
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


def _bundle(slot: Path) -> Path:
    (folder,) = sorted(slot.glob("step-*"))[-1:]
    return folder


def test_ppo_run_folder_is_complete(ppo_run):
    for name in ("config.yml", "args.yml", "command.txt", "manifest.json", "evaluations.csv"):
        assert (ppo_run / name).is_file(), name
    for slot in ("final", "best", "checkpoints"):
        folder = _bundle(ppo_run / slot)
        assert verify_bundle(folder)["normalize"] is True
        resume = {"resume_state.pkl"} if slot == "checkpoints" else set()
        assert {p.name for p in folder.iterdir()} == {"model.zip", "vecnormalize.npz",
                                                      "manifest.json", *resume}
    assert len(list((ppo_run / "final").iterdir())) == 1  # older finals/bests are removed
    assert len(list((ppo_run / "best").iterdir())) == 1
    assert any((ppo_run / "tb").rglob("events.out.tfevents.*"))
    # statistics are plain arrays; only a checkpoint holds a pickle, for a resume
    assert {p.name for p in ppo_run.rglob("*.pkl")} == {"resume_state.pkl"}
    assert not list((ppo_run / "final").rglob("*.pkl"))
    manifest = json.loads((ppo_run / "manifest.json").read_text())
    assert manifest["versions"]["stable_baselines3"] and manifest["seed"] == 0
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
    assert (_bundle(run / "final") / "model.zip").is_file()
    assert (_bundle(run / "checkpoints") / "replay_buffer.pkl").is_file()
    assert "replay_buffer.pkl" in verify_bundle(_bundle(run / "checkpoints"))["files"]
    res = _run("evaluate.py", "--policy", "sac", "--model", str(run), "--episodes", "2",
               "--gust", "none", "--no-plots", "--out", str(tmp_path / "ev"), "--no-progress")
    assert res.returncode == 0, res.stderr
    # the shipped file's 3-step returns survive the load, without SB3's warning that they
    # are ignored
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = LearnedPolicy.load(run).model
    assert not [w for w in caught if "n_steps" in str(w.message)]
    assert model.replay_buffer_class.__name__ == "NStepReplayBuffer"
    assert model.replay_buffer_kwargs == {"n_steps": 3, "gamma": 0.98}


def test_evaluate_runs_a_trained_folder(ppo_run, tmp_path):
    res = _run("evaluate.py", "--policy", "ppo", "dob", "--model", str(ppo_run), "--episodes",
               "2", "--scenario", "randomized", "--no-plots", "--out", str(tmp_path / "ev"),
               "--no-progress")
    assert res.returncode == 0, res.stderr
    assert "ppo" in res.stdout and (tmp_path / "ev" / "summary.json").is_file()


def test_save_load_gives_identical_deterministic_actions(ppo_run):
    a = LearnedPolicy.load(ppo_run, which="final")
    b = LearnedPolicy.load(_bundle(ppo_run / "final"))
    obs = np.random.default_rng(0).normal(size=(16, 22)).astype(np.float32)
    np.testing.assert_array_equal(a.predict(obs)[0], b.predict(obs)[0])
    np.testing.assert_array_equal(a.predict(obs)[0], a.predict(obs)[0])
    bare = LearnedPolicy.load(_bundle(ppo_run / "final") / "model.zip", algo="ppo")
    assert bare.normalization is None and "without normalisation" in bare.files.warnings[0]


def test_resume_continues_the_timestep_count(ppo_run):
    from stable_baselines3 import PPO

    before = PPO.load(_bundle(ppo_run / "final") / "model.zip").num_timesteps
    res = _run("train.py", "--algo", "ppo", "--resume", str(ppo_run), "--total-timesteps",
               str(before + 512), *TINY)
    assert res.returncode == 0, res.stderr
    assert "resuming from" in res.stdout and "checkpoints/step-" in res.stdout
    after = PPO.load(_bundle(ppo_run / "final") / "model.zip").num_timesteps
    assert after >= before + 512 - 256 and after > before
    rows = list(csv.DictReader((ppo_run / "evaluations.csv").open()))
    steps = [float(r["timesteps"]) for r in rows]
    walls = [float(r["wall_time_s"]) for r in rows]
    assert steps == sorted(steps) and walls == sorted(walls)  # one curve across the resume
    # The resumed part evaluates at its own frequency, not right after the restart.
    resumed = [s for s in steps if s > before]
    assert resumed and min(resumed) >= before + 256


def test_train_rejects_bad_arguments(ppo_run, tmp_path, capsys):
    repeated = tmp_path / "repeated.yml"  # plain YAML would take the second entry silently
    text = (ROOT / "agents" / "hyperparams" / "ppo.yml").read_text()
    repeated.write_text(text + "HAUQTakeoff-v0:\n  n_envs: 2\n")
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
        (["--algo", "ppo", "--set", "gamma=2", "--run-dir", str(tmp_path / "g")],
         "hyperparameter gamma=2 must be a finite number in (0, 1]"),
        (["--algo", "ppo", "--set", "clip_range=nan", "--run-dir", str(tmp_path / "c")],
         "hyperparameter clip_range=nan must be a finite number"),
        (["--algo", "ppo", "--set", "n_steps=12.5", "--run-dir", str(tmp_path / "n")],
         "hyperparameter n_steps=12.5 must be a whole number"),
        (["--algo", "ppo", "--set", "bogus=1", "--run-dir", str(tmp_path / "b")],
         "hyperparameter 'bogus' is not a ppo argument"),
        (["--algo", "ppo", "--stop-at-success", "1.5"], "--stop-at-success=1.5 is outside"),
        (["--algo", "ppo", "--device", "cuda:0"], "CUDA is not available"),
        (["--algo", "ppo", "--device", "nonsense"], "is not a torch device"),
        (["--algo", "ppo", "--resume", str(ppo_run), "--force"], "--force would delete it"),
        (["--algo", "ppo", "--scenario-set", "gust_pulse_amplitude"], "expected FIELD=VALUE"),
        (["--algo", "ppo", "--scenario-set", "gust_pulse_amplitude=[30, 0]", "--run-dir",
          str(tmp_path / "s")], "--scenario-set: gust_pulse_amplitude=(30, 0) must be"),
        (["--algo", "ppo", "--scenario-set", "bogus=1", "--run-dir", str(tmp_path / "s")],
         "unexpected keyword argument 'bogus'"),
        (["--algo", "ppo", "--scenario-set", "gust_pulse_direction={sphere: 1}", "--run-dir",
          str(tmp_path / "s")], "the only mapping allowed is"),
        # the fuzz round of 2026-12-18: a traceback, a silent zero-width network, a
        # multi-line message
        (["--algo", "ppo", "--run-dir", "/proc/hauq-run/x"], "--run-dir /proc/hauq-run/x: is "
         "not writable"),
        (["--algo", "ppo", "--set", "policy_kwargs=dict(net_arch=[0])", "--run-dir",
          str(tmp_path / "b")], "layer widths must be whole numbers >= 1, got 0"),
        (["--algo", "ppo", "--set", "policy_kwargs=dict(junk=1)", "--run-dir",
          str(tmp_path / "b")], "MlpPolicy refuses it (TypeError"),
        (["--algo", "ppo", "--hyperparams", str(repeated)], "repeated key 'HAUQTakeoff-v0'"),
    ]
    import train

    for args, msg in cases:  # in this process (fast); one real process below
        with pytest.raises(SystemExit) as exit_:
            train.main([*args, "--no-progress"])
        err = capsys.readouterr().err
        assert exit_.value.code == 2 and msg in err, (args, err[-500:])
        assert msg in err.strip().splitlines()[-1]  # usage, then one error line
    for name in ("g", "c", "n", "b", "s"):
        assert not (tmp_path / name).exists()  # refused before any work
    res = _process("train.py", "--algo", "ppo", "--set", "gamma=2", "--run-dir",
               str(tmp_path / "g"), "--no-progress")
    assert res.returncode == 2 and "gamma=2 must be a finite number" in res.stderr
    assert "Traceback" not in res.stderr and not (tmp_path / "g").exists()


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


@pytest.mark.parametrize("algo", ["tqc", "crossq"])
def test_sb3_contrib_algorithms_train_evaluate_and_load_safely(algo, tmp_path):
    """TQC and CrossQ from sb3-contrib go through the same run folders, evaluation and
    safe loading as PPO and SAC (train.py's own main(), in this process)."""
    import evaluate
    import train

    run = tmp_path / algo
    assert train.main(["--algo", algo, "--total-timesteps", "300", "--n-envs", "2", "--set",
                       "learning_starts=100", "buffer_size=1000", "batch_size=32",
                       "--run-dir", str(run), *TINY]) == 0
    assert "replay_buffer.pkl" in verify_bundle(_bundle(run / "checkpoints"))["files"]
    assert evaluate.main(["--policy", algo, "--model", str(run), "--episodes", "2",
                          "--gust", "none", "--no-plots", "--no-progress",
                          "--out", str(tmp_path / "ev")]) == 0
    plain = LearnedPolicy.load(run, algo)
    safe = LearnedPolicy.load(run, algo, safe=True)
    obs = np.random.default_rng(0).normal(size=(5, 22)).astype(np.float32)
    np.testing.assert_array_equal(plain.predict(obs)[0], safe.predict(obs)[0])


def test_scenario_overrides_reach_training_and_stay_on_resume(tmp_path):
    """Random force pulses drawn into the training scenario (the rejection protocol's pulse
    with random amplitude, direction and time): the training envs draw them, args.yml keeps
    them, a resume keeps them."""
    import yaml

    from agents.training import make_vec_env
    from hauq_env.scenarios import Uniform, UnitVector

    data = {"gust_pulse_amplitude": [10, 30], "gust_pulse_start": [0.5, 4.0],
            "gust_pulse_direction": {"unit_vector": 0.0}}
    venv = make_vec_env(2, "randomized", 0, None, data)
    config = venv.venv.venv.sim.scenario
    assert config.gust_pulse_amplitude == Uniform(10.0, 30.0)
    assert config.gust_pulse_direction == UnitVector(0.0)
    run = tmp_path / "pulses"
    res = _run("train.py", "--algo", "ppo", "--total-timesteps", "256", "--n-envs", "2",
               "--set", "n_steps=128", "batch_size=128", "n_epochs=1", "--run-dir", str(run),
               "--scenario-set", "gust_pulse_amplitude=[10, 30]", "gust_pulse_start=[0.5, 4.0]",
               "gust_pulse_direction={unit_vector: 0}", *TINY)
    assert res.returncode == 0, res.stderr
    saved = yaml.safe_load((run / "args.yml").read_text())["scenario_set"]
    assert saved == data
    res = _run("train.py", "--algo", "ppo", "--resume", str(run), "--total-timesteps", "512",
               *TINY)
    assert res.returncode == 0, res.stderr
    assert yaml.safe_load((run / "args.yml").read_text())["scenario_set"] == data


def test_a_checkpoint_without_resume_state_resumes_inexactly_and_says_so(tmp_path):
    """A checkpoint of an older version (no resume_state.pkl): the run resumes from new
    episodes, says so, and makes the evaluation of the checkpoint if it is missing."""
    import json

    run = tmp_path / "run"
    args = ["--algo", "ppo", "--n-envs", "4", "--set", "n_steps=64", "batch_size=64",
            "n_epochs=1", *TINY]
    assert _run("train.py", *args, "--total-timesteps", "512", "--run-dir",
                str(run)).returncode == 0
    checkpoint = run / "checkpoints" / "step-000000000512"
    (checkpoint / "resume_state.pkl").unlink()
    manifest = json.loads((checkpoint / "manifest.json").read_text())
    del manifest["files"]["resume_state.pkl"]
    (checkpoint / "manifest.json").write_text(json.dumps(manifest))
    path = run / "evaluations.csv"
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("".join(lines[:-1]))  # the evaluation at 512 never happened
    res = _run("train.py", "--algo", "ppo", "--resume", str(run), "--total-timesteps",
               "1024", "--no-progress")
    assert res.returncode == 0, res.stderr
    assert "other random draws" in " ".join(res.stdout.split())
    again = list(csv.DictReader(path.open()))
    assert [float(r["timesteps"]) for r in again] == [256.0, 512.0, 768.0, 1024.0]


def test_training_across_both_models_and_evaluating_on_one(tmp_path, capsys):
    """``--scenario both-models``: the training envs alternate the paper model's
    randomized scenario and the physical one; the held-out evaluations fly both."""
    import evaluate
    import train
    from agents.callbacks import evaluate_success
    from hauq_env.scenarios import make_scenarios

    run = tmp_path / "mixed"
    assert train.main(["--algo", "ppo", "--scenario", "both-models", "--total-timesteps",
                       "256", "--n-envs", "4", "--set", "n_steps=64", "batch_size=64",
                       "n_epochs=1", "--run-dir", str(run), *TINY]) == 0
    policy = LearnedPolicy.load(run, "ppo")
    assert policy.files.scenario == "both-models"
    assert evaluate.main(["--policy", "ppo", "--model", str(run), "--episodes", "2",
                          "--scenario", "physical", "--gust", "none", "--no-plots",
                          "--no-progress", "--out", str(tmp_path / "ev")]) == 0
    assert "was trained on scenario" not in capsys.readouterr().err  # physical is in it
    both = evaluate_success(policy, make_scenarios("both-models"), 4)
    one = [evaluate_success(policy, c, 2) for c in make_scenarios("both-models")]
    assert both["crash_rate"] == pytest.approx(np.mean([r["crash_rate"] for r in one]))


def test_a_resume_keeps_every_setting_of_the_run_stop_at_success_among_them(tmp_path):
    from agents.options import OptionError, TrainArgs
    from agents.training import _resolved, _run_folder_and_params

    run = tmp_path / "stop"
    res = _run("train.py", "--algo", "ppo", "--total-timesteps", "256", "--n-envs", "2",
               "--set", "n_steps=128", "batch_size=128", "n_epochs=1", "--run-dir", str(run),
               "--stop-at-success", "0.99", *TINY)
    assert res.returncode == 0, res.stderr
    args = TrainArgs("ppo", resume=str(run), total_timesteps=512)
    _, _, saved = _run_folder_and_params(args)
    assert _resolved(args, saved).stop_at_success == 0.99
    with pytest.raises(OptionError, match=r"stop_at_success=0\.99"):
        _run_folder_and_params(TrainArgs("ppo", resume=str(run), stop_at_success=0.5))


def test_a_model_trained_normalised_is_never_flown_without_its_statistics(tmp_path):
    """Its statistics file deleted and the manifest edited to say normalize: false, while
    the hyperparameters it records say it was trained normalised: refused by name."""
    import json
    import shutil

    from agents.policy import LearnedPolicy

    folder = tmp_path / "ppo"
    shutil.copytree(ROOT / "models" / "ppo", folder)
    manifest = json.loads((folder / "manifest.json").read_text())
    (folder / "vecnormalize.npz").unlink()
    manifest["normalize"] = False
    manifest["files"].pop("vecnormalize.npz", None)
    (folder / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match="trained with normalised observations"):
        LearnedPolicy.load(folder)


def test_a_resumed_runs_progress_bar_counts_the_runs_timesteps(tmp_path, monkeypatch):
    """The bar of a resume that goes on from 256 to 512 timesteps shows 512 in all and
    starts at 256 (stable-baselines3's own bar would count 256 from zero)."""
    import agents.callbacks as callbacks
    from agents.options import TrainArgs
    from agents.training import train

    bars = []

    class Seen(callbacks.RunProgressBar):
        def _on_training_start(self) -> None:
            super()._on_training_start()
            bars.append((self.pbar.total, self.pbar.n))

    run = tmp_path / "run"
    res = _run("train.py", "--algo", "ppo", "--total-timesteps", "256", "--n-envs", "2",
               "--set", "n_steps=128", "batch_size=128", "n_epochs=1", "--run-dir", str(run),
               *TINY)
    assert res.returncode == 0, res.stderr
    monkeypatch.setattr("agents.training.RunProgressBar", Seen)
    train(TrainArgs("ppo", resume=str(run), total_timesteps=512, progress=True))
    assert bars == [(512, 256)]
