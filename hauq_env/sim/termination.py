"""The termination reasons, in one table: code (the index) -> name.

Kernels return int64 codes (0: not terminated); ``info["termination"]`` reports the
name. The task raises the first five; a physics model may raise its own (the physical
mode's ``rotor_immersed``).
"""

from __future__ import annotations

__all__ = ["TERMINATION_REASONS", "NONE", "NON_FINITE", "TILT", "OUT_OF_BOUNDS", "TOO_DEEP",
           "OVERSPEED", "ROTOR_IMMERSED", "code_of"]

#: Code -> reason (``None``: not terminated).
TERMINATION_REASONS: tuple[str | None, ...] = (
    None, "non_finite", "tilt", "out_of_bounds", "too_deep", "overspeed", "rotor_immersed")


def code_of(reason: str | None) -> int:
    """The code of a reason name.

    Raises:
        ValueError: for an unknown reason, listing the valid ones.
    """
    if reason not in TERMINATION_REASONS:
        raise ValueError(f"unknown termination reason {reason!r}; valid: "
                         f"{', '.join(str(r) for r in TERMINATION_REASONS)}")
    return TERMINATION_REASONS.index(reason)


NONE = code_of(None)
NON_FINITE = code_of("non_finite")
TILT = code_of("tilt")
OUT_OF_BOUNDS = code_of("out_of_bounds")
TOO_DEEP = code_of("too_deep")
OVERSPEED = code_of("overspeed")
ROTOR_IMMERSED = code_of("rotor_immersed")
