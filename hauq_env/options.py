"""Program options defined once, as dataclass fields: the command line, the checks and the
errors all come from the field.

A field made with :func:`option` holds its help text, its allowed range and its argparse
keywords. A dataclass of such fields deriving from :class:`Options` checks every range on
construction, builds its parser's arguments (:meth:`Options.add_arguments`), is built from
parsed arguments (:meth:`Options.from_namespace`) and gives back the command line that
makes it (:meth:`Options.command_line`). The library's errors name the field
(:class:`OptionError`); the command line shows them with the flag. The flag of field
``name`` is ``--name`` with dashes; a switch that is on by default is ``--no-name``.

``train.py`` (:class:`agents.options.TrainArgs`), ``evaluate.py``, ``sweep.py`` and
``tune.py`` define their options this way.
"""

from __future__ import annotations

import argparse
import math
import re
from dataclasses import MISSING, Field, field, fields
from pathlib import Path
from typing import Any, ClassVar

__all__ = ["option", "Options", "OptionError", "flag_of", "folder_argument"]


def option(help: str, *, default: Any = None, low: float | None = None,
           high: float | None = None, low_open: bool = False, **cli: Any) -> Any:
    """A field of an :class:`Options` dataclass: ``help``, the range ``[low, high]``
    (``(low, high]`` with ``low_open``) of a number, and argparse keywords (``metavar``,
    ``choices``, ``nargs``, ``required``; ``flag_help`` for a switch's flag)."""
    meta = {"help": help, "low": low, "high": high, "low_open": low_open, "cli": cli}
    if default is MISSING:  # a required field
        return field(metadata=meta)
    if isinstance(default, list):
        return field(default_factory=list, metadata=meta)
    return field(default=default, metadata=meta)


