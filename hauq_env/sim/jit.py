"""Compilation options, the content-keyed kernel cache and helpers shared by every numba
kernel of the package.

``error_model="numpy"`` lets a division by zero give inf/NaN (caught by the
task's non-finite check) instead of a Python-style check on every division.
No fast-math: results stay IEEE-exact, so NaN detection works and runs are
bit-for-bit repeatable.

**Cache.** numba checks a cached kernel only against the file that defines it,
but our kernels inline helpers and constants from other modules (and the
physical model compiles the paper model's integrator against its own
derivative). So the package's kernels are cached under a directory named for a
hash of the *content* of every module that can reach compiled code: each module
that imports numba and, transitively, every package module those import
(:func:`kernel_sources`). Editing any of them selects a new, empty cache
directory, and the kernels recompile; caches of other source versions are
removed. The directory is ``hauq_env/__pycache__/numba-<hash>`` when the package
is writable, else ``$NUMBA_CACHE_DIR/hauq`` or the user cache directory.
"""

from __future__ import annotations

import ast
import hashlib
import os
import shutil
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numba.core import caching, config
from numba.core import types as nb_types
from numba.extending import intrinsic, overload
from numba.np.arrayobj import populate_array

__all__ = ["JIT_OPTIONS", "INLINE_OPTIONS", "rebind", "kernel_sources", "SOURCE_HASH",
           "cache_dir", "borrowed"]

JIT_OPTIONS = {"cache": True, "error_model": "numpy"}
#: For the small per-env helpers called inside the hot loops: inlining them at
#: numba-IR level makes the RK4 loop about 3x faster than leaving it to LLVM
#: (docs/performance.md).
INLINE_OPTIONS = {**JIT_OPTIONS, "inline": "always"}

_PACKAGE_DIR = Path(__file__).resolve().parents[1]
_PACKAGE = _PACKAGE_DIR.name


def _module_file(name: str) -> Path | None:
    """The source file of package module ``name`` (dotted, absolute), if it is ours."""
    parts = name.split(".")
    if parts[0] != _PACKAGE:
        return None
    base = _PACKAGE_DIR.joinpath(*parts[1:])
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _imports(path: Path) -> tuple[set[str], bool]:
    """Package modules imported by ``path``, and whether it imports numba."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    here = ".".join([_PACKAGE, *path.relative_to(_PACKAGE_DIR).with_suffix("").parts])
    if here.endswith(".__init__"):
        here = here[: -len(".__init__")]
    found: set[str] = set()
    uses_numba = False
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level:
                anchor = here.split(".")[: len(here.split(".")) - node.level + (
                    1 if path.name == "__init__.py" else 0)]
                module = ".".join([*anchor, module] if module else anchor)
            # ``from pkg import sub`` depends on ``sub`` (a module) or on ``pkg`` (a name).
            names = [f"{module}.{a.name}" if _module_file(f"{module}.{a.name}") else module
                     for a in node.names]
        else:
            continue
        for name in names:
            uses_numba |= name == "numba" or name.startswith("numba.")
            found.add(name)
    return found, uses_numba


def kernel_sources() -> list[Path]:
    """Every package module compiled code can depend on, sorted: the modules that import
    numba and, transitively, the package modules they import."""
    graph: dict[Path, set[Path]] = {}
    roots: list[Path] = []
    for path in sorted(_PACKAGE_DIR.rglob("*.py")):
        names, uses_numba = _imports(path)
        graph[path] = {f for f in map(_module_file, names) if f is not None and f != path}
        if uses_numba:
            roots.append(path)
    seen: set[Path] = set()
    stack = list(roots)
    while stack:
        path = stack.pop()
        if path not in seen:
            seen.add(path)
            stack.extend(graph.get(path, ()))
    return sorted(seen)


def _source_hash() -> str:
    h = hashlib.sha256()
    for path in kernel_sources():
        h.update(str(path.relative_to(_PACKAGE_DIR)).encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()[:20]


#: Hash of the content of every module compiled code depends on (:func:`kernel_sources`).
SOURCE_HASH = _source_hash()


def _writable(path: Path) -> bool:
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / f".probe-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
        return True
    except OSError:
        return False


def cache_dir() -> Path:
    """The kernel cache directory of this source version (created; older versions'
    siblings are removed)."""
    if config.CACHE_DIR:
        root = Path(config.CACHE_DIR) / _PACKAGE
    elif _writable(_PACKAGE_DIR / "__pycache__"):
        root = _PACKAGE_DIR / "__pycache__"
    else:
        from numba.misc.appdirs import AppDirs

        root = Path(AppDirs(appname=_PACKAGE, appauthor=False).user_cache_dir)
    path = root / f"numba-{SOURCE_HASH}"
    if not path.is_dir():
        path.mkdir(parents=True, exist_ok=True)
        for old in root.glob("numba-*"):
            if old != path and old.is_dir():
                shutil.rmtree(old, ignore_errors=True)
    return path


_CACHE_DIR: Path | None = None


class _PackageCacheLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
    """numba cache locator for this package's kernels: one directory per
    :data:`SOURCE_HASH`, and that hash as every kernel's source stamp."""

    def __init__(self, py_func: Callable, py_file: str) -> None:
        global _CACHE_DIR
        if _CACHE_DIR is None:
            _CACHE_DIR = cache_dir()
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(_CACHE_DIR)

    def get_cache_path(self) -> str:
        return self._cache_path

    def get_source_stamp(self) -> str:
        return SOURCE_HASH

    @classmethod
    def from_function(cls, py_func: Callable, py_file: str) -> _PackageCacheLocator | None:
        try:
            Path(py_file).resolve().relative_to(_PACKAGE_DIR)
        except ValueError:
            return None  # not one of ours: numba's own locators decide
        return super().from_function(py_func, py_file)


