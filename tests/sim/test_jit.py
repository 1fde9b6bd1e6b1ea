"""hauq_env.sim.jit.borrowed: a view of the same memory, usable like the array itself."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from hauq_env.sim.jit import borrowed


@njit
def _fill_rows(a: np.ndarray) -> None:
    for i in range(a.shape[0]):
        row = borrowed(a[i])
        for j in range(row.shape[0]):
            row[j] = 10.0 * i + j
        part = row[1:3]  # a view of a borrowed view
        part[0] += 0.5


@njit(parallel=True)
def _scale_rows(a: np.ndarray, out: np.ndarray) -> None:
    for i in prange(a.shape[0]):
        src, dst = borrowed(a[i]), borrowed(out[i])
        for j in range(src.shape[0]):
            dst[j] = 2.0 * src[j]


@njit
def _borrowed_sum(a: np.ndarray) -> float:
    b = borrowed(a)
    return b[1:].sum() + b.shape[0]


def test_writes_through_a_borrowed_view_land_in_the_array():
    a = np.zeros((3, 4))
    _fill_rows(a)
    expected = 10.0 * np.arange(3)[:, None] + np.arange(4)
    expected[:, 1] += 0.5
    assert np.array_equal(a, expected)
    out = np.empty_like(a)
    _scale_rows(a, out)  # rows borrowed inside a prange body, on the thread pool
    assert np.array_equal(out, 2.0 * expected)
    assert _borrowed_sum(np.arange(5.0)) == 10.0 + 5


def test_plain_python_gets_the_array_itself():
    a = np.ones(3)
    assert borrowed(a) is a  # NUMBA_DISABLE_JIT=1 runs the kernels this way
