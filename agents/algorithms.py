"""The training algorithms, by name, in one place (no heavy import until one is asked for).

``train.py --algo``, the policy registry's learned policies (:mod:`baselines.registry`),
the sweep, the tuning studies and model loading all read :data:`ALGORITHMS`.

Each row holds its learning backend (:mod:`agents.backends`: PyTorch with stable-baselines3
and sb3-contrib, or JAX with sbx). The same algorithm on the two backends has two names
(``sac`` and ``sac_jax``), so that a run folder, a model folder and a sweep's table say
which learner made them; each row names its twin on the other backend.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from agents.backends import JAX, TORCH, Backend

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm

__all__ = ["Algorithm", "ALGORITHMS", "ALGORITHM_NAMES", "algorithm_class", "backend_of",
           "load_model", "torch_twin", "twin_on"]


@dataclass(frozen=True)
class Algorithm:
    """One row of the table.

    Attributes:
        package: the module that holds the class (``stable_baselines3``, ``sb3_contrib``,
            ``sbx``).
        class_name: the algorithm class in it.
        backend: the learning backend (:mod:`agents.backends`).
        off_policy: whether it learns from a replay buffer.
        twin: the same algorithm's name on the other backend (``None``: it has none).
    """

    package: str
    class_name: str
    backend: Backend
    off_policy: bool
    twin: str | None = None

    @property
    def extra(self) -> str:
        """The install extra that brings the package (:mod:`hauq_env.extras`)."""
        return self.backend.extra

    @property
    def label(self) -> str:
        """``SAC``, or ``SAC (JAX)`` on a backend with a tag."""
        tag = self.backend.tag
        return self.class_name + (f" ({tag})" if tag else "")


#: Algorithm name (lower case, as in rl-baselines3-zoo) -> its row.
ALGORITHMS: dict[str, Algorithm] = {
    "ppo": Algorithm("stable_baselines3", "PPO", TORCH, False),
    "sac": Algorithm("stable_baselines3", "SAC", TORCH, True, twin="sac_jax"),
    "tqc": Algorithm("sb3_contrib", "TQC", TORCH, True, twin="tqc_jax"),
    "crossq": Algorithm("sb3_contrib", "CrossQ", TORCH, True, twin="crossq_jax"),
    "sac_jax": Algorithm("sbx", "SAC", JAX, True, twin="sac"),
    "tqc_jax": Algorithm("sbx", "TQC", JAX, True, twin="tqc"),
    "crossq_jax": Algorithm("sbx", "CrossQ", JAX, True, twin="crossq"),
}
#: Algorithm names, in the order they are listed.
ALGORITHM_NAMES: tuple[str, ...] = tuple(ALGORITHMS)


def _row(name: str) -> Algorithm:
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}; valid: {', '.join(ALGORITHM_NAMES)}")
    return ALGORITHMS[name]


def backend_of(name: str) -> Backend:
    """The backend of algorithm ``name``.

    Raises:
        ValueError: for an unknown name, listing the valid ones.
    """
    return _row(name).backend


def twin_on(name: str, backend: Backend) -> str | None:
    """The name of ``name``'s algorithm on ``backend`` (itself on its own backend;
    ``None`` where it has no twin there)."""
    row = _row(name)
    if row.backend is backend:
        return name
    return row.twin if row.twin is not None and ALGORITHMS[row.twin].backend is backend \
        else None


def torch_twin(name: str, hyper: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """The PyTorch twin of the JAX learner ``name`` and ``hyper`` in its terms
    (:meth:`agents.backends.JaxBackend.torch_twin_hyperparams`).

    Raises:
        ValueError: ``name`` is no JAX learner with a PyTorch twin, or ``hyper`` has an
            option with no PyTorch form.
    """
    twin = twin_on(name, TORCH)
    if _row(name).backend is not JAX or twin is None:
        raise ValueError(f"{name} is not a JAX learner with a PyTorch twin")
    return twin, JAX.torch_twin_hyperparams(name, twin, hyper)


def algorithm_class(name: str) -> type[BaseAlgorithm]:
    """The class of algorithm ``name`` (imports its package, and torch or JAX).

    Raises:
        ValueError: for an unknown name, listing the valid ones.
        hauq_env.extras.MissingExtraError: its extra is not installed.
    """
    import importlib

    from hauq_env.extras import require

    row = _row(name)
    row.backend.prepare()
    require(row.extra, f"the algorithm {name!r}")
    return getattr(importlib.import_module(row.package), row.class_name)


def load_model(name: str, path: Path | str, **kwargs: Any) -> BaseAlgorithm:
    """Algorithm ``name``'s ``load(path, **kwargs)``, made whole by its backend
    (:meth:`agents.backends.Backend.after_load`), without stable-baselines3's false warning
    that a saved model's n-step returns are ignored.

    A model saved with ``n_steps > 1`` keeps its ``NStepReplayBuffer`` class and the
    buffer's ``n_steps`` and ``gamma`` in ``replay_buffer_kwargs``; loading restores both,
    and ``_setup_model`` (SB3 2.9) then warns, because the class is set, that ``n_steps`` is
    ignored, though the loaded model's buffer returns ``n_steps``-step targets.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=UserWarning,
                                message=r"`n_steps=\d+` is ignored because a custom "
                                        r"`replay_buffer_class` \(`NStepReplayBuffer`\)")
        model = algorithm_class(name).load(path, **kwargs)
    backend_of(name).after_load(model)
    return model
