"""The training algorithms, by name, in one place (no heavy import until one is asked for).

``train.py --algo``, the policy registry's learned policies (:mod:`baselines.registry`)
and model loading all read :data:`ALGORITHM_NAMES`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

__all__ = ["ALGORITHM_NAMES", "algorithm_class"]

#: Algorithm names (lower case, as in rl-baselines3-zoo).
ALGORITHM_NAMES: tuple[str, ...] = ("ppo", "sac")


def algorithm_class(name: str) -> type[BaseAlgorithm]:
    """The stable-baselines3 class of algorithm ``name`` (imports SB3 and torch).

    Raises:
        ValueError: for an unknown name, listing the valid ones.
    """
    if name not in ALGORITHM_NAMES:
        raise ValueError(f"unknown algorithm {name!r}; valid: {', '.join(ALGORITHM_NAMES)}")
    import stable_baselines3

    return getattr(stable_baselines3, name.upper())
