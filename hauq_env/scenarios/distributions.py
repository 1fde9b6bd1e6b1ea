"""Distribution machinery shared by every scenario config: what a field may be (a fixed
value or a distribution), validation, overrides, per-env draws and replay records.

A scenario config is a frozen dataclass deriving from :class:`DistributionConfig`;
its fields are fixed values or distributions (:class:`Uniform`, :class:`LogUniform`,
:class:`UniformVector`, :class:`UnitVector`). Drawing an episode draws the fields in
declaration order from the env's own generator. A :class:`PerEnv` value gives each env of
a batch its own fixed value (a replay of recorded draws, e.g. the evaluation's quiet run
on the native vector env); like a fixed value it draws nothing.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, Union

import numpy as np

from hauq_env.params import VehicleParams, check_finite, check_range, params_from
from hauq_env.sim.model import PhysicsModel

__all__ = [
    "Uniform",
    "LogUniform",
    "UniformVector",
    "UnitVector",
    "PerEnv",
    "Scalar",
    "Vector",
    "DistributionConfig",
    "EpisodeDraw",
    "param_writer",
    "write_vehicle",
    "vector_suffixes",
    "overrides_from_data",
]


@dataclass(frozen=True)
class Uniform:
    """Uniform on ``[low, high]``."""

    low: float
    high: float

    def __post_init__(self) -> None:
        check_range("Uniform.low", self.low)
        check_range("Uniform.high", self.high, self.low)

    def support(self) -> tuple[float, float]:
        return float(self.low), float(self.high)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.uniform(self.low, self.high, size=n)


@dataclass(frozen=True)
class LogUniform:
    """Log-uniform on ``[low, high]``, ``0 < low <= high``.

    ``kind`` tells it from :class:`Uniform` in ``dataclasses.asdict`` form (an env spec's
    JSON); it is not an argument.
    """

    low: float
    high: float
    kind: str = field(default="log-uniform", init=False, repr=False)

    def __post_init__(self) -> None:
        check_range("LogUniform.low", self.low, 0.0, low_inclusive=False)
        check_range("LogUniform.high", self.high, self.low)

    def support(self) -> tuple[float, float]:
        return float(self.low), float(self.high)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return np.exp(rng.uniform(math.log(self.low), math.log(self.high), size=n))


@dataclass(frozen=True)
class UniformVector:
    """Independent uniforms per component on ``[low_i, high_i]``."""

    low: tuple[float, float, float]
    high: tuple[float, float, float]

    def __post_init__(self) -> None:
        check_finite("UniformVector.low", self.low, 3)
        check_finite("UniformVector.high", self.high, 3)
        for k in range(3):
            check_range(f"UniformVector.high[{k}]", self.high[k], self.low[k])

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return rng.uniform(self.low, self.high, size=(n, 3))


@dataclass(frozen=True)
class UnitVector:
    """Random unit vectors: azimuth uniform, elevation uniform in ``[-e, e]``.

    ``max_elevation = pi/2`` spans all directions (not area-uniform); 0 gives
    horizontal directions.
    """

    max_elevation: float = math.pi / 2

    def __post_init__(self) -> None:
        check_range("UnitVector.max_elevation", self.max_elevation, 0.0, math.pi / 2)

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        az = rng.uniform(0.0, 2.0 * math.pi, size=n)
        el = rng.uniform(-self.max_elevation, self.max_elevation, size=n)
        return np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=-1)


Scalar = Union[float, Uniform, LogUniform]
Vector = Union[tuple[float, float, float], UniformVector, UnitVector]


@dataclass(frozen=True)
class PerEnv:
    """One fixed value per env of a batch: env ``i`` takes ``values[i]`` (numbers for a
    scalar field, 3-tuples for a vector field). Draws nothing from the generators."""

    values: tuple

    def __post_init__(self) -> None:
        if not isinstance(self.values, tuple) or not self.values:
            raise ValueError(f"PerEnv values must be a non-empty tuple, got {self.values!r}")

    def __len__(self) -> int:
        return len(self.values)

    def support(self) -> tuple[float, float]:
        flat = np.asarray(self.values, dtype=float).ravel()
        return float(flat.min()), float(flat.max())


class DistributionConfig:
    """Base of every scenario config: field validation, overrides, per-env drawing and
    replay records, and the interface the simulation reads (:attr:`model`,
    :meth:`default_vehicle`, :meth:`check_vehicle`, :meth:`sample`).

    Subclasses are frozen dataclasses and set the class attributes:
    ``SCALAR_RANGES`` (field -> (low, high, low_inclusive, high_inclusive)),
    ``VECTOR_FIELDS``, ``DIRECTION_FIELDS`` (vector fields that may be a
    :class:`UnitVector`) and ``DISTURBANCES_OFF`` (overrides that switch the
    disturbances off and keep water and drainage: the quiet run of the
    disturbance-rejection ratio).
    """

    SCALAR_RANGES: ClassVar[dict[str, tuple[float, float, bool, bool]]] = {}
    VECTOR_FIELDS: ClassVar[tuple[str, ...]] = ()
    DIRECTION_FIELDS: ClassVar[tuple[str, ...]] = ()
    DISTURBANCES_OFF: ClassVar[dict[str, Any]] = {}
    #: Fields that hold a fixed parameter object (not drawn, not in the record), with the
    #: class they must be an instance of (a dict of its fields is converted).
    FIXED_FIELDS: ClassVar[dict[str, type]] = {}

    @property
    def model(self) -> PhysicsModel:
        """The physics model this scenario runs on."""
        raise NotImplementedError

    def default_vehicle(self) -> VehicleParams:
        """The nominal vehicle when the env is given none."""
        raise NotImplementedError

    def check_vehicle(self, vehicle: VehicleParams) -> None:
        """Raise ``ValueError`` if the scenario cannot run with ``vehicle``."""
        raise NotImplementedError

    def sample(self, vehicle: VehicleParams, rngs: Sequence[np.random.Generator]
               ) -> EpisodeDraw:
        """One episode per generator: env ``i`` draws from ``rngs[i]`` only."""
        raise NotImplementedError

    def _check_fields(self) -> None:
        for name, cls in self.FIXED_FIELDS.items():
            if not isinstance(getattr(self, name), cls):
                raise ValueError(f"{name}={getattr(self, name)!r} must be a {cls.__name__}")
        for name, (lo, hi, li, hi_incl) in self.SCALAR_RANGES.items():
            value = getattr(self, name)
            if isinstance(value, (Uniform, LogUniform, PerEnv)):
                for bound in value.support():
                    check_range(name, bound, lo, hi, low_inclusive=li, high_inclusive=hi_incl)
            elif isinstance(value, (int, float)) and not isinstance(value, bool):
                check_range(name, value, lo, hi, low_inclusive=li, high_inclusive=hi_incl)
            else:
                raise ValueError(
                    f"{name}={value!r} must be a number, Uniform or LogUniform"
                )
        for name in self.VECTOR_FIELDS:
            value = getattr(self, name)
            if isinstance(value, UniformVector):
                continue
            if isinstance(value, UnitVector):
                if name not in self.DIRECTION_FIELDS:
                    raise ValueError(f"{name}={value!r}: a UnitVector is only for directions")
                continue
            for row in (value.values if isinstance(value, PerEnv) else (value,)):
                check_finite(name, row, 3)

    @classmethod
    def field_names(cls) -> list[str]:
        """Names of the per-episode fields (all but ``name`` and the fixed ones)."""
        return [f.name for f in dataclasses.fields(cls)
                if f.name != "name" and f.name not in cls.FIXED_FIELDS]

    def with_overrides(self, **overrides: Any) -> Any:
        """A copy with fields replaced.

        A number (or a 3-tuple for vector fields) fixes a field; a 2-tuple
        ``(low, high)`` for a scalar field draws it uniformly (log-uniformly if
        the field was log-uniform); a pair of 3-tuples draws a vector field
        uniformly; a distribution object is used as given.

        Raises:
            TypeError: for an unknown field name, listing the valid ones.
        """
        names = self.field_names()
        changes: dict[str, Any] = {}
        for key, value in overrides.items():
            if key in self.FIXED_FIELDS:
                changes[key] = params_from(self.FIXED_FIELDS[key], value, key)
                continue
            if key not in names:
                valid = ", ".join([*names, *self.FIXED_FIELDS])
                # TypeError in Python's own words for an unknown keyword: clients such
                # as TorchRL's GymEnv recognise "unexpected keyword argument 'name'"
                raise TypeError(f"unexpected keyword argument {key!r} (not a scenario "
                                f"parameter); valid names: {valid}")
            changes[key] = _coerce(key, value, getattr(self, key), key in self.VECTOR_FIELDS)
        return dataclasses.replace(self, **changes)

    def draw_fields(self, rngs: Sequence[np.random.Generator]
                    ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """Every field for every env, in declaration order, env ``i`` from ``rngs[i]``.

        Returns:
            ``(values, record)``: field -> ``(n,)`` or ``(n, 3)`` values, and the flat
            record (vector fields split with :func:`vector_suffixes`).
        """
        rec: dict[str, np.ndarray] = {}
        values: dict[str, np.ndarray] = {}
        names = self.field_names()
        drawn = _draw_distributions({k: getattr(self, k) for k in names}, rngs)
        for name in names:
            vec = name in self.VECTOR_FIELDS
            v = drawn[name] if name in drawn else _draw(getattr(self, name), rngs, vec)
            values[name] = v
            if vec:
                for k, s in enumerate(vector_suffixes(name)):
                    rec[name + s] = v[:, k]
            else:
                rec[name] = v
        return values, rec

    def for_envs(self, idx: Sequence[int] | np.ndarray) -> DistributionConfig:
        """The config for the envs ``idx`` of the batch alone: every :class:`PerEnv` value
        keeps those envs' entries (itself when it has none)."""
        rows = [int(i) for i in idx]
        changes = {name: PerEnv(tuple(value.values[i] for i in rows))
                   for name in self.field_names()
                   if isinstance(value := getattr(self, name), PerEnv)}
        return dataclasses.replace(self, **changes) if changes else self

    @classmethod
    def overrides_from_records(cls, records: Sequence[dict[str, float]]) -> dict[str, Any]:
        """Overrides that give env ``i`` of a batch exactly the draw of ``records[i]``: a
        field equal in every record as that value, else as a :class:`PerEnv`."""
        per = [cls.overrides_from_record(r) for r in records]
        out: dict[str, Any] = {}
        for name in per[0]:
            values = tuple(o[name] for o in per)
            out[name] = values[0] if all(v == values[0] for v in values) else PerEnv(values)
        return out

    @classmethod
    def overrides_from_record(cls, record: dict[str, float]) -> dict[str, Any]:
        """Keyword overrides that fix every field to the values of one episode's record.

        ``make_scenario(name, **cls.overrides_from_record(info["scenario_params"]))``
        replays that episode's draw (what follows the seed, such as noise, still
        follows it).
        """
        out: dict[str, Any] = {}
        for name in cls.field_names():
            if name in cls.VECTOR_FIELDS:
                out[name] = tuple(float(record[name + s]) for s in vector_suffixes(name))
            else:
                out[name] = float(record[name])
        return out


