"""Compilation options and helpers shared by every numba kernel of the package.

``error_model="numpy"`` lets a division by zero give inf/NaN (caught by the
task's non-finite check) instead of a Python-style check on every division.
No fast-math: results stay IEEE-exact, so NaN detection works and runs are
bit-for-bit repeatable.
"""

import types
from collections.abc import Callable
from typing import Any

JIT_OPTIONS = {"cache": True, "error_model": "numpy"}
#: For the small per-env helpers called inside the hot loops: inlining them at
#: numba-IR level made the RK4 loop about 3x faster than leaving it to LLVM
#: (measured: 9.2 -> 2.8 us per env-step at 10 sub-steps).
INLINE_OPTIONS = {**JIT_OPTIONS, "inline": "always"}


def rebind(func: Callable, name: str, filename: str | None = None,
           **globals_: Any) -> Callable:
    """A copy of the plain function ``func`` named ``name``, with some of its globals
    replaced: one piece of code (e.g. the RK4 loop) compiled against another
    module's kernels. ``filename`` (the caller's ``__file__``) becomes the code's
    file, so numba's cache is keyed to, and invalidated by, that module.
    """
    code = func.__code__.replace(co_name=name, co_qualname=name,
                                 co_filename=filename or func.__code__.co_filename)
    g = {**func.__globals__, **globals_}
    f = types.FunctionType(code, g, name, func.__defaults__, func.__closure__)
    f.__qualname__ = name
    f.__doc__ = func.__doc__
    f.__module__ = func.__module__
    return f
