"""Every registered scenario by name, and building a config from a name, an object or
the fields of one (``dataclasses.asdict`` form, as an env spec's JSON holds it)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from hauq_env.params import VehicleParams
from hauq_env.scenarios.distributions import (
    DistributionConfig,
    EpisodeDraw,
    LogUniform,
    PerEnv,
    Uniform,
    UniformVector,
    UnitVector,
)
from hauq_env.scenarios.paper import PAPER_SCENARIOS, PaperScenarioConfig
from hauq_env.scenarios.physical import PHYSICAL_SCENARIOS, PhysicalScenarioConfig

__all__ = ["SCENARIOS", "CONFIG_CLASSES", "make_scenario", "config_from_fields",
           "sample_episodes", "overrides_from_record"]

#: Registered scenario names -> factories (a new scenario is one line here or in the
#: dict of its model's config module).
SCENARIOS = {**PAPER_SCENARIOS, **PHYSICAL_SCENARIOS}
#: The config class of each model.
CONFIG_CLASSES: tuple[type[DistributionConfig], ...] = (PaperScenarioConfig,
                                                        PhysicalScenarioConfig)


def make_scenario(name: str | DistributionConfig, **overrides: Any) -> DistributionConfig:
    """The named scenario (or a given config object of any model, or its fields as
    :func:`config_from_fields` reads them) with keyword overrides applied.

    Raises:
        ValueError: for an unknown name (listing the valid ones) or override.
    """
    if isinstance(name, DistributionConfig):
        base = name
    elif isinstance(name, Mapping):
        base = config_from_fields(name)
    elif isinstance(name, str) and name in SCENARIOS:
        base = SCENARIOS[name]()
    else:
        raise ValueError(
            f"unknown scenario {name!r}; valid scenarios: {', '.join(sorted(SCENARIOS))} "
            "or a scenario config object (PaperScenarioConfig, PhysicalScenarioConfig)"
        )
    return base.with_overrides(**overrides) if overrides else base


def config_from_fields(data: Mapping[str, Any]) -> DistributionConfig:
    """The config whose ``dataclasses.asdict`` is ``data`` (lists for tuples, mappings
    for distributions and the hull), so an env spec with a config object survives
    ``EnvSpec.to_json`` / ``from_json``.

    Raises:
        ValueError: ``data`` holds the fields of no config class.
    """
    keys = set(data)
    for cls in CONFIG_CLASSES:
        fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
        if keys == set(fields):
            defaults = cls()
            return cls(**{k: _value(v, getattr(defaults, k)) for k, v in data.items()})
    raise ValueError(f"scenario fields {sorted(keys)[:4]}...: not the fields of a scenario "
                     f"config ({', '.join(c.__name__ for c in CONFIG_CLASSES)})")


def _value(raw: Any, default: Any) -> Any:
    """One field's value from its ``asdict`` form (``default``: the class default, for a
    fixed dataclass such as the hull)."""
    if isinstance(raw, Mapping):
        keys = set(raw)
        if keys == {"low", "high", "kind"} and raw["kind"] == "log-uniform":
            return LogUniform(raw["low"], raw["high"])
        if keys == {"low", "high"}:
            if isinstance(raw["low"], list | tuple):
                return UniformVector(_tuple(raw["low"]), _tuple(raw["high"]))
            return Uniform(raw["low"], raw["high"])
        if keys == {"max_elevation"}:
            return UnitVector(raw["max_elevation"])
        if keys == {"values"}:
            return PerEnv(_tuple(raw["values"]))
        if dataclasses.is_dataclass(default):
            return type(default)(**{k: _value(v, getattr(default, k)) for k, v in raw.items()})
        raise ValueError(f"scenario field value {dict(raw)!r} is no distribution")
    return _tuple(raw)


def _tuple(raw: Any) -> Any:
    return tuple(_tuple(v) for v in raw) if isinstance(raw, list | tuple) else raw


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
