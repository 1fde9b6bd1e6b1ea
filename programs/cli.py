"""The programs' common start and end: a signal during their imports is one line, bad input
is one line with exit status 2, a signal later is 128 + its number.

    if __name__ == "__main__":  # before the imports, which take seconds
        from programs.cli import quiet_start

        quiet_start("sweep.py")

and, first thing in ``main()``, :func:`started`. Imports only the standard library.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from typing import Any, NoReturn

__all__ = ["quiet_start", "started", "fail", "exit_code"]

#: The handler :func:`quiet_start` installed (``None``: none, e.g. a program's ``main()``
#: called in another process's code).
_QUIET: Any = None


def quiet_start(prog: str) -> None:
    """Until :func:`started`: SIGINT or SIGTERM ends the process at once with one line,
    ``<prog>: SIGINT before it started; nothing was written``, and status 128 + the
    signal."""
    global _QUIET

    def quit_early(signum: int, frame: object) -> None:
        sys.stderr.write(f"{prog}: {signal.Signals(signum).name} before it started; nothing "
                         "was written\n")
        os._exit(exit_code(signum))

    _QUIET = quit_early
    signal.signal(signal.SIGINT, quit_early)
    signal.signal(signal.SIGTERM, quit_early)


def started() -> None:
    """Python's own signal handling from here on (the program's ``main()`` handles the
    signals); a no-op unless :func:`quiet_start` put its handler in place."""
    if _QUIET is not None and signal.getsignal(signal.SIGINT) is _QUIET:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


def fail(parser: argparse.ArgumentParser, exc: BaseException | str) -> NoReturn:
    """Exit 2 with one line: an ``OptionError`` as the command line names its fields
    (``render()``), anything else as its first line."""
    render = getattr(exc, "render", None)
    text = render() if callable(render) else str(exc)
    parser.error(text.splitlines()[0] if text else repr(exc))


def exit_code(signum: int) -> int:
    """The status of a program a signal stopped: 128 + the signal's number."""
    return 128 + int(signum)
