"""The disturbance protocols of an evaluation: the 1-cosine force pulse (every scenario),
the 1-cosine wind gust (physical mode) and the wind-gust test grid."""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass
from typing import Any

from hauq_env.params import check_range
from hauq_env.scenarios import PaperScenarioConfig

__all__ = ["GustProtocol", "WindGustProtocol", "GUST_PROTOCOLS", "gust_refusal",
           "GustGrid", "GUST_GRID", "DISTURBANCES_OFF"]


@dataclass(frozen=True)
class GustProtocol:
    """A 1-cosine gust pulse injected once the vehicle hovers.

    Attributes:
        amplitude: peak force [N]. direction: world frame unit vector.
        duration: [s]. start: [s] (after the climb has settled).
    """

    amplitude: float
    direction: tuple[float, float, float]
    duration: float
    start: float

    def overrides(self) -> dict[str, Any]:
        return {
            "gust_pulse_amplitude": self.amplitude,
            "gust_pulse_direction": self.direction,
            "gust_pulse_duration": self.duration,
            "gust_pulse_start": self.start,
        }


@dataclass(frozen=True)
class WindGustProtocol:
    """A 1-cosine *wind* gust (physical mode only: it acts through the air drag).

    Attributes:
        speed: peak wind speed V_m [m/s]. direction: world frame unit vector.
        duration: T_g [s]. start: [s].
        step: the step form (rises over T_g, then holds V_m) instead of the pulse.
    """

    speed: float
    direction: tuple[float, float, float]
    duration: float
    start: float
    step: bool = False

    def overrides(self) -> dict[str, Any]:
        return {
            "wind_gust_speed": self.speed,
            "wind_gust_direction": self.direction,
            "wind_gust_duration": self.duration,
            "wind_gust_start": self.start,
            "wind_gust_step": 1.0 if self.step else 0.0,
        }


#: Named gust protocols for ``evaluate.py --gust`` (``"none"`` skips the gust runs). The
#: force pulses work in every scenario; ``wind-*`` only in the physical ones (V_m and T_g
#: from the MIL-F-8785C test grid of docs/physical-mode.md).
GUST_PROTOCOLS: dict[str, GustProtocol | WindGustProtocol | None] = {
    "standard": GustProtocol(30.0, (1.0, 0.0, 0.0), 0.5, 3.0),
    "lateral-y": GustProtocol(30.0, (0.0, 1.0, 0.0), 0.5, 3.0),
    "vertical": GustProtocol(30.0, (0.0, 0.0, -1.0), 0.5, 3.0),
    "strong": GustProtocol(60.0, (1.0, 0.0, 0.0), 0.5, 3.0),
    "wind-5ms": WindGustProtocol(5.0, (1.0, 0.0, 0.0), 1.0, 3.0),
    "wind-5ms-vertical": WindGustProtocol(5.0, (0.0, 0.0, -1.0), 0.5, 3.0),
    "none": None,
}


def gust_refusal(gust: str, scenario_name: str, field_names: Collection[str]) -> str | None:
    """Why the test gust ``gust`` cannot be flown on a scenario (its name and field
    names), or ``None`` if it can."""
    protocol = GUST_PROTOCOLS[gust]
    missing = [] if protocol is None else [k for k in protocol.overrides()
                                           if k not in field_names]
    if not missing:
        return None
    return (f"gust {gust} needs scenario fields {', '.join(missing)}, which scenario "
            f"{scenario_name!r} does not have (wind gusts are for the physical-* scenarios)")


@dataclass(frozen=True)
class GustGrid:
    """The 1-cosine wind-gust test grid of docs/physical-mode.md (MIL-F-8785C
    discrete gust, step form): every peak speed x rise time x axis, one gust per run.

    Attributes:
        speeds: V_m [m/s]. durations: T_g [s].
        axes: label -> world unit vector (``z`` blows down, towards the water).
        start: gust start [s] (after the climb has settled).
        episode_steps: episode length [steps] (8 s: the slowest gust then holds its
            peak for 3 s).
    """

    speeds: tuple[float, ...] = (1.0, 3.0, 5.0)
    durations: tuple[float, ...] = (0.5, 1.0, 2.0)
    axes: tuple[tuple[str, tuple[float, float, float]], ...] = (
        ("x", (1.0, 0.0, 0.0)), ("y", (0.0, 1.0, 0.0)), ("z", (0.0, 0.0, -1.0)))
    start: float = 3.0
    episode_steps: int = 800

    def __post_init__(self) -> None:
        if not (self.speeds and self.durations and self.axes):
            raise ValueError("a GustGrid needs at least one speed, duration and axis")
        check_range("start", self.start, 0.0)
        if int(self.episode_steps) != self.episode_steps or self.episode_steps < 1:
            raise ValueError(f"episode_steps={self.episode_steps!r} is outside the allowed "
                             "range [1, inf) (an integer)")

    def cells(self) -> list[tuple[str, WindGustProtocol]]:
        """(axis label, protocol) of every cell, axis-major."""
        return [(label, WindGustProtocol(v, d, t, self.start, step=True))
                for label, d in self.axes for v in self.speeds for t in self.durations]


#: The grid ``evaluate.py --gust-grid`` runs.
GUST_GRID = GustGrid()


#: Overrides that switch the paper scenarios' disturbances off (water and drainage
#: stay); each scenario class has its own (``PaperScenarioConfig.DISTURBANCES_OFF``,
#: ``PhysicalScenarioConfig.DISTURBANCES_OFF``).
DISTURBANCES_OFF = PaperScenarioConfig.DISTURBANCES_OFF
