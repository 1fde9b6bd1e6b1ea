"""Every physics model by name."""

from __future__ import annotations

from hauq_env.sim.model import PhysicsModel
from hauq_env.sim.paper import PAPER
from hauq_env.sim.physical import PHYSICAL

__all__ = ["MODELS", "get_model"]

#: name -> model instance.
MODELS: dict[str, PhysicsModel] = {m.name: m for m in (PAPER, PHYSICAL)}


def get_model(name: str) -> PhysicsModel:
    """The registered model ``name``.

    Raises:
        ValueError: for an unknown name, listing the registered ones.
    """
    if name not in MODELS:
        raise ValueError(f"unknown physics model {name!r}; registered: {', '.join(MODELS)}")
    return MODELS[name]
