"""Fuzzed command lines: every outcome of evaluate.py and train.py is a success or a
one-line error with exit code 2, never a traceback."""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import evaluate  # noqa: E402
import train  # noqa: E402

_COUNTER = itertools.count()


def _outcome(main, argv: list[str], capsys) -> None:
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    err = capsys.readouterr().err
    assert code in (0, 2), (argv, code, err)
    if code == 2:
        lines = [line for line in err.splitlines() if line.startswith(("evaluate.py:",
                                                                        "train.py:"))]
        assert len(lines) == 1 and "error" in lines[0], (argv, err)
    assert "Traceback" not in err


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(policies=st.lists(st.sampled_from(["pid", "zero", "dqn", "", "ppo", "x:y",
                                          "baselines.pid:PIDController", "os:getcwd"]),
                         min_size=1, max_size=3),
       scenario=st.sampled_from(["paper", "ocean", "physical-calm", ""]),
       episodes=st.sampled_from(["1", "0", "-3", "x", "1.5", "nan", "2"]),
       seed=st.sampled_from(["0", "-1", "x", "7"]),
       gust=st.sampled_from(["none", "standard", "tornado", "wind-5ms"]),
       model=st.sampled_from([None, "models/ppo", "nothing.zip", "evaluate.py", "models"]),
       extra=st.lists(st.sampled_from(["--force", "--no-plots", "--bogus", "--safe-load"]),
                      max_size=2))
@example(policies=["ppo", "os:getcwd"], scenario="paper", episodes="1", seed="0",
         gust="none", model=None, extra=[])  # a warning for ppo, then the plug-in's error
def test_evaluate_command_lines(tmp_path, capsys, policies, scenario, episodes, seed, gust,
                                model, extra):
    argv = ["--policy", *policies, "--scenario", scenario, "--episodes", episodes,
            "--seed", seed, "--gust", gust, "--no-progress", "--no-plots",
            "--out", str(tmp_path / f"out{next(_COUNTER)}"), *extra]
    if model is not None:
        argv += ["--model", str(ROOT / model)]
    _outcome(evaluate.main, argv, capsys)


@settings(max_examples=12, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(algo=st.sampled_from(["ppo", "sac", "dqn"]),
       timesteps=st.sampled_from(["64", "0", "-1", "x"]),
       n_envs=st.sampled_from(["2", "0"]),
       sets=st.lists(st.sampled_from(["gamma=2", "clip_range=nan", "bogus=1", "n_steps=32",
                                      "batch_size=32", "learning_starts=16", "tau=0",
                                      "policy_kwargs.net_arch=[8]", "ent_coef=-1", "noequals"]),
                     max_size=3),
       extra=st.lists(st.sampled_from(["--device", "--threads", "--resume"]), max_size=1))
@pytest.mark.filterwarnings("ignore")
def test_train_command_lines(tmp_path, capsys, algo, timesteps, n_envs, sets, extra):
    argv = ["--algo", algo, "--total-timesteps", timesteps, "--n-envs", n_envs,
            "--eval-episodes", "1", "--eval-freq", "100000", "--checkpoint-freq", "100000",
            "--no-progress", "--run-dir", str(tmp_path / f"run{next(_COUNTER)}")]
    if sets:
        argv += ["--set", *sets]
    values = {"--device": "tpu", "--threads": "0", "--resume": str(tmp_path)}
    for flag in extra:
        argv += [flag, values[flag]]
    _outcome(train.main, argv, capsys)
