"""The termination reasons, in one table: code (the index) -> name.

Kernels return int64 codes (0: not terminated) and ``info["termination"]`` reports the
code, an ``int`` (an int64 array in the vector env): a type every vector client can
batch (TorchRL, Gymnasium's vector envs, SB3). The name of code ``c`` is
``TERMINATION_REASONS[c]``. The task raises the first five reasons; a physics model
may raise its own (the physical mode's ``rotor_immersed``).
"""

from __future__ import annotations

__all__ = ["TERMINATION_REASONS", "NONE", "NON_FINITE", "TILT", "OUT_OF_BOUNDS", "TOO_DEEP",
           "OVERSPEED", "ROTOR_IMMERSED", "code_of"]

#: Code -> reason (``"none"``: not terminated).
TERMINATION_REASONS: tuple[str, ...] = (
    "none", "non_finite", "tilt", "out_of_bounds", "too_deep", "overspeed", "rotor_immersed")


def code_of(reason: str) -> int:
    """The code of a reason name.

    Raises:
        ValueError: for an unknown reason, listing the valid ones.
    """
    if reason not in TERMINATION_REASONS:
        raise ValueError(f"unknown termination reason {reason!r}; valid: "
                         f"{', '.join(repr(r) for r in TERMINATION_REASONS)}")
    return TERMINATION_REASONS.index(reason)


NONE = code_of("none")
NON_FINITE = code_of("non_finite")
TILT = code_of("tilt")
OUT_OF_BOUNDS = code_of("out_of_bounds")
TOO_DEEP = code_of("too_deep")
OVERSPEED = code_of("overspeed")
ROTOR_IMMERSED = code_of("rotor_immersed")