def _install_locator() -> None:
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    if _PackageCacheLocator not in impl._locator_classes:
        impl._locator_classes.insert(0, _PackageCacheLocator)


_install_locator()


def rebind(func: Callable, name: str, filename: str | None = None,
           **globals_: Any) -> Callable:
    """A copy of the plain function ``func`` named ``name``, with some of its globals
    replaced: one piece of code (e.g. the RK4 loop) compiled against another
    module's kernels. ``filename`` (the caller's ``__file__``) becomes the code's
    file (the cache entry's name; its freshness is :data:`SOURCE_HASH`).
    """
    code = func.__code__.replace(co_name=name, co_qualname=name,
                                 co_filename=filename or func.__code__.co_filename)
    g = {**func.__globals__, **globals_}
    f = types.FunctionType(code, g, name, func.__defaults__, func.__closure__)
    f.__qualname__ = name
    f.__doc__ = func.__doc__
    f.__module__ = func.__module__
    return f


def borrowed(arr: np.ndarray) -> np.ndarray:
    """Inside compiled code: a view of the array ``arr`` that is not reference counted.

    Every view numba makes of an array (a row ``x[i]``, a slice ``sc[a:b]``) adds and
    later removes a reference to the array's memory, each an atomic operation on one
    counter that every thread of a parallel loop shares; in the physical derivative
    (dozens of views per evaluation) these took half the time. Views of a borrowed
    array carry no counter. It must not outlive ``arr``: borrow the rows of a kernel's
    arrays inside the kernel, while the caller holds the arrays. Borrow inside the body
    of a ``prange`` loop, not the arrays it reads: numba's parallel lowering needs their
    memory information (a borrowed batch array read by a ``prange`` body crashed).
    """
    return arr  # plain Python (NUMBA_DISABLE_JIT=1): the array itself


@intrinsic
def _borrowed_view(typingctx: Any, arr: nb_types.Array) -> tuple:
    """The compiled :func:`borrowed`: the same array struct with no memory info."""
    if not isinstance(arr, nb_types.Array):
        return None

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        src = context.make_array(arr)(context, builder, value=args[0])
        dst = context.make_array(arr)(context, builder)
        populate_array(dst, data=src.data, shape=src.shape, strides=src.strides,
                       itemsize=src.itemsize, meminfo=None)
        return dst._getvalue()

    return arr(arr), codegen


@overload(borrowed, inline="always")
def _borrowed_compiled(arr):  # unannotated: numba compares its signature with the lambda
    if isinstance(arr, nb_types.Array):
        return lambda arr: _borrowed_view(arr)
    return None
