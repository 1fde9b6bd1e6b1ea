"""Named layouts: one declaration of ``(name, size)`` pairs gives the offsets and slices
that Python code and compiled kernels both use.

A kernel reads a column through a module-level integer taken from a layout (numba
freezes such globals as constants); Python code reads and writes the same columns by
name. Nothing couples the two by position, so reordering a declaration moves both
sides together.
"""

from __future__ import annotations

from collections.abc import Iterator

__all__ = ["Layout"]


class Layout:
    """An ordered set of named column blocks.

    Args:
        *fields: ``(name, size)`` pairs in column order.
        start: offset of the first block (to extend another layout).

    Example::

        STATE = Layout(("position", 3), ("velocity", 3))
        STATE["velocity"]        # slice(3, 6)
        STATE.offset("velocity") # 3
        STATE.size               # 6
    """

    def __init__(self, *fields: tuple[str, int], start: int = 0) -> None:
        self._slices: dict[str, slice] = {}
        offset = start
        for name, size in fields:
            if name in self._slices:
                raise ValueError(f"layout field {name!r} is declared twice")
            if int(size) != size or size < 1:
                raise ValueError(f"layout field {name!r} has size {size!r}; expected an "
                                 "integer >= 1")
            self._slices[name] = slice(offset, offset + int(size))
            offset += int(size)
        self.start = start
        self.stop = offset

    @property
    def size(self) -> int:
        """Columns up to the end of the last block (including ``start``)."""
        return self.stop

    @property
    def slices(self) -> dict[str, slice]:
        """name -> slice, in column order (a copy)."""
        return dict(self._slices)

    def __getitem__(self, name: str) -> slice:
        return self._slices[name]

    def __contains__(self, name: object) -> bool:
        return name in self._slices

    def __iter__(self) -> Iterator[str]:
        return iter(self._slices)

    def offset(self, name: str) -> int:
        """First column of block ``name``."""
        return self._slices[name].start

    def extend(self, *fields: tuple[str, int]) -> Layout:
        """This layout followed by more blocks."""
        return Layout(*((k, s.stop - s.start) for k, s in self._slices.items()), *fields,
                      start=self.start)

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={s.start}:{s.stop}" for k, s in self._slices.items())
        return f"Layout({inner})"
