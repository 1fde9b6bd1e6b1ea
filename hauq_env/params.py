"""Frozen, validated parameter sets (SI units) for the HAUQ take-off simulation.

Every dataclass here checks its fields in ``__post_init__`` and raises a
``ValueError`` that names the field, the value and the allowed range. The
scenario distributions (what is drawn per episode) live in
:mod:`hauq_env.scenarios`; this module holds what is fixed for an env's life.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "params_from",
    "VehicleParams",
    "SimParams",
    "TerminationParams",
    "RewardParams",
    "check_range",
    "check_finite",
    "MAX_EPISODE_STEPS",
]

#: The registered time limit: 5 s at the default 100 Hz control rate.
MAX_EPISODE_STEPS = 500


#: Most RK4 sub-steps per control step (a smaller physics_dt only costs time: at the 2 ms
#: default the closed-loop trajectory is within 3e-8 m of a 1 ms integration).
MAX_SUBSTEPS = 1000


def params_from(cls: type, value: Any, name: str) -> Any:
    """``value`` as an instance of the parameter dataclass ``cls``: an instance as it is, a
    dict of its fields converted, ``None`` the defaults.

    Raises:
        TypeError: another type, or a dict with keys that are not fields of ``cls`` (the
            message names them and lists the valid ones).
    """
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if isinstance(value, dict):
        valid = [f.name for f in dataclasses.fields(cls)]
        unknown = [k for k in value if k not in valid]
        if unknown:
            raise TypeError(f"{name}: unknown {cls.__name__} field(s) "
                            f"{', '.join(map(repr, unknown))}; valid: {', '.join(valid)}")
        return cls(**value)
    raise TypeError(f"{name}={value!r} must be a {cls.__name__}, a dict of its fields or None")


def check_range(
    name: str,
    value: float,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_inclusive: bool = True,
    high_inclusive: bool = True,
) -> None:
    """Raise ``ValueError`` unless ``low <= value <= high`` (bounds as flagged).

    Args:
        name: Parameter name used in the message.
        value: The value to check (NaN and inf always fail).
        low: Lower bound.
        high: Upper bound.
        low_inclusive: Whether ``value == low`` is allowed.
        high_inclusive: Whether ``value == high`` is allowed.

    Raises:
        ValueError: naming the parameter, the value and the allowed range.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} is not a number") from None
    if not math.isfinite(v):
        raise ValueError(f"{name}={value!r} must be finite")
    ok_low = v >= low if low_inclusive else v > low
    ok_high = v <= high if high_inclusive else v < high
    if not (ok_low and ok_high):  # NaN fails both
        lb = "[" if low_inclusive and math.isfinite(low) else "("
        hb = "]" if high_inclusive and math.isfinite(high) else ")"
        raise ValueError(
            f"{name}={value!r} is outside the allowed range {lb}{low:g}, {high:g}{hb}"
        )


def check_finite(name: str, values: tuple[float, ...] | np.ndarray, size: int) -> None:
    """Raise ``ValueError`` unless ``values`` holds ``size`` finite numbers."""
    arr = np.asarray(values, dtype=float)
    if arr.shape != (size,):
        raise ValueError(f"{name}={values!r} must have {size} entries, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}={values!r} must be finite (allowed range (-inf, inf))")


_PAPER_INERTIA = ((0.325, 0.0, 0.0), (0.0, 0.285, 0.0), (0.0, 0.0, 0.181))


@dataclass(frozen=True)
class VehicleParams:
    """The vehicle's nominal parameters: what a controller may know.

    Defaults are the paper's Section 3, eq. (67)-(68), with a rotor limit that
    gives a thrust-to-weight ratio of 2 with the maximum water mass aboard.

    Attributes:
        dry_mass: M, mass without water [kg].
        max_water_mass: M_Delta^max, the most water the hull can hold [kg].
        arm_length: l, rotor distance from the body axes (X layout, rotors at
            (+-l, +-l)) [m].
        yaw_coefficient: C, yaw torque per newton of rotor force [m].
        inertia: J, dry inertia about the centre of mass, body frame [kg m^2]
            (3 x 3, symmetric positive definite).
        max_rotor_force: F_max, upper limit of each rotor force [N]; the lower
            limit is 0.
        gravity: g [m/s^2].
    """

    dry_mass: float = 7.0
    max_water_mass: float = 2.0
    arm_length: float = 0.5
    yaw_coefficient: float = 1.0
    inertia: tuple[tuple[float, float, float], ...] = _PAPER_INERTIA
    max_rotor_force: float = 2.0 * (7.0 + 2.0) * 9.8 / 4.0
    gravity: float = 9.8

    def __post_init__(self) -> None:
        check_range("dry_mass", self.dry_mass, 0.0, low_inclusive=False)
        check_range("max_water_mass", self.max_water_mass, 0.0)
        check_range("arm_length", self.arm_length, 0.0, low_inclusive=False)
        check_range("yaw_coefficient", self.yaw_coefficient, 0.0, low_inclusive=False)
        check_range("gravity", self.gravity, 0.0, low_inclusive=False)
        j = np.asarray(self.inertia, dtype=float)
        if j.shape != (3, 3) or not np.all(np.isfinite(j)):
            raise ValueError(f"inertia={self.inertia!r} must be a finite 3 x 3 matrix")
        if not np.allclose(j, j.T, rtol=0.0, atol=1e-12):
            raise ValueError(f"inertia={self.inertia!r} must be symmetric")
        eig_min = float(np.linalg.eigvalsh(j).min())
        if eig_min <= 0.0:
            raise ValueError(
                f"inertia={self.inertia!r} must be positive definite "
                f"(smallest eigenvalue {eig_min:g}, allowed range (0, inf))"
            )
        hover = self.hover_force_full
        check_range("max_rotor_force", self.max_rotor_force, hover, low_inclusive=False)

    @property
    def hover_force_full(self) -> float:
        """Per-rotor force that holds the vehicle with the maximum water aboard [N]."""
        return (self.dry_mass + self.max_water_mass) * self.gravity / 4.0

    @property
    def inertia_matrix(self) -> np.ndarray:
        """J as a ``(3, 3)`` float array [kg m^2]."""
        return np.asarray(self.inertia, dtype=float)


