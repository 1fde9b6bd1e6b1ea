"""Control metrics: pure functions over a recorded trajectory (the true state from
``info``, never a policy's own view).

Bands (documented in ``docs/evaluation.md``): an episode is *in band* when
``|z - z_target| <= Z_BAND_FRAC * |step|`` (2 % of the commanded climb) and the
3-D position error ``|p - p_target| <= POSITION_BAND_M`` (5 cm); it has settled
when it stays in band to the end, for at least ``MIN_DWELL_S`` (0.5 s).

Times are those of ``info["time"]`` after each step, so a trajectory of ``T``
steps has samples at ``dt, 2 dt, ..., T dt``; the start state is sample 0 of the
``position`` array passed with ``start``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "Z_BAND_FRAC",
    "POSITION_BAND_M",
    "MIN_DWELL_S",
    "HOVER_WINDOW_S",
    "Trajectory",
    "in_band",
    "settle_time",
    "rise_time",
    "overshoot_pct",
    "lateral_drift",
    "episode_metrics",
    "gust_metrics",
    "rejection_ratio",
    "hover_rms_error",
    "METRIC_UNITS",
]

Z_BAND_FRAC = 0.02
POSITION_BAND_M = 0.05
#: The final stretch inside the band must last at least this long to count as
#: settled (a pass through the band in the last instants is not settling) [s].
MIN_DWELL_S = 0.5
#: Window of "hover" for the disturbance-rejection ratio [s, s].
HOVER_WINDOW_S = (2.0, 5.0)

#: Unit of each scalar metric (for tables and files).
METRIC_UNITS = {
    "success": "-",
    "crashed": "-",
    "settle_time_s": "s",
    "rise_time_s": "s",
    "overshoot_pct": "%",
    "steady_state_error_m": "m",
    "max_lateral_drift_m": "m",
    "max_tilt_rad": "rad",
    "max_body_rate_rad_s": "rad/s",
    "rms_position_error_m": "m",
    "control_effort": "N^2 s",
    "max_rotor_saturation_frac": "-",
    "gust_peak_deviation_m": "m",
    "gust_recovery_time_s": "s",
    "gust_crashed": "-",
    "disturbance_rejection_ratio": "-",
    "observer_error_rms_x": "N m",
    "observer_error_rms_y": "N m",
    "observer_error_rms_z": "N m",
}


@dataclass
class Trajectory:
    """One recorded episode (``T`` steps).

    Attributes:
        time: ``(T,)`` [s] after each step.
        position: ``(T, 3)`` [m]. velocity: ``(T, 3)`` [m/s].
        attitude: ``(T, 3)`` roll, pitch, yaw [rad]. body_rates: ``(T, 3)`` [rad/s].
        rotor_forces: ``(T, 4)`` applied forces [N]. water_mass: ``(T,)`` [kg].
        disturbance: ``(T, 6)`` true lumped force [N] and torque [N m] of each step.
        start: ``(3,)`` initial position [m]. target: ``(3,)`` [m].
        terminated: the episode crashed. truncated: it reached the time limit.
        dt: control period [s]. max_rotor_force: F_max [N].
        disturbance_estimate: ``(T, 3)`` the policy's lumped torque estimate used
            for each step [N m], if it has one.
        attitude_command: ``(T, 3)`` the policy's attitude command [rad], if any.
        actions: ``(T, 4)`` actions.
        scenario_params: the episode's draw.
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    attitude: np.ndarray
    body_rates: np.ndarray
    rotor_forces: np.ndarray
    water_mass: np.ndarray
    disturbance: np.ndarray
    start: np.ndarray
    target: np.ndarray
    terminated: bool
    truncated: bool
    dt: float
    max_rotor_force: float
    disturbance_estimate: np.ndarray | None = None
    attitude_command: np.ndarray | None = None
    actions: np.ndarray | None = None
    scenario_params: dict[str, float] = field(default_factory=dict)