def folder_argument(text: str) -> Path:
    """An argparse ``type`` for an output folder: a path that is not empty."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r} is empty; give a folder")
    return Path(text)


def _field_default(f: Field) -> Any:
    if f.default_factory is not MISSING:  # type: ignore[misc]
        return f.default_factory()  # type: ignore[misc]
    return f.default


def flag_of(f: Field) -> str:
    """The command-line flag of field ``f`` (``--no-progress`` for a switch on by
    default)."""
    dashed = f.name.replace("_", "-")
    return f"--no-{dashed}" if f.default is True else f"--{dashed}"


class OptionError(ValueError):
    """A field with a value that cannot be used.

    ``str()`` names fields as the library does (``resume=...``); :meth:`render` names them
    as the command line does (``--resume ...``). ``problem`` may name other fields of the
    same options as ``{field}``.

    Attributes:
        option: the field. problem: what is wrong. value: the value (or ``None``).
        assign: name the value as ``option=value`` (``--flag=value``), not ``--flag value:``.
        owner: the :class:`Options` class the field belongs to (its flags; a subclass may
            set a default).
    """

    owner: ClassVar[type | None] = None

    def __init__(self, option: str, problem: str, value: Any = None, assign: bool = False,
                 owner: type | None = None) -> None:
        self.option, self.problem, self.value, self.assign = option, problem, value, assign
        if owner is not None:
            self.owner = owner  # type: ignore[misc]
        super().__init__(self.render(cli=False))

    def _fields(self) -> dict[str, Field]:
        return {f.name: f for f in fields(self.owner)} if self.owner is not None else {}

    def _flag(self, name: str) -> str:
        known = self._fields()
        return flag_of(known[name]) if name in known else f"--{name.replace('_', '-')}"

    def _library_name(self, name: str) -> str:
        known = self._fields()
        default = known[name].default if name in known else None
        return f"{name}={not default}" if isinstance(default, bool) else name

    def render(self, cli: bool = True) -> str:
        """The message with every field named as the command line (``cli``) or the
        library names it."""
        name = self._flag if cli else self._library_name
        head = name(self.option)
        if self.value is not None:
            head = (f"{self._flag(self.option) if cli else self.option}={self.value}"
                    if self.assign else f"{head} {self.value}" if cli
                    else f"{self.option}={self.value}")
        known = self._fields()
        problem = re.sub(r"\{(\w+)\}",
                         lambda m: name(m[1]) if m[1] in known else m[0], self.problem)
        return f"{head}{' ' if self.assign else ': '}{problem}"


class Options:
    """The base of a dataclass of :func:`option` fields (see the module docstring).

    Class attributes:
        error: the :class:`OptionError` subclass its errors are.
        prog: the program whose command line :meth:`command_line` writes.
    """

    error: ClassVar[type[OptionError]] = OptionError
    prog: ClassVar[str] = ""

    def __post_init__(self) -> None:
        self.check_ranges()

    def fail(self, option: str, problem: str, value: Any = None,
             assign: bool = False) -> OptionError:
        """The error naming ``option`` of these options (to raise)."""
        return self.error(option, problem, value=value, assign=assign, owner=type(self))

    def check_ranges(self) -> None:
        """Raise :class:`OptionError` for a number outside its field's range (NaN and
        infinity are outside every range)."""
        for f in fields(self):  # type: ignore[arg-type]
            value, meta = getattr(self, f.name), f.metadata
            if value is None or isinstance(value, bool) or (
                    meta.get("low") is None and meta.get("high") is None):
                continue
            low, high = meta["low"], meta["high"]
            if not isinstance(value, (int, float)) or not math.isfinite(value) or (
                    low is not None and (value <= low if meta["low_open"] else value < low)
            ) or (high is not None and value > high):
                lo = "(-inf" if low is None else ("(" if meta["low_open"] else "[") + f"{low:g}"
                hi = "inf)" if high is None else f"{high:g}]"
                raise self.fail(f.name, f"is outside the allowed range {lo}, {hi}",
                                value=value, assign=True)

    @classmethod
    def flag(cls, name: str) -> str:
        """The command-line flag of field ``name``."""
        return flag_of({f.name: f for f in fields(cls)}[name])  # type: ignore[arg-type]

    @classmethod
    def add_arguments(cls, parser: argparse.ArgumentParser) -> None:
        """One argument per field (a positional one for a field whose ``cli`` says
        ``positional``)."""
        for f in fields(cls):  # type: ignore[arg-type]
            meta, cli = f.metadata, dict(f.metadata["cli"])
            if isinstance(f.default, bool):
                parser.add_argument(flag_of(f), dest=f.name,
                                    help=cli.get("flag_help", meta["help"]),
                                    action="store_false" if f.default else "store_true")
                continue
            cli.pop("flag_help", None)
            kind = cli.pop("type", None) or {"int | None": int, "float | None": float,
                                             "int": int, "float": float}.get(str(f.type))
            if kind is not None:
                cli["type"] = kind
            if cli.pop("positional", False):
                parser.add_argument(f.name, help=meta["help"], **cli)
                continue
            default = None if f.default is MISSING and f.default_factory is MISSING \
                else _field_default(f)  # type: ignore[misc]
            parser.add_argument(flag_of(f), dest=f.name, default=default, help=meta["help"],
                                **cli)

    @classmethod
    def values_of(cls, ns: argparse.Namespace) -> dict[str, Any]:
        """The fields' values in parsed arguments (a subclass converts some)."""
        return {f.name: getattr(ns, f.name) for f in fields(cls)}  # type: ignore[arg-type]

    @classmethod
    def from_namespace(cls, ns: argparse.Namespace) -> Any:
        """The options of parsed arguments.

        Raises:
            OptionError: a value out of range, or one the subclass cannot convert.
        """
        return cls(**cls.values_of(ns))

    def command_line(self) -> list[str]:
        """The program's command line giving these options (every field that differs
        from its default; positional fields in order)."""
        argv = [self.prog]
        for f in fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if f.metadata["cli"].get("positional"):
                argv += [str(v) for v in value] if isinstance(value, list) else [str(value)]
                continue
            default = [] if f.default_factory is list else f.default  # type: ignore[comparison-overlap]
            if value == default or (value is None and f.default is not MISSING):
                continue
            argv += self.flag_words(f, value)
        return argv

    def flag_words(self, f: Field, value: Any) -> list[str]:
        """The command-line words of field ``f`` with ``value`` (a subclass writes some
        fields its own way)."""
        if isinstance(value, bool):
            return [flag_of(f)]
        if isinstance(value, list):
            return [flag_of(f), *map(str, value)] if value else []
        return [flag_of(f), str(value)]