def _is_real(value: Any) -> bool:
    """A real number (int, float or numpy scalar), not a bool, string or complex."""
    return (isinstance(value, (int, float, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)))


def _real(name: str, value: Any) -> float:
    if not _is_real(value):
        raise TypeError(f"{name}={value!r} must be a real number (got {type(value).__name__})")
    return float(value)


def _pair(name: str, value: Any) -> tuple[float, float]:
    lo, hi = (_real(name, v) for v in value)
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise ValueError(f"{name}={value!r} must be a (low, high) range with finite "
                         "low <= high")
    return lo, hi


def _coerce(name: str, value: Any, current: Any, vector: bool) -> Any:
    """A keyword override as a field value: a number, a 3-tuple, or a distribution.

    Raises:
        TypeError: a bool, a string, a complex number or another non-number.
        ValueError: a wrong shape, or a reversed or non-finite ``(low, high)`` range.
    """
    if isinstance(value, (Uniform, LogUniform, UniformVector, UnitVector)):
        return value
    if isinstance(value, PerEnv):
        return PerEnv(tuple(_coerce(name, v, current, vector) for v in value.values))
    if vector:
        if not isinstance(value, (tuple, list, np.ndarray)):
            raise TypeError(f"{name}={value!r} must be 3 numbers or a (low, high) pair of 3")
        rows = [value] if len(value) != 2 else list(value)
        if len(value) == 2 and all(isinstance(r, (tuple, list, np.ndarray)) and len(r) == 3
                                   for r in rows):
            lo = tuple(_real(name, v) for v in rows[0])
            hi = tuple(_real(name, v) for v in rows[1])
            if not all(math.isfinite(a) and math.isfinite(b) and a <= b
                       for a, b in zip(lo, hi, strict=True)):
                raise ValueError(f"{name}={value!r} must be a (low, high) range with finite "
                                 "low <= high in every component")
            return UniformVector(lo, hi)
        if len(value) == 3:
            return tuple(_real(name, v) for v in value)
        raise ValueError(f"{name}={value!r} must be 3 numbers or a (low, high) pair of 3")
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise ValueError(f"{name}={value!r} must be a number or a (low, high) pair")
        lo, hi = _pair(name, value)
        cls = LogUniform if isinstance(current, LogUniform) else Uniform
        try:
            return cls(lo, hi)
        except ValueError as exc:
            raise ValueError(f"{name}={value!r}: {exc}") from None
    return _real(name, value)


