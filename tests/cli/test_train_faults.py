"""train.py under faults: SIGINT/SIGTERM, kill -9 during checkpoint and best-model writes,
a damaged newest checkpoint, --force on an old run, --resume with the run's own settings.
Every checkpoint, best and final model on disk is complete, and --resume continues from the
newest complete checkpoint and says which. The runs a signal or a kill stops are real
processes; the others (resumes, runs that make a folder to damage) run in this one."""

from __future__ import annotations

import csv
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from agents.bundle import bundles, is_bundle, read_manifest, verify_bundle
from tests.programs import Completed, run_cli

ROOT = Path(__file__).resolve().parents[2]
PPO = ["--algo", "ppo", "--n-envs", "4", "--set", "n_steps=64", "batch_size=64",
       "n_epochs=1", "--no-progress", "--eval-episodes", "2"]


def _train(*args: str) -> Completed:
    """A run that no signal interrupts: in this process (:mod:`tests.programs`)."""
    return run_cli("train.py", *args)


def _start(*args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, str(ROOT / "train.py"), *args], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _start_long_run(run: Path) -> subprocess.Popen:
    """A PPO run far longer than any test, two seconds into training (no checkpoint or
    evaluation due), for a signal to interrupt."""
    proc = _start(*PPO, "--total-timesteps", "10000000", "--checkpoint-freq", "100000000",
                  "--eval-freq", "1000000", "--run-dir", str(run))
    _wait_for(lambda: (run / "manifest.json").exists())
    time.sleep(2.0)
    return proc


def _wait_for(path_glob, timeout: float = 120.0) -> None:
    end = time.time() + timeout
    while time.time() < end:
        if path_glob():
            return
        time.sleep(0.2)
    raise AssertionError("timed out")


def _all_complete(run: Path) -> None:
    for slot in ("checkpoints", "best", "final"):
        for _, folder in bundles(run / slot):
            verify_bundle(folder)  # raises, naming the file, if anything is off


def test_sigint_saves_a_checkpoint_and_exits_with_one_line(tmp_path):
    run = tmp_path / "r"
    proc = _start(*PPO, "--total-timesteps", "10000000", "--checkpoint-freq", "1024",
                  "--eval-freq", "1000000", "--run-dir", str(run))
    _wait_for(lambda: bundles(run / "checkpoints"))
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGINT, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("train.py: SIGINT: stopped at step-"), err
    assert "Traceback" not in err
    _all_complete(run)
    newest = bundles(run / "checkpoints")[-1][1]
    assert newest.name in lines[0]
    steps = read_manifest(newest)["timesteps"]
    res = _train("--algo", "ppo", "--resume", str(run), "--total-timesteps",
                 str(steps + 256), "--no-progress")
    assert res.returncode == 0, res.stderr
    assert f"resuming from {newest}" in res.stdout.replace("\n", "")
    assert read_manifest(bundles(run / "final")[-1][1])["timesteps"] >= steps + 256


def test_sigterm_saves_a_checkpoint_too(tmp_path):
    run = tmp_path / "t"
    proc = _start_long_run(run)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + signal.SIGTERM, err
    assert "SIGTERM: stopped at step-" in err and "Traceback" not in err
    assert len(bundles(run / "checkpoints")) == 1  # the one the signal saved
    _all_complete(run)


@pytest.mark.parametrize("delay", [4.0, 7.0, 10.0])
def test_kill_9_at_any_moment_leaves_every_saved_model_complete(tmp_path, delay):
    run = tmp_path / "k"
    proc = _start(*PPO, "--total-timesteps", "10000000", "--checkpoint-freq", "256",
                  "--eval-freq", "256", "--run-dir", str(run))
    time.sleep(delay)
    proc.kill()
    proc.communicate()
    _all_complete(run)
    if not bundles(run / "checkpoints"):
        return  # killed before the first checkpoint: nothing to resume, nothing lost
    res = _train("--algo", "ppo", "--resume", str(run), "--total-timesteps", "1", "--no-progress")
    # (1 timestep is below what was reached: the run refuses, after finding its checkpoint)
    assert res.returncode == 2 and "raise --total-timesteps" in res.stderr


