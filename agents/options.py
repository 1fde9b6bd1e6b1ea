"""The options of one training run, each defined once: :class:`TrainArgs`.

A field's metadata holds its help text and allowed range; ``train.py`` builds its parser
from the fields (:func:`add_arguments`), a sweep trial builds the equivalent command line
from the same (:func:`command_line`), and the library's errors name the field
(:class:`OptionError`), which the command line shows as its flag. The flag of field
``name`` is ``--name`` with dashes (``--no-progress`` for ``progress``).

Imports neither torch nor stable-baselines3.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from dataclasses import MISSING, dataclass, field, fields
from typing import Any

from agents.algorithms import ALGORITHM_NAMES
from hauq_env.scenarios import scenario_names

__all__ = ["TrainArgs", "OptionError", "DEFAULTS", "RESUME_FIXED", "flag", "add_arguments",
           "from_namespace", "command_line"]


def _option(help: str, *, default: Any = None, low: float | None = None,
            high: float | None = None, low_open: bool = False, **cli: Any) -> Any:
    """A :class:`TrainArgs` field: ``help``, the range ``[low, high]`` (``(low, high]``
    with ``low_open``) of a number, and argparse keywords (``metavar``, ``choices``,
    ``nargs``)."""
    meta = {"help": help, "low": low, "high": high, "low_open": low_open, "cli": cli}
    if isinstance(default, list):
        return field(default_factory=list, metadata=meta)
    return field(default=default, metadata=meta)


@dataclass
class TrainArgs:
    """Arguments of one training run.

    ``None`` means "not given": a new run takes :data:`DEFAULTS`, a resumed run the value
    it was started with.

    Raises:
        OptionError: a value outside its range (checked on construction).
    """

    algo: str = field(metadata={"help": "the algorithm", "low": None, "high": None,
                                "low_open": False,
                                "cli": {"required": True, "choices": ALGORITHM_NAMES}})
    total_timesteps: int | None = _option(
        "timesteps to train (default: the hyperparameter file's n_timesteps)", low=1)
    n_envs: int | None = _option("parallel envs (default: the file's)", low=1)
    seed: int | None = _option("training seed (default 0)", low=0)
    scenario: str | None = _option("training scenario, or a mixture of scenarios flown by "
                                   "the envs in turn (default randomized)",
                                   choices=scenario_names())
    #: scenario field overrides as plain data (overrides_from_data), e.g. random force
    #: pulses drawn into the training scenario
    scenario_set: dict[str, Any] | None = _option(  # noqa: RUF009
        "override scenario fields (values in YAML), e.g. gust_pulse_amplitude=[0,30] "
        "'gust_pulse_direction={unit_vector: 0}'", nargs="*", metavar="FIELD=VALUE")
    run_dir: str | None = _option(
        "the run folder (default runs/<algo>/<env>__<algo>__<seed>__<time>/)")
    resume: str | None = _option(
        "continue a run from its newest complete checkpoint, with its own settings (load "
        "only run folders you trust)", metavar="RUN_DIR")
    device: str = _option("the learner's device (default cpu; PyTorch learners: cpu or cuda, "
                          "JAX learners: cpu)", default="cpu")
    hyperparams: str | None = _option(
        "YAML file keyed by env id (default agents/hyperparams/<algo>.yml)", metavar="FILE")
    set: list[str] = _option(  # noqa: RUF009
        "override hyperparameters, e.g. learning_rate=1e-4 n_epochs=5", default=[],
        nargs="*", metavar="KEY=VALUE")
    progress: bool = _option("show a progress bar", default=True, flag_help="no progress bar")
    force: bool = _option("start an existing run folder anew (its contents are deleted)",
                          default=False)
    threads: int = _option("the learner's threads (default 1: small networks run fastest on "
                           "one; PyTorch's, a JAX learner's XLA threads take no bound but "
                           "CPU affinity)", default=1, low=1)
    eval_freq: int | None = _option(
        "timesteps between success-rate evaluations (default 100000)", low=1)
    eval_episodes: int | None = _option("held-out episodes per evaluation (default 20)", low=1)
    checkpoint_freq: int | None = _option("timesteps between checkpoints (default 200000)",
                                          low=1)
    stop_at_success: float | None = _option(
        "end training at the first held-out evaluation with at least this success rate, "
        "in (0, 1] (e.g. 0.9; default: train the full budget)", low=0.0, high=1.0,
        low_open=True, metavar="RATE")

    def __post_init__(self) -> None:
        for f in fields(self):
            value, meta = getattr(self, f.name), f.metadata
            if value is None or isinstance(value, bool) or (
                    meta["low"] is None and meta["high"] is None):
                continue
            low, high = meta["low"], meta["high"]
            if not isinstance(value, (int, float)) or math.isnan(value) or (
                    low is not None and (value <= low if meta["low_open"] else value < low)
            ) or (high is not None and value > high):
                lo = "(-inf" if low is None else ("(" if meta["low_open"] else "[") + f"{low:g}"
                hi = "inf)" if high is None else f"{high:g}]"
                raise OptionError(f.name, f"is outside the allowed range {lo}, {hi}",
                                  value=value, assign=True)
        if self.resume and self.run_dir:
            raise OptionError("resume", "continues the run in its own folder; do not give "
                              "{run_dir}")
        if self.resume and self.force:
            raise OptionError("resume", "continues a run; {force} would delete it")


#: Defaults of the settings a new run may leave unset.
DEFAULTS: dict[str, Any] = {"seed": 0, "scenario": "randomized", "eval_freq": 100_000,
                            "eval_episodes": 20, "checkpoint_freq": 200_000,
                            "scenario_set": {}}
#: Settings a resumed run keeps from its folder; giving another value is an error.
RESUME_FIXED = ("seed", "scenario", "n_envs", "eval_freq", "eval_episodes", "checkpoint_freq",
                "hyperparams", "scenario_set")

_FIELDS = {f.name: f for f in fields(TrainArgs)}


def flag(name: str) -> str:
    """The command-line flag of field ``name`` (``--no-progress`` for ``progress``)."""
    if _FIELDS[name].default is True:
        return f"--no-{name.replace('_', '-')}"
    return f"--{name.replace('_', '-')}"


def _library_name(name: str) -> str:
    """How the library names field ``name`` in a message (``force=True`` for a switch)."""
    default = _FIELDS[name].default
    return f"{name}={not default}" if isinstance(default, bool) else name


class OptionError(ValueError):
    """A :class:`TrainArgs` field with a value that cannot be used.

    ``str()`` names fields as the library does (``resume=...``); :meth:`render` names them
    as the command line does (``--resume ...``). ``problem`` may name other fields as
    ``{field}``.

    Attributes:
        option: the field. problem: what is wrong. value: the value (or ``None``).
        assign: name the value as ``option=value`` (``--flag=value``), not ``--flag value:``.
    """

    def __init__(self, option: str, problem: str, value: Any = None,
                 assign: bool = False) -> None:
        self.option, self.problem, self.value, self.assign = option, problem, value, assign
        super().__init__(self.render(cli=False))

    def render(self, cli: bool = True) -> str:
        """The message with every field named as the command line (``cli``) or the
        library names it."""
        name = flag if cli else _library_name
        head = name(self.option)
        if self.value is not None:
            head = (f"{flag(self.option) if cli else self.option}={self.value}" if self.assign
                    else f"{head} {self.value}" if cli else f"{self.option}={self.value}")
        problem = re.sub(r"\{(\w+)\}",
                         lambda m: name(m[1]) if m[1] in _FIELDS else m[0], self.problem)
        return f"{head}{' ' if self.assign else ': '}{problem}"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One argument per field of :class:`TrainArgs`."""
    for f in fields(TrainArgs):
        meta, cli = f.metadata, dict(f.metadata["cli"])
        if isinstance(f.default, bool):
            parser.add_argument(flag(f.name), dest=f.name,
                                help=cli.get("flag_help", meta["help"]),
                                action="store_false" if f.default else "store_true")
            continue
        kind = {"int | None": int, "float | None": float, "int": int}.get(str(f.type), str)
        if "nargs" not in cli:
            cli["type"] = kind
        default = [] if f.default_factory is list else (
            None if f.default is MISSING else f.default)
        parser.add_argument(flag(f.name), default=default, help=meta["help"], **cli)


def from_namespace(ns: argparse.Namespace) -> TrainArgs:
    """The :class:`TrainArgs` of parsed arguments (``scenario_set`` items read as YAML).

    Raises:
        OptionError: a malformed ``FIELD=VALUE`` item or a value out of range.
    """
    values = {f.name: getattr(ns, f.name) for f in fields(TrainArgs)}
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
    return TrainArgs(**values)


def command_line(args: TrainArgs) -> list[str]:
    """The ``train.py`` command line giving ``args`` (every field that differs from its
    default), e.g. for a run folder's ``command.txt``."""
    argv = ["train.py"]
    for f in fields(TrainArgs):
        value = getattr(args, f.name)
        default = [] if f.default_factory is list else f.default
        if value == default or (value is None and f.default is not MISSING):
            continue
        if isinstance(value, bool):
            argv.append(flag(f.name))
        elif f.name == "scenario_set":
            if value:
                argv += [flag(f.name), *(f"{k}={json.dumps(v)}" for k, v in value.items())]
        elif isinstance(value, list):
            if value:
                argv += [flag(f.name), *map(str, value)]
        else:
            argv += [flag(f.name), str(value)]
    return argv
