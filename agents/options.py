"""The options of one training run, each defined once: :class:`TrainArgs`.

Each field (:func:`hauq_env.options.option`) holds its help text and allowed range;
``train.py`` builds its parser from the fields (:meth:`~hauq_env.options.Options.add_arguments`),
a sweep trial builds the equivalent command line from the same
(:meth:`~hauq_env.options.Options.command_line`), and the library's errors name the field
(:class:`OptionError`), which the command line shows as its flag. The flag of field
``name`` is ``--name`` with dashes (``--no-progress`` for ``progress``).

Imports neither torch nor stable-baselines3.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import MISSING, dataclass
from typing import Any, ClassVar

from agents.algorithms import ALGORITHM_NAMES
from hauq_env import options
from hauq_env.options import Options, option
from hauq_env.scenarios import scenario_names

__all__ = ["TrainArgs", "OptionError", "DEFAULTS", "RESUME_FIXED", "flag", "add_arguments",
           "from_namespace", "command_line"]


class OptionError(options.OptionError):
    """A :class:`TrainArgs` field with a value that cannot be used
    (:class:`hauq_env.options.OptionError`, its flags those of ``train.py``)."""


@dataclass
class TrainArgs(Options):
    """Arguments of one training run.

    ``None`` means "not given": a new run takes :data:`DEFAULTS`, a resumed run the value
    it was started with.

    Raises:
        OptionError: a value outside its range (checked on construction).
    """

    prog: ClassVar[str] = "train.py"

    algo: str = option("the algorithm", default=MISSING, required=True,
                       choices=ALGORITHM_NAMES)
    total_timesteps: int | None = option(
        "timesteps to train (default: the hyperparameter file's n_timesteps)", low=1)
    n_envs: int | None = option("parallel envs (default: the file's)", low=1)
    seed: int | None = option("training seed (default 0)", low=0)
    scenario: str | None = option("training scenario, or a mixture of scenarios flown by "
                                   "the envs in turn (default randomized)",
                                   choices=scenario_names())
    #: scenario field overrides as plain data (overrides_from_data), e.g. random force
    #: pulses drawn into the training scenario
    scenario_set: dict[str, Any] | None = option(
        "override scenario fields (values in YAML), e.g. gust_pulse_amplitude=[0,30] "
        "'gust_pulse_direction={unit_vector: 0}'", nargs="*", metavar="FIELD=VALUE")
    run_dir: str | None = option(
        "the run folder (default runs/<algo>/<env>__<algo>__<seed>__<time>/)")
    resume: str | None = option(
        "continue a run from its newest complete checkpoint, with its own settings (load "
        "only run folders you trust)", metavar="RUN_DIR")
    device: str = option("the learner's device (default cpu; PyTorch learners: cpu or cuda, "
                          "JAX learners: cpu)", default="cpu")
    hyperparams: str | None = option(
        "YAML file keyed by env id (default agents/hyperparams/<algo>.yml)", metavar="FILE")
    set: list[str] = option(
        "override hyperparameters, e.g. learning_rate=1e-4 n_epochs=5", default=[],
        nargs="*", metavar="KEY=VALUE")
    progress: bool = option("show a progress bar", default=True, flag_help="no progress bar")
    force: bool = option("start an existing run folder anew (its contents are deleted)",
                          default=False)
    threads: int = option("the learner's threads (default 1: small networks run fastest on "
                           "one; PyTorch's, a JAX learner's XLA threads take no bound but "
                           "CPU affinity)", default=1, low=1)
    eval_freq: int | None = option(
        "timesteps between success-rate evaluations (default 100000)", low=1)
    eval_at: list[int] = option(
        "evaluate at these timesteps (the first step at or after each) instead of every "
        "--eval-freq; a tuning trial's recorded command replays its evaluations with it",
        default=[], nargs="*", metavar="TIMESTEPS", type=int)
    eval_episodes: int | None = option("held-out episodes per evaluation (default 20)", low=1)
    checkpoint_freq: int | None = option("timesteps between checkpoints (default 200000)",
                                          low=1)
    stop_at_success: float | None = option(
        "end training at the first held-out evaluation with at least this success rate, "
        "in (0, 1] (e.g. 0.9; default: train the full budget)", low=0.0, high=1.0,
        low_open=True, metavar="RATE")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.resume and self.run_dir:
            raise self.fail("resume", "continues the run in its own folder; do not give "
                            "{run_dir}")
        if self.resume and self.force:
            raise self.fail("resume", "continues a run; {force} would delete it")
        self.eval_at = list(self.eval_at or [])  # a run from before the setting: none
        if any(isinstance(t, bool) or not isinstance(t, int) or t < 1 for t in self.eval_at) \
                or list(self.eval_at) != sorted(set(self.eval_at)):
            raise self.fail("eval_at", "must be increasing whole numbers >= 1",
                            value=" ".join(map(str, self.eval_at)))

    @classmethod
    def values_of(cls, ns: argparse.Namespace) -> dict[str, Any]:
        """The fields' values, ``scenario_set``'s ``FIELD=VALUE`` items read as YAML.

        Raises:
            OptionError: a malformed item.
        """
        values = super().values_of(ns)
        items = values["scenario_set"]
        if items is not None:
            import yaml

            values["scenario_set"] = {}
            for item in items:
                key, sep, value = item.partition("=")
                if not sep or not key:
                    raise OptionError("scenario_set", "expected FIELD=VALUE", value=repr(item))
                try:
                    values["scenario_set"][key] = yaml.safe_load(value)
                except yaml.YAMLError:
                    raise OptionError("scenario_set", "the value is not valid YAML",
                                      value=repr(item)) from None
        values["set"] = list(values["set"])
        values["eval_at"] = list(values["eval_at"] or [])
        return values

    def flag_words(self, f: Any, value: Any) -> list[str]:
        """``scenario_set`` as ``FIELD=<JSON>`` items; every other field as usual."""
        if f.name == "scenario_set":
            return [self.flag(f.name), *(f"{k}={json.dumps(v)}" for k, v in value.items())] \
                if value else []
        return super().flag_words(f, value)


OptionError.owner = TrainArgs
TrainArgs.error = OptionError

#: Defaults of the settings a new run may leave unset.
DEFAULTS: dict[str, Any] = {"seed": 0, "scenario": "randomized", "eval_freq": 100_000,
                            "eval_episodes": 20, "checkpoint_freq": 200_000,
                            "scenario_set": {}}
#: Settings a resumed run keeps from its folder; giving another value is an error.
RESUME_FIXED = ("seed", "scenario", "n_envs", "eval_freq", "eval_episodes", "checkpoint_freq",
                "hyperparams", "scenario_set", "eval_at", "stop_at_success")


def flag(name: str) -> str:
    """The command-line flag of field ``name`` (``--no-progress`` for ``progress``)."""
    return TrainArgs.flag(name)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One argument per field of :class:`TrainArgs`."""
    TrainArgs.add_arguments(parser)


def from_namespace(ns: argparse.Namespace) -> TrainArgs:
    """The :class:`TrainArgs` of parsed arguments (``scenario_set`` items read as YAML).

    Raises:
        OptionError: a malformed ``FIELD=VALUE`` item or a value out of range.
    """
    return TrainArgs.from_namespace(ns)


def command_line(args: TrainArgs) -> list[str]:
    """The ``train.py`` command line giving ``args`` (every field that differs from its
    default), e.g. for a run folder's ``command.txt``."""
    return args.command_line()
