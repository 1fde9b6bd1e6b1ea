"""rl-baselines3-zoo, the real client: its own CLI trains from the shipped hyperparameter
files, and loads an exported model with its normalisation (enjoy, record_video)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

import hauq_env  # noqa: F401
from agents.policy import LearnedPolicy
from hauq_env import ENV_ID
from tests.clients import commands as cmd
from tests.clients.commands import ROOT

ENV = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def _run(argv: list[str], cwd, timeout: float = 600) -> subprocess.CompletedProcess:
    res = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                         env=ENV)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-4000:]
    return res


@pytest.fixture()
def workdir(tmp_path):
    """A folder holding the repository's hyperparameter files and models, as the docs'
    commands expect (they run from the repository root)."""
    shutil.copytree(ROOT / "agents" / "hyperparams", tmp_path / "agents" / "hyperparams")
    shutil.copytree(ROOT / "models" / "ppo", tmp_path / "models" / "ppo")
    return tmp_path


@pytest.mark.parametrize("command, extra", [
    (cmd.ZOO_TRAIN_PPO, ["-n", "2000"]),
    # learning starts at 1000 steps in the file: start at once so SAC takes gradient steps
    (cmd.ZOO_TRAIN_SAC, ["-n", "600", "--hyperparams", "learning_starts:100"]),
], ids=["ppo", "sac"])
def test_zoo_trains_from_the_shipped_file(command, extra, workdir):
    assert cmd.on_page(command)
    res = _run(cmd.argv(command, *extra, "--log-folder", "logs", "--eval-freq", "-1",
                        "--seed", "0"), workdir)
    algo = command.split("--algo ")[1].split()[0]
    run = workdir / "logs" / algo / "HAUQTakeoff-v0_1"
    assert (run / "HAUQTakeoff-v0.zip").is_file()
    assert (run / "HAUQTakeoff-v0" / "vecnormalize.pkl").is_file()  # normalize: from the file
    config = yaml.load((run / "HAUQTakeoff-v0" / "config.yml").read_text(),
                       Loader=yaml.UnsafeLoader)
    config = dict(config)
    shipped = yaml.safe_load((ROOT / "agents" / "hyperparams" / f"{algo}.yml").read_text())
    assert config["policy_kwargs"] == shipped[ENV_ID]["policy_kwargs"]  # our string, read
    assert "Normalization activated" in res.stdout


def test_zoo_optimize_runs_on_the_shipped_file(workdir):
    assert cmd.on_page(cmd.ZOO_OPTIMIZE)
    # two envs instead of 32 and a tiny budget: the sampler's n_steps still gives one rollout
    res = _run(cmd.argv(cmd.ZOO_OPTIMIZE, "--n-timesteps", "1000", "--hyperparams",
                        "n_envs:2", "--log-folder", "logs", "--seed", "0"), workdir)
    assert res.stderr.count("finished with value") + res.stdout.count(
        "finished with value") == 2
    assert list((workdir / "logs" / "ppo").glob("report_HAUQTakeoff-v0_2-trials-*.csv"))


def _own_returns(n_episodes: int) -> list[float]:
    """Our own evaluation of the shipped PPO on the seeds the zoo's enjoy uses (one env,
    reset(seed=0) once, then its generator)."""
    policy = LearnedPolicy.load(ROOT / "models" / "ppo")
    env = gym.make("HAUQTakeoff-v0", scenario="randomized")
    out = []
    obs, _ = env.reset(seed=0)
    for _ in range(n_episodes):
        total, done = 0.0, False
        while not done:
            action, _ = policy.predict(obs[None], deterministic=True)
            obs, r, term, trunc, _ = env.step(action[0])
            total += float(np.float32(r))
            done = term or trunc
        out.append(total)
        obs, _ = env.reset()
    return out


def test_exported_model_flies_in_the_zoo_with_its_statistics(workdir):
    assert cmd.on_page(cmd.EXPORT) and cmd.on_page(cmd.ENJOY) and cmd.on_page(cmd.RECORD)
    _run(cmd.argv(cmd.EXPORT), workdir)
    exp = workdir / "zoo-models" / "ppo" / "HAUQTakeoff-v0_1"
    assert (exp / "HAUQTakeoff-v0" / "vecnormalize.pkl").is_file()
    res = _run(cmd.argv(cmd.ENJOY, "-n", "5000", "--seed", "0"), workdir)
    assert "Loading running average" in res.stdout
    theirs = [float(x) for x in re.findall(r"Episode Reward: (-?[\d.]+)", res.stdout)]
    assert len(theirs) == 10
    ours = _own_returns(len(theirs))
    mean_theirs, mean_ours = np.mean(theirs), np.mean(ours)
    assert abs(mean_theirs - mean_ours) <= 0.10 * abs(mean_ours)  # the criterion
    np.testing.assert_allclose(theirs, ours, atol=0.02)  # in fact the same episodes
    assert mean_ours > 600  # and the model flies (unnormalised it scores about 10)

    res = _run(cmd.argv(cmd.RECORD, "-n", "200"), workdir)
    videos = list((workdir / "videos").glob("*.mp4"))
    assert len(videos) == 1
    import imageio

    with imageio.get_reader(videos[0]) as reader:
        assert reader.count_frames() == 201  # the reset frame and 200 steps


@pytest.mark.jax  # loads the JAX model in this process: run last (tests/conftest.py)
def test_the_zoo_trains_a_jax_learner_and_flies_its_export(workdir):
    """Through the launcher (which adds sbx's classes to the zoo's table): the zoo's train
    from the shipped sac_jax file, then enjoy of that model exported from a train.py run."""
    assert cmd.on_page(cmd.ZOO_TRAIN_JAX) and cmd.on_page(cmd.ENJOY_JAX)
    _run(cmd.argv(cmd.ZOO_TRAIN_JAX, "-n", "600", "--hyperparams", "learning_starts:100",
                  "--log-folder", "logs", "--eval-freq", "-1", "--seed", "0"), workdir)
    run = workdir / "logs" / "sac_jax" / "HAUQTakeoff-v0_1"
    assert (run / "HAUQTakeoff-v0.zip").is_file()
    model = LearnedPolicy.load(run / "HAUQTakeoff-v0.zip", algo="sac_jax")
    assert type(model.model).__module__ == "sbx.sac.sac"
    ours = workdir / "ours"
    _run([*cmd.argv("python train.py"), "--algo", "sac_jax", "--total-timesteps", "600",
          "--n-envs", "2", "--set", "learning_starts=100", "--eval-freq", "600",
          "--eval-episodes", "2", "--no-progress", "--run-dir", str(ours)], ROOT)
    _run(cmd.argv(f"python -m agents.zoo_export {ours} --out zoo-models"), workdir)
    res = _run(cmd.argv(cmd.ENJOY_JAX, "-n", "300", "--seed", "0"), workdir)
    assert "Loading running average" in res.stdout  # with its statistics
    assert re.search(r"Episode Reward: -?[\d.]+", res.stdout)


def test_export_refuses_to_overwrite_and_names_the_folder(workdir, capsys, monkeypatch):
    from agents import zoo_export

    monkeypatch.chdir(workdir)
    out = ["models/ppo", "--out", "zoo-models", "--exp-id", "3"]
    assert zoo_export.main(out) == 0
    first = (workdir / "zoo-models/ppo/HAUQTakeoff-v0_3/HAUQTakeoff-v0/config.yml").read_text()
    for argv, fragment in [(out, "HAUQTakeoff-v0_3 exists; pass --force"),
                           ([*out[:3], "--exp-id", "0"], "--exp-id=0 is outside the allowed"),
                           (["models/none", "--out", "z"], "models/none does not exist")]:
        with pytest.raises(SystemExit) as exit_:
            zoo_export.main(argv)
        err = capsys.readouterr().err
        assert exit_.value.code == 2 and fragment in err and "Traceback" not in err
    assert zoo_export.main([*out, "--force"]) == 0
    assert zoo_export.main(out[:3]) == 0  # the next free id
    assert (workdir / "zoo-models/ppo/HAUQTakeoff-v0_4").is_dir()
    again = (workdir / "zoo-models/ppo/HAUQTakeoff-v0_3/HAUQTakeoff-v0/config.yml").read_text()
    assert again == first and not list((workdir / "zoo-models/ppo").glob(".*"))


def test_zoo_launcher_refuses_an_unknown_script(capsys):
    from agents import zoo

    assert zoo.main(["plot_everything"]) == 2
    assert "script 'plot_everything' is not one of train, enjoy" in capsys.readouterr().err


@pytest.mark.parametrize("algo", ["../../escaped", "/tmp/abs", 3, None])
def test_export_refuses_a_manifest_algo_that_is_not_an_algorithm(tmp_path, capsys, algo):
    """The exported folder is named after the manifest's algo: a path there, or anything
    but an algorithm's name, is refused before anything is written."""
    import json

    from agents import zoo_export

    model = tmp_path / "model"
    shutil.copytree(Path(__file__).resolve().parents[2] / "models" / "ppo", model)
    manifest = json.loads((model / "manifest.json").read_text())
    (model / "manifest.json").write_text(json.dumps({**manifest, "algo": algo}))
    out = tmp_path / "deep" / "er" / "zoo"
    with pytest.raises(SystemExit) as exit_:
        zoo_export.main([str(model), "--out", str(out)])
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and "Traceback" not in err
    assert "names no algorithm" in err or "manifest" in err, err
    assert not (tmp_path / "deep").exists() and not Path("/tmp/abs").exists()
