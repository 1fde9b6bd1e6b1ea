"""The physical model's named layouts: state, parameter vector, noise and scratch.

One declaration each; the kernels of every module of the physical mode take their column
constants from here, and the scenario sampler writes the parameter vector by name.
"""

from __future__ import annotations

from hauq_env.sim.layout import Layout
from hauq_env.sim.physical.waves import (
    ELEVATION_COLUMNS,
    EXPANSION_COLUMNS,
    MAX_COMPONENTS,
    WAVE_COLUMNS,
)
from hauq_env.sim.state import RIGID_BODY

__all__ = ["STATE", "STATE_DIM", "BAYS", "ROTORS", "TURBULENCE", "IMMERSION_TIMER", "PARAMS",
           "PARAM_SLICES", "PARAM_DIM", "NOISE", "NOISE_DIM", "SENSOR_NOISE", "SCRATCH",
           "SCRATCH_DIM", "MAX_STRIPS", "MAX_LINEARIZED_STRIPS", "WAVE_POINTS", "LINEARIZED_WAVES"]

#: State: the rigid body's 13 columns first (as in the paper model), then the bays' water
#: volumes (front +x, rear) [m^3], the actual rotor forces after the motor lag [N], the
#: Dryden turbulence (u along the mean wind, v, w up) [m/s] and the time a rotor has been
#: under the surface without a break [s].
STATE = RIGID_BODY.extend(("bays", 2), ("rotors", 4), ("turbulence", 3),
                          ("immersion_timer", 1))
STATE_DIM = STATE.size
BAYS, ROTORS, TURBULENCE, IMMERSION_TIMER = (
    STATE[k] for k in ("bays", "rotors", "turbulence", "immersion_timer"))

#: Per-env parameter vector ``theta``.
PARAMS = Layout(
    ("dry_mass", 1), ("gravity", 1), ("arm_length", 1), ("yaw_coefficient", 1),
    ("nominal_yaw_coefficient", 1), ("inertia", 9),
    ("water_density", 1), ("solid_scale", 1),
    ("radius", 1), ("length", 1), ("n_strips", 1), ("axis_depth", 1), ("rotor_height", 1),
    ("bay_radius", 1), ("bay_length", 1), ("bay_center", 1),
    ("cross_drag", 1), ("axial_drag", 1), ("cross_added_mass", 1), ("axial_added_mass", 1),
    ("linear_damping", 1), ("angular_damping", 1), ("air_drag_area", 1), ("air_density", 1),
    ("discharge_coefficient", 1), ("hole_area", 2), ("drain_smoothing", 1),
    ("motor_tau_up", 1), ("motor_tau_down", 1), ("immersion_band", 1), ("water_effect", 1),
    ("rotor_radius", 1), ("max_immersion_time", 1), ("min_section_cos", 1),
    ("added_mass_rate", 1),
    ("mean_wind", 2), ("wind_axis", 2), ("turbulence_sigma", 3), ("turbulence_length", 3),
    ("wind_gust_speed", 1), ("wind_gust_direction", 3), ("wind_gust_start", 1),
    ("wind_gust_duration", 1), ("wind_gust_step", 1),
    ("gust_pulse_amplitude", 1), ("gust_pulse_direction", 3), ("gust_pulse_start", 1),
    ("gust_pulse_duration", 1),
    ("sensor_std", 4),
    ("crest_bound", 1), ("n_waves", 1), ("waves", MAX_COMPONENTS * WAVE_COLUMNS),
    ("linearized_waves", 1),
)
PARAM_SLICES: dict[str, slice] = PARAMS.slices
PARAM_DIM = PARAMS.size

#: Standard normal draws per env and control step: Dryden (3), then sensor noise on
#: position, velocity, attitude and body rates (3 each).
NOISE = Layout(("dryden", 3), ("position", 3), ("velocity", 3), ("attitude", 3),
               ("body_rates", 3))
NOISE_DIM = NOISE.size
SENSOR_NOISE = slice(NOISE.offset("position"), NOISE_DIM)

#: Hulls with more strips evaluate the waves in full at every RK4 stage.
MAX_LINEARIZED_STRIPS = 64
#: Single points whose wave elevation the derivative needs: the two bays, the four rotors.
WAVE_POINTS = 6

#: The waves linearised over one control step (:mod:`~hauq_env.sim.physical.wave_cache`):
#: the mode (0: full evaluation at every stage, 1: linearised), whether the strips' and
#: each point's record is taken in this step (0/1), and the records.
LINEARIZED_WAVES = Layout(("mode", 1), ("strips_recorded", 1), ("points_recorded", WAVE_POINTS),
                          ("strips", EXPANSION_COLUMNS * MAX_LINEARIZED_STRIPS),
                          ("points", ELEVATION_COLUMNS * WAVE_POINTS))

#: Most strips of a hull (``HullParams.n_strips``).
MAX_STRIPS = 256

#: Scratch row of the derivative (one row of the RK4 kernel's scratch): the added-mass
#: matrix (6 x 6), the augmented system (6 x 7), the wave kinematics at each strip
#: (7 each), the mass properties (15), nu' (6), M_A nu_r (6), the body wrench
#: accumulator (6), the wave phase recurrence (4 per component) and the linearised waves.
SCRATCH = Layout(("added_mass", 36), ("augmented", 42), ("wave", 7), ("mass_properties", 15),
                 ("nu_dot", 6), ("added_momentum", 6), ("phases", 4 * MAX_COMPONENTS),
                 ("wrench", 6), ("strip_waves", 7 * MAX_STRIPS),
                 ("linearized_waves", LINEARIZED_WAVES.size))
SCRATCH_DIM = SCRATCH.size
