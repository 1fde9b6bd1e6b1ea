"""The learned policies in the policy registry (:mod:`baselines.registry`), one per
algorithm of :data:`agents.algorithms.ALGORITHMS`.

Importing :mod:`agents` registers them; this module imports neither torch nor
stable-baselines3 (a registry listing, ``evaluate.py --help`` and the sweep's suite checks
need none), and building one asks for its algorithm's extra (``train`` or ``jax``) first
(:func:`hauq_env.extras.require`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from agents.algorithms import ALGORITHM_NAMES, ALGORITHMS
from baselines.registry import POLICIES, register_policy
from hauq_env.extras import require

__all__ = ["make_learned", "register_learned_policies"]


def make_learned(model: Any = None, *, algo: str, path: Path | str | None = None,
                 name: str | None = None, safe: bool = False, extra: str = "train") -> Any:
    """The registry's factory of learned policies (see :func:`agents.policy.load_learned`).

    Raises:
        hauq_env.extras.MissingExtraError: the algorithm's extra (``extra``: ``train``, or
            ``jax`` for the JAX learners) is not installed.
        ValueError: as :func:`agents.policy.load_learned`.
    """
    require(extra, f"the learned policy {name or algo!r}")
    from agents.policy import load_learned

    return load_learned(model, algo=algo, path=path, name=name, safe=safe)


def register_learned_policies() -> None:
    """Register one learned policy per algorithm (a no-op for those registered already)."""
    for algo in ALGORITHM_NAMES:
        if algo not in POLICIES:
            register_policy(algo, "agents.registration:make_learned", learned=True,
                            algo=algo, extra=ALGORITHMS[algo].extra,
                            description=f"a trained {ALGORITHMS[algo].label} model (default "
                                        f"models/{algo}/)")



register_learned_policies()