def test_resume_passes_over_a_damaged_newest_checkpoint(tmp_path):
    run = tmp_path / "d"
    res = _train(*PPO, "--total-timesteps", "512", "--checkpoint-freq", "256",
                 "--eval-freq", "256", "--run-dir", str(run))
    assert res.returncode == 0, res.stderr
    good = bundles(run / "checkpoints")[-1][1]
    broken = run / "checkpoints" / "step-000000999999"
    broken.mkdir()
    (broken / "model.zip").write_bytes((good / "model.zip").read_bytes()[:100])
    (broken / "manifest.json").write_text((good / "manifest.json").read_text())
    assert not is_bundle(broken)
    res = _train("--algo", "ppo", "--resume", str(run), "--total-timesteps", "1024",
                 "--no-progress")
    assert res.returncode == 0, res.stderr
    text = res.stdout.replace("\n", "")
    assert f"passing over the incomplete checkpoint {broken}" in text
    assert f"resuming from {good}" in text


def test_resume_finishes_a_run_stopped_after_its_last_checkpoint(tmp_path, capsys):
    """A run killed after its checkpoint at the budget but before its final model: resume
    writes the final model (and its evaluation) instead of refusing."""
    import shutil

    run = tmp_path / "f"
    res = _train(*PPO, "--total-timesteps", "512", "--checkpoint-freq", "256",
                 "--eval-freq", "256", "--run-dir", str(run))
    assert res.returncode == 0, res.stderr
    assert bundles(run / "checkpoints")[-1][0] == 512
    shutil.rmtree(run / "final")
    res = _train("--algo", "ppo", "--resume", str(run), "--no-progress")
    assert res.returncode == 0, res.stderr
    assert "the budget is reached; writing the final model" in res.stdout.replace("\n", " ")
    assert [n for n, _ in bundles(run / "final")] == [512]
    _all_complete(run)
    import train  # nothing left to do: refused (in this process: no new interpreter)

    with pytest.raises(SystemExit) as exit_:
        train.main(["--algo", "ppo", "--resume", str(run), "--no-progress"])
    assert exit_.value.code == 2
    assert "already at 512 of 512 timesteps" in capsys.readouterr().err.strip().splitlines()[-1]


def test_resume_keeps_the_run_settings_and_refuses_contradicting_flags(tmp_path, capsys):
    import train

    run = tmp_path / "s"
    res = _train(*PPO, "--total-timesteps", "512", "--checkpoint-freq", "256",
                 "--eval-freq", "384", "--seed", "3", "--run-dir", str(run))
    assert res.returncode == 0, res.stderr
    for flag, words in ((["--eval-freq", "100"], "the run has eval_freq=384"),
                        (["--seed", "4"], "the run has seed=3")):  # in this process
        with pytest.raises(SystemExit) as exit_:
            train.main(["--algo", "ppo", "--resume", str(run), *flag, "--no-progress"])
        assert exit_.value.code == 2
        assert words in capsys.readouterr().err.strip().splitlines()[-1]
    res = _train("--algo", "ppo", "--resume", str(run), "--total-timesteps", "1280",
                 "--no-progress")
    assert res.returncode == 0, res.stderr
    rows = list(csv.DictReader((run / "evaluations.csv").open()))
    resumed = sorted({float(r["timesteps"]) for r in rows if float(r["timesteps"]) > 512})
    assert resumed and all(b - a >= 384 for a, b in zip([512.0, *resumed], resumed, strict=False))
    assert yaml.safe_load((run / "args.yml").read_text())["seed"] == 3


