"""Telling a Ctrl-C apart from an error, for the programs' one-line interrupt messages."""

from __future__ import annotations

__all__ = ["is_interrupt"]


def is_interrupt(exc: BaseException | None) -> bool:
    """Whether ``exc`` is Ctrl-C: a KeyboardInterrupt, or the SystemErrors numba raises
    when it arrives inside compiled code (the interrupt at the end of their chain)."""
    seen = 0
    while exc is not None and seen < 100:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc, seen = exc.__cause__ or exc.__context__, seen + 1
    return False
