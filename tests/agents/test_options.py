"""Each training option is defined once (agents.options.TrainArgs): train.py's flags, the
library's errors and a trial's command line all come from it."""

from __future__ import annotations

from dataclasses import fields

import pytest

import train
from agents.options import OptionError, TrainArgs, command_line, flag, from_namespace


def test_every_field_is_a_flag_of_train_py():
    parser = train.build_parser()
    flags = {s for a in parser._actions for s in a.option_strings}
    assert {flag(f.name) for f in fields(TrainArgs)} <= flags
    assert flag("progress") == "--no-progress" and flag("run_dir") == "--run-dir"


@pytest.mark.parametrize("args", [
    TrainArgs("ppo"),
    TrainArgs("sac", total_timesteps=5000, n_envs=2, seed=3, scenario="physical",
              scenario_set={"gust_pulse_amplitude": [0, 30],
                            "gust_pulse_direction": {"unit_vector": 0.5}},
              run_dir="runs/x", device="cpu", hyperparams="h.yml",
              set=["learning_rate=1e-4", "policy_kwargs.net_arch=[64, 64]"], progress=False,
              force=True, threads=2, eval_freq=100, eval_episodes=4, checkpoint_freq=200,
              stop_at_success=0.9),
    TrainArgs("ppo", resume="runs/y", total_timesteps=10),
])
def test_the_command_line_of_some_arguments_parses_back_to_them(args):
    argv = command_line(args)
    assert argv[0] == "train.py"
    assert from_namespace(train.build_parser().parse_args(argv[1:])) == args


def test_errors_name_the_field_in_the_library_and_the_flag_on_the_command_line():
    with pytest.raises(OptionError) as err:
        TrainArgs("ppo", total_timesteps=0)
    assert str(err.value) == "total_timesteps=0 is outside the allowed range [1, inf)"
    assert err.value.render() == "--total-timesteps=0 is outside the allowed range [1, inf)"
    with pytest.raises(OptionError) as err:
        TrainArgs("ppo", resume="runs/x", force=True)
    assert str(err.value) == "resume: continues a run; force=True would delete it"
    assert err.value.render() == "--resume: continues a run; --force would delete it"
    e = OptionError("run_dir", "exists; pass {force} ({not_a_field})", value="runs/x")
    assert e.render() == "--run-dir runs/x: exists; pass --force ({not_a_field})"
    with pytest.raises(OptionError, match=r"stop_at_success=0\.0 is outside .*\(0, 1\]"):
        TrainArgs("ppo", stop_at_success=0.0)