@dataclass(frozen=True)
class SimParams:
    """Time stepping.

    Attributes:
        control_dt: Control period: one env step, with the rotor forces held
            (zero-order hold) [s]. Default 0.01 (100 Hz).
        physics_dt: RK4 sub-step [s]; must divide ``control_dt``. Default
            0.002 (500 Hz): closed-loop take-offs (DOB and the shipped PPO, 10
            randomized episodes each) stay within 3e-8 m of a 1 ms integration
            (``benchmarks/substep_error.py``), and the physical mode's
            specification measures 7e-7 m against DOP853 at 2 ms.
    """

    control_dt: float = 0.01
    physics_dt: float = 0.002

    def __post_init__(self) -> None:
        check_range("control_dt", self.control_dt, 0.0, 1.0, low_inclusive=False)
        check_range("physics_dt", self.physics_dt, 0.0, self.control_dt, low_inclusive=False)
        ratio = self.control_dt / self.physics_dt
        if ratio > MAX_SUBSTEPS * (1 + 1e-9):
            raise ValueError(
                f"physics_dt={self.physics_dt!r} gives {ratio:.0f} RK4 sub-steps per control "
                f"step; at most {MAX_SUBSTEPS} (physics_dt >= control_dt / {MAX_SUBSTEPS})")
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValueError(
                f"physics_dt={self.physics_dt!r} must divide control_dt={self.control_dt!r} "
                f"into a whole number of sub-steps (ratio {ratio:g})"
            )

    @property
    def n_substeps(self) -> int:
        """Number of RK4 sub-steps per control step."""
        return round(self.control_dt / self.physics_dt)


@dataclass(frozen=True)
class TerminationParams:
    """Crash conditions: any of them ends an episode as ``terminated``.

    Attributes:
        max_tilt: Largest angle between body z and world z [rad].
        xy_bound: Largest |x| or |y| of the centre of mass [m].
        z_max: Highest allowed z [m].
        z_min: Lowest allowed z ("sunk too deep") [m].
        max_speed: Largest |velocity| [m/s] ("overspeed").
        max_body_rate: Largest |body rate| [rad/s] ("overspeed").
    """

    max_tilt: float = 1.0
    xy_bound: float = 3.0
    z_max: float = 4.0
    z_min: float = -2.0
    max_speed: float = 20.0
    max_body_rate: float = 30.0

    def __post_init__(self) -> None:
        check_range("max_tilt", self.max_tilt, 0.0, math.pi, low_inclusive=False)
        check_range("xy_bound", self.xy_bound, 0.0, low_inclusive=False)
        check_range("z_max", self.z_max, -math.inf, math.inf, high_inclusive=False)
        check_range("z_min", self.z_min, -math.inf, self.z_max, high_inclusive=False)
        check_range("max_speed", self.max_speed, 0.0, low_inclusive=False)
        check_range("max_body_rate", self.max_body_rate, 0.0, low_inclusive=False)

    def contains(self, point: np.ndarray) -> bool:
        """Whether a position [m] lies strictly inside the allowed box."""
        x, y, z = (float(v) for v in point)
        return abs(x) < self.xy_bound and abs(y) < self.xy_bound and self.z_min < z < self.z_max


@dataclass(frozen=True)
class RewardParams:
    """Weights of the dense per-step reward (see the env docstring's Rewards).

    Attributes:
        position: Weight of ``exp(-position_scale * d)`` (d: distance to target).
        position_scale: [1/m].
        precision: Weight of ``exp(-precision_scale * d)``.
        precision_scale: [1/m].
        alive: Bonus per step not crashed.
        tilt: Weight of ``min(tilt / max_tilt, 1)`` (subtracted).
        rate: Weight of ``min(|omega|^2 / rate_scale^2, 1)`` (subtracted).
        rate_scale: [rad/s].
        action_change: Weight of ``|a - a_prev|^2 / 16`` (subtracted; at most 1).
        crash: Paid once on the step that terminates (subtracted).
    """

    position: float = 1.0
    position_scale: float = 2.5
    precision: float = 0.5
    precision_scale: float = 20.0
    alive: float = 0.2
    tilt: float = 0.1
    rate: float = 0.1
    rate_scale: float = 5.0
    action_change: float = 0.1
    crash: float = 10.0

    def __post_init__(self) -> None:
        for name in ("position", "precision", "alive", "tilt", "rate", "action_change", "crash"):
            check_range(name, getattr(self, name), 0.0, 1e6)
        for name in ("position_scale", "precision_scale", "rate_scale"):
            check_range(name, getattr(self, name), 0.0, 1e6, low_inclusive=False)

    @property
    def bounds(self) -> tuple[float, float]:
        """(lowest, highest) reward one step can give."""
        high = self.position + self.precision + self.alive
        low = -(self.tilt + self.rate + self.action_change + self.crash)
        return low, high

