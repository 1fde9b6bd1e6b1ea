"""Mixtures of scenarios (for training across scenarios and both physics models): a list
of registered scenarios, named by one string joined with ``+`` (``"randomized+physical"``)
or by a registered name of :data:`SCENARIO_MIXES` (``"both-models"``,
``"all-scenarios"``). The env side is :mod:`hauq_env.envs.mixed`."""

from __future__ import annotations

from typing import Any

from hauq_env.scenarios.distributions import DistributionConfig
from hauq_env.scenarios.registry import SCENARIOS, make_scenario

__all__ = ["SCENARIO_MIXES", "mixture_of", "make_scenarios", "scenario_names"]

#: Registered mixtures: name -> the scenarios, in slot order.
SCENARIO_MIXES: dict[str, tuple[str, ...]] = {
    # one scenario of each model, each randomised over its own parameters
    "both-models": ("randomized", "physical"),
    # every registered scenario, in the registry's order (the standard sweep's test set)
    "all-scenarios": tuple(SCENARIOS),
}


def mixture_of(scenario: Any) -> tuple[str, ...] | None:
    """The scenarios a mixture names (``"a+b"`` or a :data:`SCENARIO_MIXES` name), or
    ``None`` for anything else (a single scenario's name or a config).

    Raises:
        ValueError: a ``+``-joined name with an unknown or repeated part.
    """
    if not isinstance(scenario, str):
        return None
    if scenario in SCENARIO_MIXES:
        return SCENARIO_MIXES[scenario]
    if "+" not in scenario:
        return None
    parts = tuple(p.strip() for p in scenario.split("+"))
    unknown = [p for p in parts if p not in SCENARIOS]
    if unknown:
        raise ValueError(f"scenario={scenario!r}: {unknown[0]!r} is not a scenario; a "
                         f"mixture joins names of {', '.join(sorted(SCENARIOS))} with '+'")
    if len(set(parts)) != len(parts):
        raise ValueError(f"scenario={scenario!r} names a scenario twice")
    return parts


def make_scenarios(scenario: Any, **overrides: Any) -> tuple[DistributionConfig, ...]:
    """The configs of a scenario or mixture, each with ``overrides`` (one config for a
    single scenario).

    Raises:
        ValueError: an unknown scenario, or an override one of them refuses.
    """
    names = mixture_of(scenario)
    if names is None:
        return (make_scenario(scenario, **overrides),)
    return tuple(make_scenario(name, **overrides) for name in names)


def scenario_names() -> list[str]:
    """Every registered scenario and mixture name (what a command line accepts)."""
    return sorted(SCENARIOS) + sorted(SCENARIO_MIXES)