@dataclass(frozen=True)
class EpisodeDraw:
    """What :func:`sample_episodes` drew for ``n`` episodes.

    Attributes:
        theta: ``(n, PARAM_DIM)`` model parameters for :mod:`hauq_env.sim.paper`.
        state: ``(n, STATE_DIM)`` initial states.
        target: ``(n, 3)`` targets [m].
        record: field name (vector fields with ``_x/_y/_z`` or
            ``_roll/_pitch/_yaw`` suffixes) -> ``(n,)`` values.
    """

    theta: np.ndarray
    state: np.ndarray
    target: np.ndarray
    record: dict[str, np.ndarray]


def _uniform_bounds(value: Any) -> list[tuple[float, float]]:
    """The ``(low, high)`` of each uniform double a distribution's ``sample(rng, 1)``
    draws, in its order (none for a fixed value)."""
    if isinstance(value, Uniform):
        return [(value.low, value.high)]
    if isinstance(value, LogUniform):
        return [(math.log(value.low), math.log(value.high))]
    if isinstance(value, UniformVector):
        return list(zip(value.low, value.high, strict=True))
    if isinstance(value, UnitVector):
        return [(0.0, 2.0 * math.pi), (-value.max_elevation, value.max_elevation)]
    return []


def _from_uniform(value: Any, u: np.ndarray) -> np.ndarray:
    """``sample``'s values of every env from its uniform doubles ``u`` ``(n, k)``."""
    if isinstance(value, Uniform):
        return u[:, 0].copy()
    if isinstance(value, LogUniform):
        return np.exp(u[:, 0])
    if isinstance(value, UniformVector):
        return u.copy()
    az, el = u[:, 0], u[:, 1]
    return np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], axis=-1)


