"""Scenarios: what is drawn for each episode, and how.

- :mod:`~hauq_env.scenarios.distributions`: fixed values and distributions, validation,
  overrides, per-env draws, replay records (shared by every model's configs);
- :mod:`~hauq_env.scenarios.paper`: :class:`PaperScenarioConfig` (the paper model) and the
  ``paper``, ``randomized``, ``nominal`` and ``uneven-drainage`` scenarios;
- :mod:`~hauq_env.scenarios.physical`: :class:`PhysicalScenarioConfig` and the
  ``physical-*`` scenarios;
- :mod:`~hauq_env.scenarios.registry`: :data:`SCENARIOS` and :func:`make_scenario`;
- :mod:`~hauq_env.scenarios.mixtures`: mixtures of scenarios (:data:`SCENARIO_MIXES`).
"""

from hauq_env.scenarios.distributions import (
    DistributionConfig,
    EpisodeDraw,
    LogUniform,
    PerEnv,
    Uniform,
    UniformVector,
    UnitVector,
    overrides_from_data,
    vector_suffixes,
)
from hauq_env.scenarios.mixtures import (
    SCENARIO_MIXES,
    make_scenarios,
    mixture_of,
    scenario_names,
)
from hauq_env.scenarios.paper import PAPER_VELOCITY_COUPLING, PaperScenarioConfig
from hauq_env.scenarios.physical import PHYSICAL_VEHICLE, PhysicalScenarioConfig
from hauq_env.scenarios.registry import (
    SCENARIOS,
    make_scenario,
    overrides_from_record,
    sample_episodes,
)

__all__ = [
    "SCENARIO_MIXES",
    "make_scenarios",
    "mixture_of",
    "scenario_names",
    "Uniform",
    "LogUniform",
    "UniformVector",
    "UnitVector",
    "PerEnv",
    "DistributionConfig",
    "EpisodeDraw",
    "PaperScenarioConfig",
    "PhysicalScenarioConfig",
    "PHYSICAL_VEHICLE",
    "PAPER_VELOCITY_COUPLING",
    "SCENARIOS",
    "make_scenario",
    "sample_episodes",
    "overrides_from_record",
    "overrides_from_data",
    "vector_suffixes",
]
