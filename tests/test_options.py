"""Every program's options are defined once (hauq_env/options.py): the parser's flags, the
range checks, the errors and the equivalent command line all come from the fields."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import pytest

import evaluate
import sweep
import train
import tune
from agents.options import TrainArgs
from hauq_env.evaluation.options import EvaluateArgs
from hauq_env.options import OptionError
from sweeps.options import COMMANDS, ReportArgs, RunArgs, StatusArgs
from tuning.options import TuneArgs

#: Each program's options, its parser, and a set of arguments that differ from every default.
PROGRAMS = {
    "train.py": (TrainArgs, train.build_parser, None),
    "tune.py": (TuneArgs, tune.build_parser,
                TuneArgs("crossq_jax", Path("s"), trials=3, budget_s=100.0, every_s=10.0,
                         episodes=4, scenario="physical", seed=2, startup_trials=1,
                         enqueue_best_of=Path("o"), enqueue=["width=64"], report=True)),
    "evaluate.py": (EvaluateArgs, evaluate.build_parser,
                    EvaluateArgs(["pid", "dob"], scenario="physical", episodes=5, batch_size=2,
                                 seed=3, out=Path("o"), force=True, model=Path("m"),
                                 safe_load=True, plots=False, gust="none", gust_grid=True,
                                 engine="single", video=True, progress=False, debug=True)),
}


@pytest.mark.parametrize("prog", sorted(PROGRAMS))
def test_every_field_is_a_flag_of_its_program(prog):
    cls, build, _ = PROGRAMS[prog]
    parser = build()
    dests = {a.dest for a in parser._actions}
    assert {f.name for f in fields(cls)} <= dests
    assert cls.prog == prog


@pytest.mark.parametrize("prog", [p for p, (_, _, a) in PROGRAMS.items() if a is not None])
def test_the_command_line_parses_back_to_the_same_options(prog):
    cls, build, args = PROGRAMS[prog]
    argv = args.command_line()
    assert argv[0] == prog and cls.from_namespace(build().parse_args(argv[1:])) == args
    required = {"evaluate.py": ["--policy", "pid"], "tune.py": ["--algo", "sac_jax", "--out", "s"]}
    default = cls.from_namespace(build().parse_args(required[prog]))
    assert default.command_line() == [prog, *required[prog]]


def test_a_range_error_names_the_field_then_the_flag():
    with pytest.raises(OptionError) as err:
        EvaluateArgs(["pid"], batch_size=0)
    assert str(err.value) == "batch_size=0 is outside the allowed range [1, inf)"
    assert err.value.render() == "--batch-size=0 is outside the allowed range [1, inf)"
    with pytest.raises(OptionError) as err:
        EvaluateArgs(["pid"], episodes=100_001)
    assert err.value.render() == "--episodes=100001 is outside the allowed range [1, 100000]"


@pytest.mark.parametrize("args", [
    RunArgs(Path("suites/smoke.yml"), out=Path("o"), num_cpus=2, force=True),
    RunArgs(Path("s.yml"), out=Path("o"), address="auto"),
    StatusArgs(Path("o"), json=True, all=True, cpus=4),
    ReportArgs(Path("o"), reps=500, to=Path("d")),
])
def test_each_sweep_command_line_parses_back_to_the_same_options(args):
    argv = args.command_line()
    command = argv[0].split()[1]
    assert argv[0] == f"sweep.py {command}" and COMMANDS[command][0] is type(args)
    ns = sweep._parser().parse_args([command, *argv[1:]])
    assert type(args).from_namespace(ns) == args


def test_the_sweep_refuses_cpus_for_a_cluster_it_does_not_start():
    with pytest.raises(OptionError) as err:
        RunArgs(Path("s.yml"), out=Path("o"), address="auto", num_cpus=2)
    assert err.value.render() == ("--num-cpus: applies to the local instance; a cluster has "
                                  "its own CPUs")
