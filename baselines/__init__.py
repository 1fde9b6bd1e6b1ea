"""Reference controllers and the policy registry.

Every policy follows stable-baselines3's protocol
``predict(observation, state=None, episode_start=None, deterministic=True) ->
(action, state)`` and sees only the env's observation and the nominal model.

Registry (:data:`POLICIES`): ``dob`` (the paper's controller), its ablations and
paper-literal variants, ``dob-physical`` (its redesign for the physical mode), ``pid``
(cascaded PID), ``zero`` (all rotors off) and ``random`` (uniform actions), the last two
as sanity floors.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from baselines.common import Controller, NominalModel
from baselines.dob import PHYSICAL_DOB_GAINS, DOBController, DOBGains
from baselines.pid import PIDController, PIDGains

__all__ = [
    "POLICIES",
    "make_policy",
    "ZeroPolicy",
    "RandomPolicy",
    "NominalModel",
    "Controller",
    "DOBController",
    "DOBGains",
    "PIDController",
    "PIDGains",
]


class ZeroPolicy:
    """All rotors off (action -1): the vehicle sinks. A sanity floor."""

    def __init__(self, model: NominalModel) -> None:
        self.model = model

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        shape = (4,) if obs.ndim == 1 else (obs.shape[0], 4)
        return np.full(shape, -1.0, dtype=np.float32), state


class RandomPolicy:
    """Uniform random actions in [-1, 1] from its own seeded generator. A sanity floor."""

    def __init__(self, model: NominalModel, seed: int = 0) -> None:
        self.model = model
        self._seed = seed
        self.reset()

    def reset(self) -> None:
        self._rng = np.random.default_rng(self._seed)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        shape = (4,) if obs.ndim == 1 else (obs.shape[0], 4)
        return self._rng.uniform(-1.0, 1.0, size=shape).astype(np.float32), state


def _dob(**changes: Any) -> Callable[..., DOBController]:
    return lambda model, **_: DOBController(model, DOBGains(**changes))


#: name -> factory(model, seed=...) of every registered policy.
POLICIES: dict[str, Callable[..., Any]] = {
    "dob": _dob(),
    "dob-no-observer": _dob(use_observer=False),
    "dob-no-adaptation": _dob(use_adaptation=False),
    "dob-printed-gains": _dob(printed_observer_gains=True),
    "dob-literal-basis": _dob(literal_basis=True),
    "dob-step-reference": _dob(reference_duration=0.0),
    "dob-physical": lambda model, **_: DOBController(model, PHYSICAL_DOB_GAINS),
    "pid": lambda model, **_: PIDController(model),
    "zero": lambda model, **_: ZeroPolicy(model),
    "random": lambda model, seed=0, **_: RandomPolicy(model, seed),
}


def make_policy(name: str, model: NominalModel, *, seed: int = 0) -> Any:
    """Build a registered policy.

    Raises:
        ValueError: for an unknown name, listing the registered ones.
    """
    if name not in POLICIES:
        raise ValueError(f"unknown policy {name!r}; registered: {', '.join(POLICIES)}")
    return POLICIES[name](model, seed=seed)