def test_force_starts_an_old_run_folder_from_empty(tmp_path):
    run = tmp_path / "f"
    res = _train(*PPO, "--total-timesteps", "512", "--checkpoint-freq", "256",
                 "--eval-freq", "256", "--run-dir", str(run))
    assert res.returncode == 0, res.stderr
    (run / "stale.txt").write_text("from the old run")
    res = _train(*PPO, "--total-timesteps", "256", "--checkpoint-freq", "256",
                 "--eval-freq", "256", "--run-dir", str(run), "--force")
    assert res.returncode == 0, res.stderr
    assert not (run / "stale.txt").exists()
    rows = list(csv.DictReader((run / "evaluations.csv").open()))
    assert max(float(r["timesteps"]) for r in rows) <= 512  # none of the old curve is left
    assert all(read_manifest(f)["timesteps"] <= 512 for _, f in bundles(run / "checkpoints"))


def test_a_second_sigint_stops_at_once(tmp_path):
    run = tmp_path / "twice"
    proc = _start_long_run(run)
    proc.send_signal(signal.SIGINT)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGINT
    assert "Traceback" not in err and len([x for x in err.splitlines() if x.strip()]) == 1
    _all_complete(run)  # whatever was written is whole


_KILL_IN_WRITE = r"""
import os, signal, sys
sys.argv = sys.argv[1:]  # [train.py, its arguments...]
import agents.bundle as bundle
target, nth = os.environ["KILL_AT"], int(os.environ["KILL_NTH"])
calls = {"n": 0}
original = bundle.Normalization.save

def dying_save(self, path):
    # model.zip is already written into the staged folder: die before the statistics
    in_slot = f"/{target}/" in str(path)
    if in_slot:
        calls["n"] += 1
        if calls["n"] == nth:
            os.kill(os.getpid(), signal.SIGKILL)
    return original(self, path)

bundle.Normalization.save = dying_save
import runpy
runpy.run_path(sys.argv[0], run_name="__main__")
"""


@pytest.mark.parametrize(("slot", "nth"), [("checkpoints", 3), ("best", 2)])
def test_a_kill_inside_a_model_write_loses_nothing_complete(tmp_path, slot, nth):
    """Killed at a chosen moment: inside the write of a checkpoint (or of a new best model),
    after its model.zip and before its statistics. The previous ones stay complete and the
    run resumes."""
    run = tmp_path / "w"
    env = {**__import__("os").environ, "KILL_AT": slot, "KILL_NTH": str(nth)}
    res = subprocess.run([sys.executable, "-c", _KILL_IN_WRITE, str(ROOT / "train.py"), *PPO,
                          "--total-timesteps", "100000", "--checkpoint-freq", "256",
                          "--eval-freq", "256", "--run-dir", str(run)], cwd=ROOT,
                         capture_output=True, text=True, timeout=600, env=env)
    assert res.returncode == -signal.SIGKILL, res.stderr[-2000:]
    _all_complete(run)
    assert len(bundles(run / slot)) >= 1  # the earlier one survived, whole
    leftovers = [p.name for p in (run / slot).iterdir() if ".partial-" in p.name]
    assert leftovers  # the interrupted write is visible only under its temporary name
    newest = bundles(run / "checkpoints")[-1][1]
    steps = read_manifest(newest)["timesteps"]
    res = _train("--algo", "ppo", "--resume", str(run), "--total-timesteps",
                 str(steps + 256), "--no-progress")
    assert res.returncode == 0, res.stderr
    assert f"resuming from {newest}" in res.stdout.replace("\n", "")
    _all_complete(run)


def test_force_deletes_only_a_run_folder(tmp_path):
    precious = tmp_path / "thesis"
    precious.mkdir()
    (precious / "chapter1.tex").write_text("months of work")
    for run_dir in (str(precious), ""):
        res = _train(*PPO, "--total-timesteps", "64", "--run-dir", run_dir, "--force")
        assert res.returncode == 2, res.stderr
        assert ("is not a run folder (no config.yml" in res.stderr
                or "is empty; give a folder" in res.stderr), res.stderr
    assert (precious / "chapter1.tex").read_text() == "months of work"
