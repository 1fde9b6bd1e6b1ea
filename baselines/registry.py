"""The one policy registry: reference controllers, sanity floors, learned policies and
user plug-ins, all built the same way and all behind SB3's ``predict`` protocol.

``evaluate.py --policy``, ``agents/`` and the tests read :data:`POLICIES`. A name is a
registered policy or a plug-in ``"package.module:factory"``, where ``factory(model)``
takes the :class:`~baselines.common.NominalModel` and returns an object with
``predict(observation, state=None, episode_start=None, deterministic=True)``::

    python evaluate.py --policy pid my_package.my_module:make_policy

A policy registered with ``learned=True`` loads a trained model (``path``, default the
one shipped for its name). The learners register theirs themselves (importing
:mod:`agents` registers one per algorithm); this module knows nothing of them.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from baselines.common import NominalModel

__all__ = ["PolicySpec", "POLICIES", "register_policy", "policy_spec", "make_policy",
           "load_entry_point"]


def load_entry_point(entry_point: str) -> Callable[..., Any]:
    """The callable named by ``"package.module:attribute"``.

    Raises:
        ValueError: a malformed entry point, a module that does not import, or a missing
            or non-callable attribute (the message names the entry point).
    """
    module_name, sep, attr = entry_point.partition(":")
    if not sep or not module_name or not attr:
        raise ValueError(f"policy {entry_point!r} is neither registered nor a plug-in of the "
                         "form 'package.module:factory'")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # the user's module: any import error is theirs to see
        raise ValueError(f"policy plug-in {entry_point!r}: cannot import {module_name!r} "
                         f"({type(exc).__name__}: {exc})") from None
    obj: Any = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ValueError(f"policy plug-in {entry_point!r}: {module_name!r} has no "
                             f"attribute {attr!r}")
        obj = getattr(obj, part)
    if not callable(obj):
        raise ValueError(f"policy plug-in {entry_point!r} is not callable")
    return obj


@dataclass(frozen=True)
class PolicySpec:
    """How to build one policy.

    Attributes:
        name: registry name (or the plug-in entry point).
        entry_point: ``"package.module:factory"``; the factory takes the nominal model
            and the spec's ``kwargs`` (plus ``seed`` or ``path`` where it accepts them).
        kwargs: fixed keyword arguments of the factory.
        learned: the policy loads a trained model (``path``, default the shipped one).
        description: one line for ``--help`` and the docs.
    """

    name: str
    entry_point: str
    kwargs: dict[str, Any] = field(default_factory=dict)
    learned: bool = False
    description: str = ""

    def __call__(self, model: NominalModel, *, seed: int = 0,
                 path: Path | str | None = None, safe: bool = False) -> Any:
        """Build the policy for ``model``.

        Raises:
            ValueError: ``path`` for a policy that loads no model, or what the factory
                raises for bad input.
        """
        factory = load_entry_point(self.entry_point)
        kwargs = dict(self.kwargs)
        params = _parameters(factory)
        if "seed" in params:
            kwargs["seed"] = seed
        if self.learned:
            kwargs.update(path=path, name=self.name, safe=safe)
        elif path is not None:
            raise ValueError(f"policy {self.name!r} loads no trained model (got a model path "
                             f"{path})")
        if self.name != self.entry_point:  # registered: its errors are the project's own
            return factory(model, **kwargs)
        try:  # a user's plug-in: whatever it raises is a one-line error naming it
            policy = factory(model, **kwargs)
        except (Exception, SystemExit) as exc:
            said = (str(exc).splitlines() or [""])[0][:200]
            raise ValueError(f"policy plug-in {self.name!r}: {self.entry_point}(model) raised "
                             f"{type(exc).__name__}: {said}") from None
        if not callable(getattr(policy, "predict", None)):
            raise ValueError(f"policy plug-in {self.name!r} returned {type(policy).__name__}, "
                             "which has no predict(observation, state, episode_start, "
                             "deterministic)")
        return policy


def _parameters(factory: Callable[..., Any]) -> set[str]:
    try:
        return set(inspect.signature(factory).parameters)
    except (TypeError, ValueError):
        return set()


#: name -> spec of every registered policy.
POLICIES: dict[str, PolicySpec] = {}


def register_policy(name: str, entry_point: str, *, learned: bool = False,
                    description: str = "", **kwargs: Any) -> PolicySpec:
    """Register a policy (a new name only).

    Raises:
        ValueError: a name registered already, or one that looks like an entry point.
    """
    if name in POLICIES:
        raise ValueError(f"policy {name!r} is registered already")
    if ":" in name:
        raise ValueError(f"policy name {name!r} may not contain ':' (that is the plug-in form)")
    spec = PolicySpec(name, entry_point, kwargs, learned, description)
    POLICIES[name] = spec
    return spec


def policy_spec(name: str) -> PolicySpec:
    """The spec of a registered name or of a plug-in ``"package.module:factory"``.

    Raises:
        ValueError: an unknown name (listing the registered ones) or a bad plug-in.
    """
    if name in POLICIES:
        return POLICIES[name]
    if ":" not in name:
        raise ValueError(f"unknown policy {name!r}; registered: {', '.join(POLICIES)}; or a "
                         "plug-in 'package.module:factory'")
    load_entry_point(name)  # fail now, with the entry point named
    return PolicySpec(name, name)


def make_policy(name: str, model: NominalModel, *, seed: int = 0,
                path: Path | str | None = None) -> Any:
    """Build a registered policy or a plug-in (see :class:`PolicySpec`).

    Raises:
        ValueError: an unknown name, a bad plug-in, a bad model path.
    """
    return policy_spec(name)(model, seed=seed, path=path)


_DOB = "baselines.dob:make_dob"
register_policy("dob", _DOB, description="the paper's DOB robust controller")
register_policy("dob-no-observer", _DOB, use_observer=False,
                description="dob without its disturbance observer")
register_policy("dob-no-adaptation", _DOB, use_adaptation=False,
                description="dob without its adaptive law")
register_policy("dob-printed-gains", _DOB, printed_observer_gains=True,
                description="dob with the observer gains as printed in the paper")
register_policy("dob-literal-basis", _DOB, literal_basis=True,
                description="dob with the paper's literal adaptive basis")
register_policy("dob-step-reference", _DOB, reference_duration=0.0,
                description="dob with a step reference instead of the minimum-jerk one")
register_policy("dob-physical", _DOB, physical=True,
                description="the DOB redesigned for the physical mode")
register_policy("pid", "baselines.pid:PIDController", description="cascaded PID")
register_policy("l1-pid", "baselines.l1:make_l1",
                description="the PID with L1-adaptive augmentation of force and torque")
register_policy("l1-pid-physical", "baselines.l1:make_l1", physical=True,
                description="l1-pid with the gains chosen for the physical mode")
register_policy("zero", "baselines.floors:ZeroPolicy", description="all rotors off")
register_policy("random", "baselines.floors:RandomPolicy", description="uniform actions")