def in_band(position: np.ndarray, start: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Boolean ``(T,)``: the samples inside both bands (see the module docstring)."""
    step = abs(float(target[2] - start[2]))
    z_ok = np.abs(position[:, 2] - target[2]) <= Z_BAND_FRAC * max(step, 1e-9)
    p_ok = np.linalg.norm(position - target, axis=1) <= POSITION_BAND_M
    return z_ok & p_ok


def settle_time(time: np.ndarray, inside: np.ndarray, t_from: float = 0.0) -> float:
    """Time (after ``t_from``) of the last entry into the band with no exit to the end.

    ``nan`` if the last sample is outside the band, or the final stretch inside
    lasts less than ``MIN_DWELL_S`` (never settled). A trajectory inside from its
    first sample on settles at its first sample time.
    """
    sel = time >= t_from - 1e-12
    t, ok = time[sel], inside[sel]
    if t.size == 0 or not ok[-1]:
        return math.nan
    out = np.flatnonzero(~ok)
    first_in = 0 if out.size == 0 else out[-1] + 1
    if t[-1] - t[first_in] < MIN_DWELL_S - 1e-9:
        return math.nan
    return max(0.0, float(t[first_in] - t_from))


def _first_crossing(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time the rising ``y`` reaches ``level`` (linear interpolation)."""
    idx = np.flatnonzero(y >= level)
    if idx.size == 0:
        return math.nan
    i = idx[0]
    if i == 0:
        return float(t[0])
    y0, y1 = y[i - 1], y[i]
    return float(t[i - 1] + (level - y0) / (y1 - y0) * (t[i] - t[i - 1]))


def rise_time(time: np.ndarray, z: np.ndarray, z_start: float, z_target: float) -> float:
    """10 % -> 90 % rise time of ``z`` over the step [s]; ``nan`` if 90 % is never reached.

    ``time``/``z`` should include the start sample (``t = 0``, ``z_start``).
    """
    step = z_target - z_start
    if abs(step) < 1e-9:
        return math.nan
    y = (z - z_start) / step  # normalised: 0 at the start, 1 at the target
    t10, t90 = _first_crossing(time, y, 0.1), _first_crossing(time, y, 0.9)
    return t90 - t10


def overshoot_pct(z: np.ndarray, z_start: float, z_target: float) -> float:
    """Largest excursion beyond the target in the direction of the step, % of the step."""
    step = z_target - z_start
    if abs(step) < 1e-9:
        return math.nan
    beyond = (z - z_target) * math.copysign(1.0, step)
    return float(max(0.0, beyond.max()) / abs(step) * 100.0)


def lateral_drift(position: np.ndarray, start: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Horizontal distance from the straight start -> target path at the same height, ``(T,)``.

    The path point for a sample at height z is ``start + s (target - start)``
    with ``s = clip((z - z_start) / (z_target - z_start), 0, 1)``; for the paper's
    vertical climb this is simply ``sqrt(x^2 + y^2)``.
    """
    dz = target[2] - start[2]
    s = np.clip((position[:, 2] - start[2]) / dz, 0.0, 1.0) if abs(dz) > 1e-9 else np.ones(
        len(position))
    path = start[None, :2] + s[:, None] * (target[None, :2] - start[None, :2])
    return np.linalg.norm(position[:, :2] - path, axis=1)


def hover_rms_error(traj: Trajectory, window: tuple[float, float] = HOVER_WINDOW_S) -> float:
    """RMS of ``|p - p_target|`` over the hover window [m]; ``nan`` if it has no samples."""
    sel = (traj.time >= window[0] - 1e-9) & (traj.time <= window[1] + 1e-9)
    if not sel.any():
        return math.nan
    err = np.linalg.norm(traj.position[sel] - traj.target, axis=1)
    return float(np.sqrt(np.mean(err**2)))


def episode_metrics(traj: Trajectory) -> dict[str, float]:
    """The per-episode metrics of one trajectory (see ``METRIC_UNITS``)."""
    t0 = np.concatenate([[0.0], traj.time])
    z0 = np.concatenate([[traj.start[2]], traj.position[:, 2]])
    err = np.linalg.norm(traj.position - traj.target, axis=1)
    inside = in_band(traj.position, traj.start, traj.target)
    settle = settle_time(traj.time, inside)
    completed = traj.truncated and not traj.terminated
    last = traj.time >= traj.time[-1] - 1.0 + 1e-9
    roll, pitch = traj.attitude[:, 0], traj.attitude[:, 1]
    tilt = np.arccos(np.clip(np.cos(roll) * np.cos(pitch), -1.0, 1.0))
    f = traj.rotor_forces
    tol = 1e-6 * traj.max_rotor_force
    at_limit = (f <= tol) | (f >= traj.max_rotor_force - tol)
    out = {
        "success": float(completed and not math.isnan(settle)),
        "crashed": float(traj.terminated),
        "settle_time_s": settle if completed else math.nan,
        "rise_time_s": rise_time(t0, z0, traj.start[2], traj.target[2]),
        "overshoot_pct": overshoot_pct(z0, traj.start[2], traj.target[2]),
        "steady_state_error_m": float(err[last].mean()),
        "max_lateral_drift_m": float(lateral_drift(traj.position, traj.start, traj.target).max()),
        "max_tilt_rad": float(tilt.max()),
        "max_body_rate_rad_s": float(np.linalg.norm(traj.body_rates, axis=1).max()),
        "rms_position_error_m": float(np.sqrt(np.mean(err**2))),
        "control_effort": float(np.sum(f**2) * traj.dt),
        "max_rotor_saturation_frac": float(at_limit.mean(axis=0).max()),
    }
    if traj.disturbance_estimate is not None:
        e = traj.disturbance_estimate - traj.disturbance[:, 3:]
        for k, axis in enumerate("xyz"):
            out[f"observer_error_rms_{axis}"] = float(np.sqrt(np.mean(e[:, k] ** 2)))
    return out


def gust_metrics(with_gust: Trajectory, without: Trajectory, gust_start: float) -> dict[str, float]:
    """Peak deviation a gust pulse causes and the time back into the band.

    Args:
        with_gust: the episode with the pulse injected at ``gust_start``.
        without: the same episode (same seed, same policy) without it.
        gust_start: pulse start [s].

    Returns:
        ``gust_peak_deviation_m``: ``max |p_gust(t) - p(t)|`` for ``t >= gust_start``
        over the samples both runs have; ``gust_recovery_time_s``: from the pulse
        start to the last entry into the band with no exit to the end (``nan`` if it
        never returns, or the gust run crashed); ``gust_crashed``: the gust run crashed.
    """
    crashed = float(with_gust.terminated)
    n = min(len(with_gust.time), len(without.time))
    sel = with_gust.time[:n] >= gust_start - 1e-9
    if not sel.any():
        return {"gust_peak_deviation_m": math.nan, "gust_recovery_time_s": math.nan,
                "gust_crashed": crashed}
    dev = np.linalg.norm(with_gust.position[:n] - without.position[:n], axis=1)[sel].max()
    inside = in_band(with_gust.position, with_gust.start, with_gust.target)
    rec = settle_time(with_gust.time, inside, gust_start)
    if with_gust.terminated:
        rec = math.nan
    return {"gust_peak_deviation_m": float(dev), "gust_recovery_time_s": rec,
            "gust_crashed": crashed}


def rejection_ratio(with_dist: Trajectory, without: Trajectory) -> float:
    """Hover RMS error with the scenario's disturbances over that without (same seed)."""
    if with_dist.terminated or without.terminated:
        return math.nan
    den = hover_rms_error(without)
    return hover_rms_error(with_dist) / den if den > 0 else math.nan