def _draw_distributions(fields: dict[str, Any], rngs: Sequence[np.random.Generator]
                        ) -> dict[str, np.ndarray]:
    """Every distribution-valued field for every env, with one generator call per env.

    Env ``i`` draws the uniform doubles of all its fields at once, in declaration order,
    from ``rngs[i]``: the same doubles, in the same order, as one ``sample(rng, 1)`` per
    field, so the values are those of :func:`_draw` to the bit (tested) at a fraction of
    the Python calls.
    """
    spans: dict[str, tuple[int, int]] = {}
    bounds: list[tuple[float, float]] = []
    for name, value in fields.items():
        b = _uniform_bounds(value)
        if b:
            spans[name] = (len(bounds), len(b))
            bounds += b
    if not bounds:
        return {}
    low = np.array([b[0] for b in bounds])
    high = np.array([b[1] for b in bounds])
    u = np.empty((len(rngs), len(bounds)))
    for i, rng in enumerate(rngs):
        u[i] = rng.uniform(low, high)
    return {name: _from_uniform(fields[name], u[:, a:a + k]) for name, (a, k) in spans.items()}


def _draw(value: Any, rngs: Sequence[np.random.Generator], vector: bool) -> np.ndarray:
    """A field that draws nothing (a fixed value or a :class:`PerEnv`) for every env;
    distributions are drawn by :func:`_draw_distributions`."""
    n = len(rngs)
    if isinstance(value, PerEnv):
        if len(value) != n:
            raise ValueError(f"a PerEnv value has {len(value)} entries for {n} envs")
        return np.asarray(value.values, dtype=float).reshape((n, 3) if vector else n)
    return np.tile(np.asarray(value, dtype=float), (n, 1) if vector else n)


