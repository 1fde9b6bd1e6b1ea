"""Scenarios: what is drawn for each episode, and how.

A :class:`ScenarioConfig` is a frozen dataclass whose fields are either fixed
values or distributions (:class:`Uniform`, :class:`LogUniform`,
:class:`UniformVector`, :class:`UnitVector`). :func:`sample_episodes` draws one
episode per generator (the env passes its ``np_random``; the vector env one
generator per env), in field order, and returns the model parameter vectors, the
initial states, the targets and a flat ``name -> value`` record.

Registered scenarios (:data:`SCENARIOS`):

- ``"paper"``: the paper's Section 3 exactly (paper-notes section 7); only its
  noise follows the seed.
- ``"randomized"`` (the env default): drainage, water, waves, gusts, coupling
  terms and a small initial offset drawn per episode.
- ``"nominal"``: no water, no disturbances; a plain quadrotor take-off and
  hover, for debugging.
- ``"uneven-drainage"``: ``"randomized"`` with slower drainage and the centre of
  mass moved by the water (up to 2 cm per kg in x and y): a torque bias of up to
  about 3.5 N m that fades as the water drains, where a disturbance observer
  should matter.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Union

import numpy as np

from hauq_env.dynamics import (
    PARAM_DIM,
    PARAM_SLICES,
    POS,
    QUAT,
    RATE,
    STATE_DIM,
    VEL,
    set_drain_base,
)
from hauq_env.models import PAPER
from hauq_env.params import VehicleParams, check_finite, check_range
from hauq_env.rotations import quat_from_euler

__all__ = [
    "Uniform",
    "LogUniform",
    "UniformVector",
    "UnitVector",
    "DistributionConfig",
    "ScenarioConfig",
    "EpisodeDraw",
    "vector_suffixes",
    "SCENARIOS",
    "make_scenario",
    "sample_episodes",
    "overrides_from_record",
    "PAPER_VELOCITY_COUPLING",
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
    """Log-uniform on ``[low, high]``, ``0 < low <= high``."""

    low: float
    high: float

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

#: The paper's velocity-coupling matrix of A_P, eq. (70), row-major [N s/m].
PAPER_VELOCITY_COUPLING = (0.25, 1.0, 3.0, 1.0, 5.0, 1.0, 1.0, 1.0, 0.1)
_PAPER_RATE_COUPLING = (0.35, 0.10, 0.50)
#: The paper's noise levels, eq. (70): "sqrt(2) rand(1)" [N] and "sqrt(1e-7) rand(1)"
#: [rad/s^2], read as Gaussian standard deviations (paper-notes section 7).
_PAPER_FORCE_NOISE_STD = math.sqrt(2.0)
_PAPER_RATE_NOISE_STD = math.sqrt(1e-7)

# Field -> (low, high, low_inclusive, high_inclusive) for scalar fields.
_PAPER_SCALAR_RANGES: dict[str, tuple[float, float, bool, bool]] = {
    "water_mass0": (0.0, math.inf, True, True),  # checked against the vehicle too
    "drain_base": (0.0, 1.0, False, False),
    "inertia_delta_per_kg": (0.0, math.inf, True, True),
    "arm_delta_per_kg": (0.0, math.inf, True, True),
    "velocity_coupling_scale": (0.0, math.inf, True, True),
    "velocity_coupling_offdiag_scale": (0.0, math.inf, True, True),
    "rate_coupling_scale": (0.0, math.inf, True, True),
    "wave_amplitude": (0.0, math.inf, True, True),
    "wave_frequency": (0.0, math.inf, True, True),
    "wave_phase": (-math.inf, math.inf, True, True),
    "gust_force_amplitude": (0.0, math.inf, True, True),
    "gust_torque_amplitude": (0.0, math.inf, True, True),
    "gust_frequency": (0.0, math.inf, True, True),
    "gust_phase": (-math.inf, math.inf, True, True),
    "force_noise_std": (0.0, math.inf, True, True),
    "rate_noise_std": (0.0, math.inf, True, True),
    "gust_pulse_amplitude": (0.0, math.inf, True, True),
    "gust_pulse_start": (0.0, math.inf, True, True),
    "gust_pulse_duration": (0.0, math.inf, False, True),
}
_PAPER_VECTOR_FIELDS = (
    "gust_force_direction",
    "gust_torque_direction",
    "start_position",
    "start_attitude",
    "target",
    "gust_pulse_direction",
    "com_offset_per_kg",
)
_PAPER_DIRECTION_FIELDS = ("gust_force_direction", "gust_torque_direction", "gust_pulse_direction")


class DistributionConfig:
    """Shared machinery of the scenario dataclasses (this module's and the physical
    mode's): field validation, overrides, per-env drawing and replay records.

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

    def _check_fields(self) -> None:
        for name, cls in self.FIXED_FIELDS.items():
            if not isinstance(getattr(self, name), cls):
                raise ValueError(f"{name}={getattr(self, name)!r} must be a {cls.__name__}")
        for name, (lo, hi, li, hi_incl) in self.SCALAR_RANGES.items():
            value = getattr(self, name)
            if isinstance(value, (Uniform, LogUniform)):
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
            check_finite(name, value, 3)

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
            ValueError: for an unknown field name, listing the valid ones.
        """
        names = self.field_names()
        changes: dict[str, Any] = {}
        for key, value in overrides.items():
            if key in self.FIXED_FIELDS:
                cls = self.FIXED_FIELDS[key]
                if isinstance(value, dict):
                    value = cls(**value)
                if not isinstance(value, cls):
                    raise ValueError(f"{key}={value!r} must be a {cls.__name__} or a dict of "
                                     "its fields")
                changes[key] = value
                continue
            if key not in names:
                valid = ", ".join([*names, *self.FIXED_FIELDS])
                raise ValueError(f"unknown scenario parameter {key!r}; valid names: {valid}")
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
        for name in self.field_names():
            vec = name in self.VECTOR_FIELDS
            v = _draw(getattr(self, name), rngs, vec)
            values[name] = v
            if vec:
                for k, s in enumerate(vector_suffixes(name)):
                    rec[name + s] = v[:, k]
            else:
                rec[name] = v
        return values, rec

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


@dataclass(frozen=True)
class ScenarioConfig(DistributionConfig):
    """Per-episode scenario: each field is a fixed value or a distribution.

    Units are SI. Vector fields have three components (x, y, z or roll, pitch,
    yaw). Defaults are the paper's Section 3 (eq. 67-73).

    Attributes:
        name: Scenario name (for records).
        water_mass0: m0, water aboard at t = 0 [kg]; at most the vehicle's
            ``max_water_mass``.
        drain_base: b in ``m0 b^t`` [-], in (0, 1); the paper's 0.005 gives a
            time constant of 0.19 s.
        inertia_delta_per_kg: j0 / m0, inertia change per kg of water
            [kg m^2 / kg]; paper 0.01 / 2.
        arm_delta_per_kg: e0 / m0, arm change per kg of water [m / kg]; paper
            0.02 / 2.
        velocity_coupling_scale: factor on the paper's A_v matrix of eq. (70).
        velocity_coupling_offdiag_scale: extra factor on A_v's off-diagonal entries
            (0 keeps only the diagonal, as for paper-notes 8's comparison).
        rate_coupling_scale: factor on the paper's diag(0.35, 0.10, 0.50) of B_w.
        wave_amplitude: a_w [N]. wave_frequency: [rad/s]. wave_phase: [rad].
        gust_force_amplitude: a_g [N] on each component of ``gust_force_direction``.
        gust_force_direction: d_f, body frame [-].
        gust_torque_amplitude: a_t [N m] on each component of ``gust_torque_direction``.
        gust_torque_direction: d_t, body frame [-].
        gust_frequency: [rad/s]. gust_phase: [rad].
        force_noise_std: sigma_f of A_P's noise, per world axis [N].
        rate_noise_std: sigma_r of B_w's noise, per axis [rad/s^2].
        start_position: initial centre of mass [m].
        start_attitude: initial roll, pitch, yaw [rad].
        target: the point to reach and hold [m].
        gust_pulse_amplitude: a_p, peak force of a 1-cosine gust pulse [N] (0: off;
            the disturbance-rejection protocol turns it on).
        gust_pulse_direction: d_p, world frame [-].
        gust_pulse_start: t_p [s]. gust_pulse_duration: T_p [s].
        com_offset_per_kg: centre-of-mass offset per kg of water aboard, body frame
            [m/kg] (uneven drainage; not in the paper; z has no effect in this model).
    """

    SCALAR_RANGES: ClassVar[dict[str, tuple[float, float, bool, bool]]] = _PAPER_SCALAR_RANGES
    VECTOR_FIELDS: ClassVar[tuple[str, ...]] = _PAPER_VECTOR_FIELDS
    DIRECTION_FIELDS: ClassVar[tuple[str, ...]] = _PAPER_DIRECTION_FIELDS
    DISTURBANCES_OFF: ClassVar[dict[str, Any]] = {
        "velocity_coupling_scale": 0.0,
        "rate_coupling_scale": 0.0,
        "wave_amplitude": 0.0,
        "gust_force_amplitude": 0.0,
        "gust_torque_amplitude": 0.0,
        "force_noise_std": 0.0,
        "rate_noise_std": 0.0,
        "com_offset_per_kg": (0.0, 0.0, 0.0),
    }

    name: str = "paper"
    water_mass0: Scalar = 2.0
    drain_base: Scalar = 0.005
    inertia_delta_per_kg: Scalar = 0.005
    arm_delta_per_kg: Scalar = 0.01
    velocity_coupling_scale: Scalar = 1.0
    velocity_coupling_offdiag_scale: Scalar = 1.0
    rate_coupling_scale: Scalar = 1.0
    wave_amplitude: Scalar = 0.25
    wave_frequency: Scalar = 0.75 * math.pi
    wave_phase: Scalar = 0.0
    gust_force_amplitude: Scalar = 0.0005
    gust_force_direction: Vector = (1.0, 1.0, 1.0)
    gust_torque_amplitude: Scalar = 0.0005
    gust_torque_direction: Vector = (1.0, 1.0, 1.0)
    gust_frequency: Scalar = 0.25 * math.pi
    gust_phase: Scalar = 0.0
    force_noise_std: Scalar = _PAPER_FORCE_NOISE_STD
    rate_noise_std: Scalar = _PAPER_RATE_NOISE_STD
    start_position: Vector = (0.0, 0.0, -0.5)
    start_attitude: Vector = (0.0, 0.0, 0.0)
    target: Vector = (0.0, 0.0, 0.5)
    gust_pulse_amplitude: Scalar = 0.0
    gust_pulse_direction: Vector = (1.0, 0.0, 0.0)
    gust_pulse_start: Scalar = 3.0
    gust_pulse_duration: Scalar = 0.5
    com_offset_per_kg: Vector = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        self._check_fields()

    def check_vehicle(self, vehicle: VehicleParams) -> None:
        """Raise ``ValueError`` if the water could exceed the vehicle's maximum."""
        w = self.water_mass0
        top = w.support()[1] if isinstance(w, (Uniform, LogUniform)) else float(w)
        check_range("water_mass0", top, 0.0, vehicle.max_water_mass)

    def sample(self, vehicle: VehicleParams, rngs: Sequence[np.random.Generator]
               ) -> EpisodeDraw:
        """One episode per generator (see :func:`sample_episodes`)."""
        return _sample_paper(self, vehicle, rngs)

    @property
    def model(self) -> Any:
        """The physics this scenario runs on (:data:`hauq_env.models.PAPER`)."""
        return PAPER

    def default_vehicle(self) -> VehicleParams:
        """The nominal vehicle when the env is given none: the paper's."""
        return VehicleParams()


def _coerce(name: str, value: Any, current: Any, vector: bool) -> Any:
    if isinstance(value, (Uniform, LogUniform, UniformVector, UnitVector)):
        return value
    if vector:
        arr = np.asarray(value, dtype=float)
        if arr.shape == (2, 3):
            return UniformVector(tuple(arr[0]), tuple(arr[1]))
        if arr.shape == (3,):
            return tuple(float(v) for v in arr)
        raise ValueError(f"{name}={value!r} must be 3 numbers or a (low, high) pair of 3")
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise ValueError(f"{name}={value!r} must be a number or a (low, high) pair")
        cls = LogUniform if isinstance(current, LogUniform) else Uniform
        return cls(float(value[0]), float(value[1]))
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r} is not a number") from None


def _paper() -> ScenarioConfig:
    return ScenarioConfig(name="paper")


def _randomized() -> ScenarioConfig:
    return ScenarioConfig(
        name="randomized",
        water_mass0=Uniform(1.0, 2.0),
        drain_base=LogUniform(1e-4, 0.3),
        velocity_coupling_scale=Uniform(0.0, 1.0),
        rate_coupling_scale=Uniform(0.0, 1.0),
        wave_amplitude=Uniform(0.0, 4.0),
        wave_frequency=Uniform(1.0, 6.0),
        wave_phase=Uniform(0.0, 2.0 * math.pi),
        gust_force_amplitude=Uniform(0.0, 3.0),
        gust_force_direction=UnitVector(max_elevation=0.3),
        gust_torque_amplitude=Uniform(0.0, 0.1),
        gust_torque_direction=UnitVector(),
        gust_frequency=Uniform(0.5, 3.0),
        gust_phase=Uniform(0.0, 2.0 * math.pi),
        start_position=UniformVector((-0.1, -0.1, -0.6), (0.1, 0.1, -0.4)),
        start_attitude=UniformVector((-0.05, -0.05, -0.1), (0.05, 0.05, 0.1)),
    )


def _nominal() -> ScenarioConfig:
    return ScenarioConfig(
        name="nominal",
        water_mass0=0.0,
        inertia_delta_per_kg=0.0,
        arm_delta_per_kg=0.0,
        velocity_coupling_scale=0.0,
        rate_coupling_scale=0.0,
        wave_amplitude=0.0,
        gust_force_amplitude=0.0,
        gust_torque_amplitude=0.0,
        force_noise_std=0.0,
        rate_noise_std=0.0,
    )


def _uneven_drainage() -> ScenarioConfig:
    return dataclasses.replace(
        _randomized(),
        name="uneven-drainage",
        drain_base=LogUniform(0.05, 0.5),
        com_offset_per_kg=UniformVector((-0.02, -0.02, 0.0), (0.02, 0.02, 0.0)),
    )


#: Registered scenario names -> factories.
SCENARIOS = {
    "paper": _paper,
    "randomized": _randomized,
    "nominal": _nominal,
    "uneven-drainage": _uneven_drainage,
}


def make_scenario(name: str | ScenarioConfig, **overrides: Any) -> ScenarioConfig:
    """The named scenario (or a given config) with keyword overrides applied.

    Raises:
        ValueError: for an unknown name (listing the valid ones) or override.
    """
    if isinstance(name, ScenarioConfig):
        base = name
    elif name in SCENARIOS:
        base = SCENARIOS[name]()
    else:
        raise ValueError(
            f"unknown scenario {name!r}; valid scenarios: {', '.join(sorted(SCENARIOS))}"
        )
    return base.with_overrides(**overrides) if overrides else base


@dataclass(frozen=True)
class EpisodeDraw:
    """What :func:`sample_episodes` drew for ``n`` episodes.

    Attributes:
        theta: ``(n, PARAM_DIM)`` model parameters for :mod:`hauq_env.dynamics`.
        state: ``(n, STATE_DIM)`` initial states.
        target: ``(n, 3)`` targets [m].
        record: field name (vector fields with ``_x/_y/_z`` or
            ``_roll/_pitch/_yaw`` suffixes) -> ``(n,)`` values.
    """

    theta: np.ndarray
    state: np.ndarray
    target: np.ndarray
    record: dict[str, np.ndarray]


_DISTRIBUTIONS = (Uniform, LogUniform, UniformVector, UnitVector)


def _draw(value: Any, rngs: Sequence[np.random.Generator], vector: bool) -> np.ndarray:
    """One field for every env: env ``i`` draws from ``rngs[i]`` only."""
    n = len(rngs)
    if isinstance(value, _DISTRIBUTIONS):
        return np.concatenate([value.sample(rng, 1) for rng in rngs])
    return np.tile(np.asarray(value, dtype=float), (n, 1) if vector else n)


def sample_episodes(
    config: DistributionConfig, vehicle: VehicleParams, rngs: Sequence[np.random.Generator]
) -> EpisodeDraw:
    """Draw one episode of ``config`` for ``vehicle`` per generator.

    Episode ``i`` draws its fields in declaration order from ``rngs[i]`` alone, so
    it depends only on that generator's state: the same as a batch of one.
    Dispatches to the config's own ``sample`` (the paper's lumped model here, the
    physical mode in :mod:`hauq_env.physical_scenarios`).
    """
    return config.sample(vehicle, rngs)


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


def _sample_paper(
    config: ScenarioConfig, vehicle: VehicleParams, rngs: Sequence[np.random.Generator]
) -> EpisodeDraw:
    """The paper model's :func:`sample_episodes`."""
    n = len(rngs)
    values, rec = config.draw_fields(rngs)
    theta = np.zeros((n, PARAM_DIM))
    put = param_writer(theta, PARAM_SLICES)
    write_vehicle(theta, PARAM_SLICES, vehicle, "yaw_coefficient")
    w0 = values["water_mass0"]
    put("water_mass0", w0)
    set_drain_base(theta, values["drain_base"])
    put("inertia_delta0", values["inertia_delta_per_kg"] * w0)
    put("arm_delta0", values["arm_delta_per_kg"] * w0)
    a_v = np.asarray(PAPER_VELOCITY_COUPLING)
    diag = np.zeros(9)
    diag[[0, 4, 8]] = a_v[[0, 4, 8]]
    off = values["velocity_coupling_offdiag_scale"][:, None]
    theta[:, PARAM_SLICES["velocity_coupling"]] = values["velocity_coupling_scale"][:, None] * (
        diag + off * (a_v - diag))
    theta[:, PARAM_SLICES["rate_coupling"]] = (
        values["rate_coupling_scale"][:, None] * np.asarray(_PAPER_RATE_COUPLING)
    )
    for key in (
        "wave_amplitude", "wave_frequency", "wave_phase", "gust_force_amplitude",
        "gust_torque_amplitude", "gust_frequency", "gust_phase", "force_noise_std",
        "rate_noise_std", "gust_pulse_amplitude", "gust_pulse_start", "gust_pulse_duration",
    ):
        put(key, values[key])
    for key in ("gust_force_direction", "gust_torque_direction", "gust_pulse_direction"):
        theta[:, PARAM_SLICES[key]] = values[key]
    theta[:, PARAM_SLICES["com_offset0"]] = values["com_offset_per_kg"][:, :2] * w0[:, None]

    state = np.zeros((n, STATE_DIM))
    state[:, POS] = values["start_position"]
    state[:, QUAT] = quat_from_euler(values["start_attitude"])
    state[:, VEL] = 0.0
    state[:, RATE] = 0.0
    return EpisodeDraw(theta=theta, state=state, target=values["target"], record=rec)


def overrides_from_record(record: dict[str, float],
                          config_cls: type[DistributionConfig] | None = None) -> dict[str, Any]:
    """Keyword overrides that fix every field of ``config_cls`` (default
    :class:`ScenarioConfig`) to one episode's record; see
    :meth:`DistributionConfig.overrides_from_record`."""
    return (config_cls or ScenarioConfig).overrides_from_record(record)


def vector_suffixes(name: str) -> tuple[str, str, str]:
    """Record suffixes of a vector field's components."""
    return ("_roll", "_pitch", "_yaw") if name == "start_attitude" else ("_x", "_y", "_z")
