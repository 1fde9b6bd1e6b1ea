"""The training algorithms, by name, in one place (no heavy import until one is asked for).

``train.py --algo``, the policy registry's learned policies (:mod:`baselines.registry`)
and model loading all read :data:`ALGORITHM_NAMES`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

__all__ = ["ALGORITHMS", "ALGORITHM_NAMES", "algorithm_class"]

#: Algorithm name (lower case, as in rl-baselines3-zoo) -> (package, class name):
#: stable-baselines3's PPO and SAC, sb3-contrib's TQC and CrossQ.
ALGORITHMS: dict[str, tuple[str, str]] = {
    "ppo": ("stable_baselines3", "PPO"),
    "sac": ("stable_baselines3", "SAC"),
    "tqc": ("sb3_contrib", "TQC"),
    "crossq": ("sb3_contrib", "CrossQ"),
}
#: Algorithm names, in the order they are listed.
ALGORITHM_NAMES: tuple[str, ...] = tuple(ALGORITHMS)


def algorithm_class(name: str) -> type[BaseAlgorithm]:
    """The class of algorithm ``name`` (imports its package and torch).

    Raises:
        ValueError: for an unknown name, listing the valid ones.
    """
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}; valid: {', '.join(ALGORITHM_NAMES)}")
    import importlib

    package, cls = ALGORITHMS[name]
    return getattr(importlib.import_module(package), cls)
