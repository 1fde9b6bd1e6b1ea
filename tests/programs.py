"""The project's CLIs (``train.py``, ``evaluate.py``, ``sweep.py``) run in the test's own
process: the script's ``main`` on the arguments, its output captured, the result
in the fields of :class:`subprocess.CompletedProcess`.

A new interpreter costs about 5 s before a CLI's first step (torch, stable-baselines3 and
numba's cached kernels load; torch's first optimiser imports its compiler), against about
0.4 s for a whole tiny training run in a process that has them loaded. Tests of what only a
real process shows (signals, kills, the exit code and one line of a failure before the
imports, a sweep on Ray) start one; the others call :func:`run_cli`.
"""

from __future__ import annotations

import contextlib
import importlib
import io
from dataclasses import dataclass

__all__ = ["Completed", "run_cli"]

_SCRIPTS = {"train.py": "train", "evaluate.py": "evaluate", "sweep.py": "sweep", "tune.py": "tune"}


@dataclass(frozen=True)
class Completed:
    """What a finished CLI call left: its exit code and everything it printed."""

    returncode: int
    stdout: str
    stderr: str


def run_cli(script: str, *args: str) -> Completed:
    """``python SCRIPT ARGS`` as ``SCRIPT``'s ``main(ARGS)`` in this process.

    Args:
        script: ``"train.py"``, ``"evaluate.py"``, ``"sweep.py"`` or ``"tune.py"``.
        args: its command-line arguments.

    Returns:
        The exit code (``main``'s return value, or the code of the ``SystemExit`` it raised,
        as argparse does on bad input) and the captured standard output and error.
    """
    main = importlib.import_module(_SCRIPTS[script]).main
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (exc.code is not None)
    return Completed(int(code or 0), out.getvalue(), err.getvalue())
