"""The training algorithms, by name, in one place (no heavy import until one is asked for).

``train.py --algo``, the policy registry's learned policies (:mod:`baselines.registry`),
the sweep and model loading all read :data:`ALGORITHMS`.

Two backends learn here: PyTorch (stable-baselines3 and sb3-contrib, the ``train`` extra)
and JAX (sbx, stable-baselines3's algorithms in JAX with the same API, the ``jax`` extra).
The same algorithm on the two backends has two names, the JAX one ending in ``_jax``
(``sac`` and ``sac_jax``), so that a run folder, a model folder and a sweep's table say
which learner made them.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

__all__ = ["Algorithm", "ALGORITHMS", "ALGORITHM_NAMES", "BACKENDS", "algorithm_class",
           "backend_of", "JAX_ENV", "load_model"]


@dataclass(frozen=True)
class Algorithm:
    """One row of the table.

    Attributes:
        package: the module that holds the class (``stable_baselines3``, ``sb3_contrib``,
            ``sbx``).
        class_name: the algorithm class in it.
        backend: ``"torch"`` or ``"jax"``.
        extra: the install extra that brings the package (:mod:`hauq_env.extras`).
        off_policy: whether it learns from a replay buffer.
    """

    package: str
    class_name: str
    backend: str
    extra: str
    off_policy: bool


#: Algorithm name (lower case, as in rl-baselines3-zoo) -> its row.
ALGORITHMS: dict[str, Algorithm] = {
    "ppo": Algorithm("stable_baselines3", "PPO", "torch", "train", False),
    "sac": Algorithm("stable_baselines3", "SAC", "torch", "train", True),
    "tqc": Algorithm("sb3_contrib", "TQC", "torch", "train", True),
    "crossq": Algorithm("sb3_contrib", "CrossQ", "torch", "train", True),
    "sac_jax": Algorithm("sbx", "SAC", "jax", "jax", True),
    "tqc_jax": Algorithm("sbx", "TQC", "jax", "jax", True),
    "crossq_jax": Algorithm("sbx", "CrossQ", "jax", "jax", True),
}
#: Algorithm names, in the order they are listed.
ALGORITHM_NAMES: tuple[str, ...] = tuple(ALGORITHMS)
#: Backend -> what it is, for messages.
BACKENDS: dict[str, str] = {"torch": "PyTorch (stable-baselines3 / sb3-contrib)",
                            "jax": "JAX (sbx)"}

#: What the JAX backend is given before it starts, unless the environment sets it: the CPU
#: platform only (no probing for accelerators). Its threads are XLA's: the XLA thread flags
#: do not bound them (a wide CrossQ critic still keeps two cores busy), and the one bound
#: that works, CPU affinity, is the user's (``taskset``; benchmarks/jax_threads.py and
#: docs/performance.md have what it buys and costs).
JAX_ENV: dict[str, str] = {"JAX_PLATFORMS": "cpu"}


def backend_of(name: str) -> str:
    """The backend of algorithm ``name`` (``"torch"`` or ``"jax"``).

    Raises:
        ValueError: for an unknown name, listing the valid ones.
    """
    return _row(name).backend


def _row(name: str) -> Algorithm:
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}; valid: {', '.join(ALGORITHM_NAMES)}")
    return ALGORITHMS[name]


def configure_jax() -> None:
    """Set :data:`JAX_ENV` in the environment where it is not set (before JAX starts)."""
    for key, value in JAX_ENV.items():
        os.environ.setdefault(key, value)


def algorithm_class(name: str) -> type[BaseAlgorithm]:
    """The class of algorithm ``name`` (imports its package, and torch or JAX).

    Raises:
        ValueError: for an unknown name, listing the valid ones.
        hauq_env.extras.MissingExtraError: its extra is not installed.
    """
    import importlib

    from hauq_env.extras import require

    row = _row(name)
    if row.backend == "jax":
        configure_jax()
    require(row.extra, f"the algorithm {name!r}")
    return getattr(importlib.import_module(row.package), row.class_name)


def load_model(algo_cls: type[BaseAlgorithm], path: Path | str, **kwargs: Any) -> BaseAlgorithm:
    """``algo_cls.load(path, **kwargs)``, without stable-baselines3's false warning that a
    saved model's n-step returns are ignored, and with an sbx model's modules the policy's
    own (:func:`relink_policy_modules`).

    A model saved with ``n_steps > 1`` keeps its ``NStepReplayBuffer`` class and the
    buffer's ``n_steps`` and ``gamma`` in ``replay_buffer_kwargs``; loading restores both,
    and ``_setup_model`` (SB3 2.9) then warns, because the class is set, that ``n_steps`` is
    ignored, though the loaded model's buffer returns ``n_steps``-step targets.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=UserWarning,
                                message=r"`n_steps=\d+` is ignored because a custom "
                                        r"`replay_buffer_class` \(`NStepReplayBuffer`\)")
        model = algo_cls.load(path, **kwargs)
    relink_policy_modules(model)
    return model


def relink_policy_modules(model: Any) -> None:
    """Make a loaded sbx model's ``actor`` / ``qf`` / ``vf`` the policy's own again.

    sbx sets them to ``model.policy.actor`` etc. when it builds a model, but ``save``
    stores each attribute on its own, so after ``load`` they are copies: the learner's
    ``self.actor.reset_noise()`` (gSDE's noise draw at every rollout start) then renews the
    noise key of a copy of the policy, and the loaded policy would explore with one fixed
    noise key for the rest of the run. A torch (SB3) model rebuilds them from the policy
    and is left as it is.
    """
    policy = getattr(model, "policy", None)
    if policy is None or not hasattr(model, "key"):  # not sbx
        return
    for name in ("actor", "qf", "vf"):
        if hasattr(model, name) and hasattr(policy, name):
            setattr(model, name, getattr(policy, name))
