"""Closed-loop decay rate of a controller's attitude loop on a minimal pitch plant.

The physical mode differs from the paper's model, for the attitude loop, by a
first-order rotor lag (20-50 ms) and by an inertia that is up to ~4x the nominal one
while the hull is submerged (added mass and the water in the bays). This module asks
the question a control designer asks first: does the loop stay stable over that
range? It flies the *actual* controller (its ``predict``, with its observer, filters
and allocation) against the smallest plant that has both effects: a rigid body
pitching about its centre of mass, ``J theta'' = tau_y(F)``, with every rotor force
following its command through ``F' = (F_cmd - F) / tau``. Nothing else acts (no
gravity torque, no water): position and velocity errors are held at zero, so the
position loop asks for hover thrust and zero tilt.

The decay rate is fitted to the envelope of ``|theta|`` after a small initial tilt,
over the stretch where it is neither saturated (an unstable loop ends in a bounded
limit cycle once the rotors hit their limits) nor at the round-off floor (float32
actions): negative means the perturbation dies out (its magnitude is the slowest
closed-loop pole, 1/s), positive means it grows.

The plant here is a test rig for the controller, not a second copy of the
simulator: the simulator's physics lives in ``hauq_env`` alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from baselines.common import Controller, NominalModel
from hauq_env.envs import task
from hauq_env.params import check_range
from hauq_env.sim.mixer import action_to_force, force_to_action, mixer_matrix

__all__ = ["pitch_decay_rate"]

#: Plant integration steps per control period.
_SUBSTEPS = 20
#: Envelope bounds of the fit: saturation ceiling [rad], floor relative to the start.
_CEILING = 0.05
_FLOOR = 1e-5


def pitch_decay_rate(
    make_controller: Callable[[NominalModel], Controller],
    model: NominalModel,
    inertia: float,
    time_constant: float,
    duration: float = 4.0,
    initial_tilt: float = 1e-4,
) -> float:
    """Exponential growth rate of a small pitch perturbation [1/s].

    Args:
        make_controller: nominal model -> controller (``predict`` protocol).
        model: the nominal model the controller is given.
        inertia: true pitch inertia of the plant [kg m^2] (> 0).
        time_constant: rotor lag of the plant tau [s] (> 0).
        duration: simulated time [s].
        initial_tilt: initial pitch [rad] (well below the 0.05 rad ceiling).

    Returns:
        The slope of ``log max|theta|`` (maxima over 0.1 s windows, from the second
        window on, while between ``1e-5 initial_tilt`` and 0.05 rad), per second:
        < 0 stable, > 0 unstable.
    """
    check_range("inertia", inertia, 0.0, 1e3, low_inclusive=False)
    check_range("time_constant", time_constant, 0.0, 1.0, low_inclusive=False)
    check_range("duration", duration, 0.0, 600.0, low_inclusive=False)
    check_range("initial_tilt", initial_tilt, 0.0, 0.5 * _CEILING, low_inclusive=False)
    controller = make_controller(model)
    dt = model.control_dt
    h = dt / _SUBSTEPS
    pitch_row = mixer_matrix(model.arm_length, model.yaw_coefficient)[2]
    hover = model.dry_mass * model.gravity / 4.0
    forces = np.full(4, hover)
    action = force_to_action(forces, model.max_rotor_force)
    theta, rate = float(initial_tilt), 0.0
    steps = round(duration / dt)
    trace = np.empty(steps)
    decay = math.exp(-h / time_constant)
    for k in range(steps):
        obs = _pitch_observation(theta, rate, action)
        action, _ = controller.predict(obs, episode_start=np.array([k == 0]))
        action = np.clip(np.asarray(action, dtype=np.float64).reshape(4), -1.0, 1.0)
        command = action_to_force(action, model.max_rotor_force)
        for _ in range(_SUBSTEPS):  # exact lag per sub-step, semi-implicit Euler
            forces = command + (forces - command) * decay
            rate += h * float(pitch_row @ forces) / inertia
            theta += h * rate
        trace[k] = abs(theta)
        if not math.isfinite(theta) or abs(theta) > 1.0:
            trace[k + 1:] = math.inf
            break
    return _envelope_slope(trace, dt, _FLOOR * initial_tilt)


def _pitch_observation(theta: float, rate: float, prev_action: np.ndarray) -> np.ndarray:
    """An observation of a pure pitch about body y at hover: zero position and
    velocity errors (float64, ``(1, OBS_DIM)``)."""
    obs = np.zeros((1, task.OBS_DIM))
    c, s = math.cos(theta), math.sin(theta)
    obs[0, task.OBS_ROTMAT] = [c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c]
    obs[0, task.OBS_RATE] = [0.0, rate, 0.0]
    obs[0, task.OBS_PREV_ACTION] = prev_action
    return obs


def _envelope_slope(trace: np.ndarray, dt: float, floor: float, window: float = 0.1
                    ) -> float:
    """Least-squares slope of log(max |theta| per window) [1/s], from the second window
    to the last of the consecutive ones inside (floor, _CEILING)."""
    per = max(1, round(window / dt))
    n = len(trace) // per
    env = trace[: n * per].reshape(n, per).max(axis=1)
    inside = (env > floor) & (env < _CEILING)
    last = 1
    while last < n and inside[last]:
        last += 1
    if last - 1 < 2:
        raise ValueError("the tilt envelope left its fitting range (1e-5 x initial_tilt to "
                         f"{_CEILING} rad) within 0.3 s; adjust initial_tilt")
    t = (np.arange(1, last) + 0.5) * per * dt
    return float(np.polyfit(t, np.log(env[1:last]), 1)[0])
