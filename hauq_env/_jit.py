"""Compilation options shared by every numba kernel of the package.

``error_model="numpy"`` lets a division by zero give inf/NaN (caught by the
task's non-finite check) instead of a Python-style check on every division.
No fast-math: results stay IEEE-exact, so NaN detection works and runs are
bit-for-bit repeatable.
"""

JIT_OPTIONS = {"cache": True, "error_model": "numpy"}
#: For the small per-env helpers called inside the hot loops: inlining them at
#: numba-IR level made the RK4 loop about 3x faster than leaving it to LLVM
#: (measured: 9.2 -> 2.8 us per env-step at 10 sub-steps).
INLINE_OPTIONS = {**JIT_OPTIONS, "inline": "always"}
