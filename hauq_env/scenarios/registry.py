"""Every registered scenario by name, and building a config from a name or an object."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from hauq_env.params import VehicleParams
from hauq_env.scenarios.distributions import DistributionConfig, EpisodeDraw
from hauq_env.scenarios.paper import PAPER_SCENARIOS, PaperScenarioConfig
from hauq_env.scenarios.physical import PHYSICAL_SCENARIOS

__all__ = ["SCENARIOS", "make_scenario", "sample_episodes", "overrides_from_record"]

#: Registered scenario names -> factories (a new scenario is one line here or in the
#: dict of its model's config module).
SCENARIOS = {**PAPER_SCENARIOS, **PHYSICAL_SCENARIOS}


def make_scenario(name: str | DistributionConfig, **overrides: Any) -> DistributionConfig:
    """The named scenario (or a given config object of any model) with keyword
    overrides applied.

    Raises:
        ValueError: for an unknown name (listing the valid ones) or override.
    """
    if isinstance(name, DistributionConfig):
        base = name
    elif isinstance(name, str) and name in SCENARIOS:
        base = SCENARIOS[name]()
    else:
        raise ValueError(
            f"unknown scenario {name!r}; valid scenarios: {', '.join(sorted(SCENARIOS))} "
            "or a scenario config object (PaperScenarioConfig, PhysicalScenarioConfig)"
        )
    return base.with_overrides(**overrides) if overrides else base


def sample_episodes(
    config: DistributionConfig, vehicle: VehicleParams, rngs: Sequence[np.random.Generator]
) -> EpisodeDraw:
    """Draw one episode of ``config`` for ``vehicle`` per generator.

    Episode ``i`` draws its fields in declaration order from ``rngs[i]`` alone, so
    it depends only on that generator's state: the same as a batch of one.
    """
    return config.sample(vehicle, rngs)


def overrides_from_record(record: dict[str, float],
                          config_cls: type[DistributionConfig] | None = None) -> dict[str, Any]:
    """Keyword overrides that fix every field of ``config_cls`` (default
    :class:`PaperScenarioConfig`) to one episode's record; see
    :meth:`DistributionConfig.overrides_from_record`."""
    return (config_cls or PaperScenarioConfig).overrides_from_record(record)
