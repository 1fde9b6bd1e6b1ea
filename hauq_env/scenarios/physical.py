"""Scenarios of the physical mode (``docs/physical-mode.md``): what is drawn per episode.

:class:`PhysicalScenarioConfig` works like :class:`~hauq_env.scenarios.PaperScenarioConfig`
(fixed values or distributions, overrides, records) and runs on
:data:`hauq_env.sim.physical.PHYSICAL`. Registered scenarios:

- ``"physical"``: calm water, randomised hull (buoyancy ratio, drag), drainage
  (hole areas, discharge coefficient, fill), motor lag, yaw coefficient, light
  gusts (Dryden at a quarter of "light"), mocap-grade sensor noise.
- ``"physical-calm"``: deterministic reference: nominal values, no wind, no
  sensor noise, equal holes of 12.6 cm^2.
- ``"physical-sea-state-1"``: ``physical`` on a JONSWAP sea of Hs 0.05-0.1 m.
- ``"physical-sea-state-2"``: Hs 0.1-0.3 m with the hover target raised to
  1.2 m so the hull clears the crests (the spec's P(crest > 0.22 m) is 0.22 per
  wave at the paper's 0.5 m), and the start 0.1 m shallower (centre of mass at
  -0.4 m, hull still under the troughs): from the paper's -0.5 m the rotors sit
  only 0.13 m above the mean water and a crest drowns them before any policy can
  act in about 9 % of the episodes (ended at 0.11 s, whatever the policy).
- ``"physical-gusty"``: ``physical`` with Dryden "light" turbulence (W20 = 15 kt)
  and a mean wind of up to 3 m/s.
- ``"physical-asymmetric-drainage"``: front holes 25-30 cm^2, rear 3-4 cm^2: the
  front empties in about half a second, the rear takes seconds, a centre-of-mass
  shift of several centimetres (the case for a disturbance observer).

Draw order per env: the fields in declaration order, then the wave components
(:func:`hauq_env.sim.physical.waves.sample_components`), then the initial Dryden state.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np

from hauq_env.params import VehicleParams
from hauq_env.scenarios.distributions import (
    DistributionConfig,
    EpisodeDraw,
    LogUniform,
    PerEnv,
    Scalar,
    Uniform,
    UniformVector,
    Vector,
    param_writer,
    write_vehicle,
)
from hauq_env.sim import physical
from hauq_env.sim.model import PhysicsModel
from hauq_env.sim.physical import PHYSICAL
from hauq_env.sim.physical.gusts import W20, dryden_parameters
from hauq_env.sim.physical.params import HullParams
from hauq_env.sim.physical.waves import sample_components
from hauq_env.sim.rotations import quat_from_euler

__all__ = ["PhysicalScenarioConfig", "PHYSICAL_SCENARIOS", "PHYSICAL_VEHICLE",
           "GEOMETRIC_BUOYANCY_RATIO", "MIN_WAVE_HEIGHT"]

#: Smallest non-zero significant wave height [m] (below it the spectrum under- and
#: overflows; 0 is calm water).
MIN_WAVE_HEIGHT = 1e-3

#: Nominal vehicle of the physical mode: the paper's mass, arm and inertia (so the
#: modes compare), g = 9.81, a realistic yaw coefficient (the paper's C = 1 m is
#: 30-100x too large; docs/physical-mode.md) and the most water the bays hold
#: (two 1 L bays of sea water, 2.05 kg).
PHYSICAL_VEHICLE = VehicleParams(
    yaw_coefficient=0.02, gravity=9.81,
    max_water_mass=math.ceil(2.0 * HullParams().bay_volume * 1025.0 * 1000.0) / 1000.0)
#: beta = rho V_s / M of the hull as built: fresh water, the default hull's sealed volume
#: (its envelope less the two bays, 7.047 L) and the nominal dry mass (1.00674; the
#: physical model's specification rounds it to 1.007).
GEOMETRIC_BUOYANCY_RATIO = 1000.0 * HullParams().solid_volume / PHYSICAL_VEHICLE.dry_mass

_INF = math.inf
_SCALAR_RANGES: dict[str, tuple[float, float, bool, bool]] = {
    "water_density": (900.0, 1100.0, True, True),
    "buoyancy_ratio": (0.5, 1.5, True, True),
    "cross_drag_coefficient": (0.0, 5.0, True, True),
    "axial_drag_coefficient": (0.0, 5.0, True, True),
    "discharge_coefficient": (0.0, 1.0, False, True),
    "hole_area_front": (0.0, 0.01, False, True),
    "hole_area_rear": (0.0, 0.01, False, True),
    "fill_fraction": (0.0, 1.0, True, True),
    "fill_split": (-1.0, 1.0, True, True),
    "significant_wave_height": (0.0, 2.5, True, True),
    "peak_period_ratio": (2.0, 8.0, True, True),
    "wave_heading": (-_INF, _INF, True, True),
    "wave_spread": (0.0, math.pi, True, True),
    "water_depth": (0.5, 1e4, True, True),
    "turbulence_w20": (0.0, 30.0, True, True),
    "mean_wind_speed": (0.0, 20.0, True, True),
    "mean_wind_heading": (-_INF, _INF, True, True),
    "wind_gust_speed": (0.0, 30.0, True, True),
    "wind_gust_start": (0.0, _INF, True, True),
    "wind_gust_duration": (0.0, _INF, False, True),
    "wind_gust_step": (0.0, 1.0, True, True),
    "gust_pulse_amplitude": (0.0, _INF, True, True),
    "gust_pulse_start": (0.0, _INF, True, True),
    "gust_pulse_duration": (0.0, _INF, False, True),
    "motor_time_constant_up": (1e-3, 1.0, True, True),
    "motor_time_constant_down": (1e-3, 1.0, True, True),
    "yaw_coefficient": (0.0, 1.0, False, True),
    "water_effect": (0.0, 1.0, True, True),
    "position_noise_std": (0.0, 1.0, True, True),
    "velocity_noise_std": (0.0, 1.0, True, True),
    "attitude_noise_std": (0.0, 0.5, True, True),
    "rate_noise_std": (0.0, 1.0, True, True),
}
_VECTOR_FIELDS = ("wind_gust_direction", "gust_pulse_direction", "start_position",
                  "start_attitude", "target")
_DIRECTION_FIELDS = ("wind_gust_direction", "gust_pulse_direction")


@dataclass(frozen=True)
class PhysicalScenarioConfig(DistributionConfig):
    """Per-episode scenario of the physical mode (SI units; a field is a value or a
    distribution). Defaults are the specification's nominal values.

    Attributes:
        name: scenario name.
        water_density: rho_w [kg/m^3] (1000 tank, 1025 sea).
        buoyancy_ratio: beta = rho V_s / M of the sealed volume [-] (scales the
            solid part of every strip's displaced area; default
            :data:`GEOMETRIC_BUOYANCY_RATIO`, the hull as built).
        cross_drag_coefficient: C_dc [-]. axial_drag_coefficient: C_da [-].
        discharge_coefficient: C_d of the drain holes [-].
        hole_area_front, hole_area_rear: total hole area of each bay [m^2].
        fill_fraction: f0, water in the bays at t = 0 as a fraction of their volume.
        fill_split: s, front bay holds f0 (1 + s), rear f0 (1 - s) (clipped to full).
        significant_wave_height: Hs [m] (0: calm water).
        peak_period_ratio: Tp / sqrt(Hs) [s/m^0.5] (PM fully developed: about 5).
        wave_heading: direction the waves travel to [rad]. wave_spread: half-width of
            the heading spread [rad].
        water_depth: [m] (1000: deep water for every wave of interest).
        turbulence_w20: W20 of the Dryden model [m/s] (0: off; light 7.7).
        mean_wind_speed: [m/s]. mean_wind_heading: direction the wind blows to [rad].
        wind_gust_speed: V_m of a 1-cosine wind gust [m/s] (0: off).
        wind_gust_direction: world unit vector. wind_gust_start, wind_gust_duration: [s].
        wind_gust_step: 0 for the pulse form (one full 1-cosine period over the
            duration, back to calm), 1 for the step form (rises over the duration, then
            holds V_m: MIL-F-8785C's discrete gust); only 0 and 1 are allowed.
        gust_pulse_amplitude: peak of the 1-cosine force pulse of the
            disturbance-rejection protocol (as in the paper scenarios) [N] (0: off).
        gust_pulse_direction: world unit vector. gust_pulse_start, gust_pulse_duration: [s].
        motor_time_constant_up, motor_time_constant_down: rotor lag [s].
        yaw_coefficient: true kappa of the rotors [m] (the controller knows the
            vehicle's nominal one).
        water_effect: k_w of the Cheeseman-Bennett thrust gain over the water [-].
        position_noise_std [m], velocity_noise_std [m/s], attitude_noise_std [rad],
            rate_noise_std [rad/s]: white sensor noise on the observation.
        start_position: initial position of the dry centre of mass [m].
        start_attitude: roll, pitch, yaw [rad]. target: [m].
        hull: the fixed geometry and constants (:class:`HullParams`; not drawn), e.g.
            ``gym.make(..., scenario="physical", hull=HullParams(n_strips=32))``.
    """

    SCALAR_RANGES: ClassVar[dict[str, tuple[float, float, bool, bool]]] = _SCALAR_RANGES
    VECTOR_FIELDS: ClassVar[tuple[str, ...]] = _VECTOR_FIELDS
    DIRECTION_FIELDS: ClassVar[tuple[str, ...]] = _DIRECTION_FIELDS
    FIXED_FIELDS: ClassVar[dict[str, type]] = {"hull": HullParams}
    DISTURBANCES_OFF: ClassVar[dict[str, Any]] = {
        "significant_wave_height": 0.0,
        "turbulence_w20": 0.0,
        "mean_wind_speed": 0.0,
        "wind_gust_speed": 0.0,
        "position_noise_std": 0.0,
        "velocity_noise_std": 0.0,
        "attitude_noise_std": 0.0,
        "rate_noise_std": 0.0,
    }

    name: str = "physical-calm"
    water_density: Scalar = 1000.0
    buoyancy_ratio: Scalar = GEOMETRIC_BUOYANCY_RATIO
    cross_drag_coefficient: Scalar = 0.82
    axial_drag_coefficient: Scalar = 0.99
    discharge_coefficient: Scalar = 0.6
    hole_area_front: Scalar = 12.6e-4
    hole_area_rear: Scalar = 12.6e-4
    fill_fraction: Scalar = 1.0
    fill_split: Scalar = 0.0
    significant_wave_height: Scalar = 0.0
    peak_period_ratio: Scalar = 5.0
    wave_heading: Scalar = 0.0
    wave_spread: Scalar = math.pi / 6
    water_depth: Scalar = 1000.0
    turbulence_w20: Scalar = 0.0
    mean_wind_speed: Scalar = 0.0
    mean_wind_heading: Scalar = 0.0
    wind_gust_speed: Scalar = 0.0
    wind_gust_direction: Vector = (1.0, 0.0, 0.0)
    wind_gust_start: Scalar = 3.0
    wind_gust_duration: Scalar = 1.0
    wind_gust_step: Scalar = 0.0
    gust_pulse_amplitude: Scalar = 0.0
    gust_pulse_direction: Vector = (1.0, 0.0, 0.0)
    gust_pulse_start: Scalar = 3.0
    gust_pulse_duration: Scalar = 0.5
    motor_time_constant_up: Scalar = 0.03
    motor_time_constant_down: Scalar = 0.03
    yaw_coefficient: Scalar = 0.02
    water_effect: Scalar = 0.0
    position_noise_std: Scalar = 0.0
    velocity_noise_std: Scalar = 0.0
    attitude_noise_std: Scalar = 0.0
    rate_noise_std: Scalar = 0.0
    start_position: Vector = (0.0, 0.0, -0.5)
    start_attitude: Vector = (0.0, 0.0, 0.0)
    target: Vector = (0.0, 0.0, 0.5)
    hull: HullParams = field(default_factory=HullParams)
    #: Number of wave components (fixed per scenario, not drawn).
    wave_components: ClassVar[int] = 40

    def __post_init__(self) -> None:
        self._check_fields()
        hs = self.significant_wave_height
        for bound in (hs.support() if isinstance(hs, (Uniform, LogUniform, PerEnv)) else (hs,)):
            if 0.0 < bound < MIN_WAVE_HEIGHT:
                raise ValueError(f"significant_wave_height={hs!r}: {bound!r} m is below "
                                 f"{MIN_WAVE_HEIGHT} m; use 0 for calm water")
        if self.wind_gust_step not in (0, 1):  # a distribution or any other number
            raise ValueError(f"wind_gust_step={self.wind_gust_step!r} must be 0 (pulse form) "
                             "or 1 (step form)")

    @property
    def model(self) -> PhysicsModel:
        """:data:`hauq_env.sim.physical.PHYSICAL`."""
        return PHYSICAL

    def default_vehicle(self) -> VehicleParams:
        """:data:`PHYSICAL_VEHICLE`; for water denser than sea water, the same vehicle
        with the most water its bays hold in it."""
        rho = self.water_density
        top = rho.support()[1] if isinstance(rho, (Uniform, LogUniform, PerEnv)) else float(rho)
        held = math.ceil(2.0 * self.hull.bay_volume * top * 1000.0) / 1000.0
        if held <= PHYSICAL_VEHICLE.max_water_mass:
            return PHYSICAL_VEHICLE
        return replace(PHYSICAL_VEHICLE, max_water_mass=held)

    def check_vehicle(self, vehicle: VehicleParams) -> None:
        """Raise ``ValueError`` if the bays could hold more water than the vehicle's
        ``max_water_mass`` (what controllers are told)."""
        rho = self.water_density
        top = rho.support()[1] if isinstance(rho, (Uniform, LogUniform, PerEnv)) else float(rho)
        bays = 2.0 * self.hull.bay_volume * top
        if vehicle.max_water_mass < 0.999 * bays:
            raise ValueError(f"vehicle max_water_mass={vehicle.max_water_mass!r} kg is below the "
                             f"{bays:.3f} kg the bays hold at water_density={top!r}; give a "
                             f"vehicle with max_water_mass >= {bays:.3f}")

    def sample(self, vehicle: VehicleParams, rngs: Sequence[np.random.Generator]
               ) -> EpisodeDraw:
        """One episode per generator (see :func:`hauq_env.scenarios.sample_episodes`)."""
        return _sample_physical(self, vehicle, self.hull, rngs)


def _sample_physical(config: PhysicalScenarioConfig, vehicle: VehicleParams, hull: HullParams,
                     rngs: Sequence[np.random.Generator]) -> EpisodeDraw:
    n = len(rngs)
    values, rec = config.draw_fields(rngs)
    sl = physical.PARAM_SLICES
    theta = np.zeros((n, physical.PARAM_DIM))
    put = param_writer(theta, sl)
    write_vehicle(theta, sl, vehicle, "nominal_yaw_coefficient")
    rho = values["water_density"]
    put("water_density", rho)
    # beta = rho V_s / M: the solid part of the displaced area is scaled to give it.
    put("solid_scale", values["buoyancy_ratio"] * vehicle.dry_mass / (rho * hull.solid_volume))
    for key in ("radius", "length", "n_strips", "axis_depth", "rotor_height", "bay_radius",
                "bay_length", "bay_center", "cross_added_mass", "axial_added_mass",
                "linear_damping", "angular_damping", "air_drag_area", "air_density",
                "drain_smoothing", "max_immersion_time", "min_section_cos", "immersion_band",
                "rotor_radius", "added_mass_rate", "linearized_waves"):
        put(key, float(getattr(hull, key)))
    put("cross_drag", values["cross_drag_coefficient"])
    put("axial_drag", values["axial_drag_coefficient"])
    put("discharge_coefficient", values["discharge_coefficient"])
    theta[:, sl["hole_area"]] = np.stack([values["hole_area_front"],
                                          values["hole_area_rear"]], axis=1)
    put("motor_tau_up", values["motor_time_constant_up"])
    put("motor_tau_down", values["motor_time_constant_down"])
    put("yaw_coefficient", values["yaw_coefficient"])
    put("water_effect", values["water_effect"])
    heading = values["mean_wind_heading"]
    speed = values["mean_wind_speed"]
    theta[:, sl["mean_wind"]] = np.stack([speed * np.cos(heading), speed * np.sin(heading)], 1)
    theta[:, sl["wind_axis"]] = np.stack([np.cos(heading), np.sin(heading)], 1)
    for key in ("wind_gust_speed", "wind_gust_start", "wind_gust_duration", "wind_gust_step",
                "gust_pulse_amplitude", "gust_pulse_start", "gust_pulse_duration"):
        put(key, values[key])
    theta[:, sl["wind_gust_direction"]] = values["wind_gust_direction"]
    theta[:, sl["gust_pulse_direction"]] = values["gust_pulse_direction"]
    theta[:, sl["sensor_std"]] = np.stack([values[k] for k in (
        "position_noise_std", "velocity_noise_std", "attitude_noise_std", "rate_noise_std")], 1)

    state = np.zeros((n, physical.STATE_DIM))
    state[:, physical.POS] = values["start_position"]
    state[:, physical.QUAT] = quat_from_euler(values["start_attitude"])
    f0, split = values["fill_fraction"], values["fill_split"]
    state[:, physical.BAYS] = hull.bay_volume * np.clip(
        np.stack([f0 * (1.0 + split), f0 * (1.0 - split)], 1), 0.0, 1.0)
    n_comp = config.wave_components
    hs_all = values["significant_wave_height"]
    tp_all = values["peak_period_ratio"] * np.sqrt(hs_all)
    rec["peak_period"] = tp_all
    for i, rng in enumerate(rngs):
        hs = float(hs_all[i])
        if hs > 0.0:
            comps = sample_components(rng, hs, float(tp_all[i]), n_comp,
                                      float(values["wave_heading"][i]),
                                      float(values["wave_spread"][i]), None,
                                      vehicle.gravity, float(values["water_depth"][i]))
            theta[i, sl["waves"].start:sl["waves"].start + comps.size] = comps.ravel()
            theta[i, sl["n_waves"]] = n_comp
            theta[i, sl["crest_bound"]] = comps[:, 0].sum()
        sigma, length = dryden_parameters(float(values["turbulence_w20"][i]),
                                          altitude=float(values["target"][i, 2]))
        theta[i, sl["turbulence_sigma"]] = sigma
        theta[i, sl["turbulence_length"]] = length
        # Start the turbulence in its stationary distribution.
        state[i, physical.TURBULENCE] = sigma * rng.standard_normal(3)
    return EpisodeDraw(theta=theta, state=state, target=values["target"], record=rec)


_LIGHT = W20["light"]


def _physical() -> PhysicalScenarioConfig:
    return PhysicalScenarioConfig(
        name="physical",
        buoyancy_ratio=Uniform(0.95, 1.05),
        cross_drag_coefficient=Uniform(0.82 * 0.7, 0.82 * 1.3),
        axial_drag_coefficient=Uniform(0.99 * 0.7, 0.99 * 1.3),
        discharge_coefficient=Uniform(0.55, 0.65),
        hole_area_front=LogUniform(3e-4, 3e-3),
        hole_area_rear=LogUniform(3e-4, 3e-3),
        fill_fraction=Uniform(0.7, 1.0),
        fill_split=Uniform(-0.2, 0.2),
        turbulence_w20=Uniform(0.0, 0.25 * _LIGHT),
        mean_wind_speed=Uniform(0.0, 1.0),
        mean_wind_heading=Uniform(0.0, 2.0 * math.pi),
        motor_time_constant_up=Uniform(0.02, 0.05),
        motor_time_constant_down=Uniform(0.02, 0.05),
        yaw_coefficient=Uniform(0.01, 0.03),
        position_noise_std=1e-3,
        velocity_noise_std=0.02,
        attitude_noise_std=math.radians(0.2),
        rate_noise_std=3.4e-3,
        start_position=UniformVector((-0.05, -0.05, -0.55), (0.05, 0.05, -0.45)),
        start_attitude=UniformVector((-0.03, -0.03, -0.1), (0.03, 0.03, 0.1)),
    )


def _sea_state(hs: Uniform, target_z: float, name: str, start_z: float = -0.5
               ) -> PhysicalScenarioConfig:
    return replace(
        _physical(), name=name, water_density=1025.0, significant_wave_height=hs,
        peak_period_ratio=Uniform(3.6, 5.0), wave_heading=Uniform(0.0, 2.0 * math.pi),
        target=(0.0, 0.0, target_z),
        start_position=UniformVector((-0.05, -0.05, start_z - 0.05), (0.05, 0.05, start_z + 0.05)))


PHYSICAL_SCENARIOS = {
    "physical": _physical,
    "physical-calm": lambda: PhysicalScenarioConfig(name="physical-calm"),
    "physical-sea-state-1": lambda: _sea_state(Uniform(0.05, 0.1), 0.5, "physical-sea-state-1"),
    "physical-sea-state-2": lambda: _sea_state(Uniform(0.1, 0.3), 1.2, "physical-sea-state-2",
                                               start_z=-0.4),
    "physical-gusty": lambda: replace(_physical(), name="physical-gusty",
                                      turbulence_w20=_LIGHT, mean_wind_speed=Uniform(0.0, 3.0)),
    "physical-asymmetric-drainage": lambda: replace(
        _physical(), name="physical-asymmetric-drainage",
        hole_area_front=Uniform(25e-4, 30e-4), hole_area_rear=Uniform(3e-4, 4e-4),
        fill_fraction=Uniform(0.9, 1.0), fill_split=0.0),
}
