"""The paper model's scenarios: :class:`PaperScenarioConfig` and its registered instances.

Registered here (:data:`PAPER_SCENARIOS`):

- ``"paper"``: the paper's Section 3 exactly (see ``docs/paper-model.md``); only its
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
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from hauq_env.params import VehicleParams, check_range
from hauq_env.scenarios.distributions import (
    DistributionConfig,
    EpisodeDraw,
    LogUniform,
    PerEnv,
    Scalar,
    Uniform,
    UniformVector,
    UnitVector,
    Vector,
    param_writer,
    write_vehicle,
)
from hauq_env.sim.model import PhysicsModel
from hauq_env.sim.paper import (
    PAPER,
    PARAM_DIM,
    PARAM_SLICES,
    POS,
    QUAT,
    RATE,
    STATE_DIM,
    VEL,
    set_drain_base,
)
from hauq_env.sim.rotations import quat_from_euler

__all__ = ["PaperScenarioConfig", "PAPER_SCENARIOS", "PAPER_VELOCITY_COUPLING"]

#: The paper's velocity-coupling matrix of A_P, eq. (70), row-major [N s/m].
PAPER_VELOCITY_COUPLING = (0.25, 1.0, 3.0, 1.0, 5.0, 1.0, 1.0, 1.0, 0.1)
_PAPER_RATE_COUPLING = (0.35, 0.10, 0.50)
#: The paper's noise levels, eq. (70): "sqrt(2) rand(1)" [N] and "sqrt(1e-7) rand(1)"
#: [rad/s^2], read as Gaussian standard deviations (docs/paper-model.md).
_PAPER_FORCE_NOISE_STD = math.sqrt(2.0)
_PAPER_RATE_NOISE_STD = math.sqrt(1e-7)

#: Upper bound of the gains, scales, amplitudes, frequencies and noise levels: far beyond
#: any physical meaning, and far below what overflows when the draw is scaled.
MAX_MAGNITUDE = 1e6

# Field -> (low, high, low_inclusive, high_inclusive) for scalar fields.
_PAPER_SCALAR_RANGES: dict[str, tuple[float, float, bool, bool]] = {
    "water_mass0": (0.0, math.inf, True, True),  # checked against the vehicle too
    "drain_base": (0.0, 1.0, False, False),
    "inertia_delta_per_kg": (0.0, MAX_MAGNITUDE, True, True),
    "arm_delta_per_kg": (0.0, MAX_MAGNITUDE, True, True),
    "velocity_coupling_scale": (0.0, MAX_MAGNITUDE, True, True),
    "velocity_coupling_offdiag_scale": (0.0, MAX_MAGNITUDE, True, True),
    "rate_coupling_scale": (0.0, MAX_MAGNITUDE, True, True),
    "wave_amplitude": (0.0, MAX_MAGNITUDE, True, True),
    "wave_frequency": (0.0, MAX_MAGNITUDE, True, True),
    "wave_phase": (-math.inf, math.inf, True, True),
    "gust_force_amplitude": (0.0, MAX_MAGNITUDE, True, True),
    "gust_torque_amplitude": (0.0, MAX_MAGNITUDE, True, True),
    "gust_frequency": (0.0, MAX_MAGNITUDE, True, True),
    "gust_phase": (-math.inf, math.inf, True, True),
    "force_noise_std": (0.0, MAX_MAGNITUDE, True, True),
    "rate_noise_std": (0.0, MAX_MAGNITUDE, True, True),
    "gust_pulse_amplitude": (0.0, MAX_MAGNITUDE, True, True),
    "gust_pulse_start": (0.0, math.inf, True, True),
    "gust_pulse_duration": (0.0, MAX_MAGNITUDE, False, True),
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


@dataclass(frozen=True)
class PaperScenarioConfig(DistributionConfig):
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
            (0 keeps only the diagonal: the claims comparison of docs/paper-model.md).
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
        top = w.support()[1] if isinstance(w, (Uniform, LogUniform, PerEnv)) else float(w)
        check_range("water_mass0", top, 0.0, vehicle.max_water_mass)

    def sample(self, vehicle: VehicleParams, rngs: Sequence[np.random.Generator]
               ) -> EpisodeDraw:
        """One episode per generator (see :func:`sample_episodes`)."""
        return _sample_paper(self, vehicle, rngs)

    @property
    def model(self) -> PhysicsModel:
        """The physics this scenario runs on (:data:`hauq_env.sim.paper.PAPER`)."""
        return PAPER

    def default_vehicle(self) -> VehicleParams:
        """The nominal vehicle when the env is given none: the paper's."""
        return VehicleParams()


def _paper() -> PaperScenarioConfig:
    return PaperScenarioConfig(name="paper")


def _randomized() -> PaperScenarioConfig:
    return PaperScenarioConfig(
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


def _nominal() -> PaperScenarioConfig:
    return PaperScenarioConfig(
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


def _uneven_drainage() -> PaperScenarioConfig:
    return dataclasses.replace(
        _randomized(),
        name="uneven-drainage",
        drain_base=LogUniform(0.05, 0.5),
        com_offset_per_kg=UniformVector((-0.02, -0.02, 0.0), (0.02, 0.02, 0.0)),
    )


def _sample_paper(
    config: PaperScenarioConfig, vehicle: VehicleParams, rngs: Sequence[np.random.Generator]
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


#: The paper model's registered scenarios: name -> factory.
PAPER_SCENARIOS = {
    "paper": _paper,
    "randomized": _randomized,
    "nominal": _nominal,
    "uneven-drainage": _uneven_drainage,
}