def param_writer(theta: np.ndarray, slices: dict[str, slice]
                 ) -> Callable[[str, np.ndarray | float], None]:
    """``put(key, value)``: write a scalar, or one value per env (``(n,)`` or ``(n, k)``),
    into the named columns of ``theta`` (``(n, P)``)."""
    n = theta.shape[0]

    def put(key: str, val: np.ndarray | float) -> None:
        theta[:, slices[key]] = np.reshape(val, (n, -1)) if np.ndim(val) else val

    return put


def write_vehicle(theta: np.ndarray, slices: dict[str, slice], vehicle: VehicleParams,
                  yaw_key: str) -> None:
    """The nominal vehicle's columns of ``theta``, the same for every env (``yaw_key``:
    the column of its yaw coefficient)."""
    put = param_writer(theta, slices)
    put("dry_mass", vehicle.dry_mass)
    put("gravity", vehicle.gravity)
    put("arm_length", vehicle.arm_length)
    put(yaw_key, vehicle.yaw_coefficient)
    theta[:, slices["inertia"]] = vehicle.inertia_matrix.ravel()


def vector_suffixes(name: str) -> tuple[str, str, str]:
    """Record suffixes of a vector field's components."""
    return ("_roll", "_pitch", "_yaw") if name == "start_attitude" else ("_x", "_y", "_z")


def overrides_from_data(data: dict[str, Any]) -> dict[str, Any]:
    """Scenario keyword overrides from plain data (YAML or JSON: files, command lines).

    A number stays a number; a list becomes a tuple (``[low, high]`` draws uniformly, three
    numbers are a vector, ``[[3], [3]]`` a uniform box); ``{"unit_vector": e}`` draws random
    unit vectors with elevations in ``[-e, e]`` [rad] (:class:`UnitVector`). The scenario
    then checks each value as for any keyword override.

    Raises:
        TypeError: ``data`` is not a mapping of names, or a value of another form.
    """
    if not isinstance(data, dict) or not all(isinstance(k, str) for k in data):
        raise TypeError(f"scenario overrides {data!r} must be a mapping of field names")

    def convert(name: str, value: Any) -> Any:
        if isinstance(value, dict):
            if set(value) != {"unit_vector"}:
                raise TypeError(f"{name}={value!r}: the only mapping allowed is "
                                "{'unit_vector': max_elevation}")
            return UnitVector(float(value["unit_vector"]))
        if isinstance(value, list):
            return tuple(convert(name, v) if isinstance(v, list) else v for v in value)
        return value

    return {k: convert(k, v) for k, v in data.items()}
