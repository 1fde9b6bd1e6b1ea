"""The physics a scenario runs on: the paper's lumped model or the physical mode.

A :class:`PhysicsModel` bundles the compiled kernels of one model so that
:class:`~hauq_env.core.TakeoffSimulation` (and with it the single env, the
vector env and the SB3 adapter) runs either without a branch on the mode. A
scenario names its model (``ScenarioConfig.model``); the mode is a parameter,
not a fork.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hauq_env import dynamics, physical

__all__ = ["PhysicsModel", "PAPER", "PHYSICAL"]


@dataclass(frozen=True)
class PhysicsModel:
    """Kernels of one model (all batched over envs).

    Attributes:
        name: ``"paper"`` or ``"physical"``.
        state_dim: columns of the state (the first 13 are position, velocity,
            quaternion and body rates in every model).
        noise_dim: standard normal draws per env and control step.
        integrate: ``(t, x, forces, theta, noise, h, n_steps) -> x`` (serial).
        integrate_parallel: the same code on numba's thread pool.
        disturbance: ``(t, x, forces, theta, noise) -> (n, 6)`` true lumped
            disturbance (world force, body torque) for ``info``.
        water_mass: ``(t, x, theta) -> (n,)`` water aboard [kg].
        after_step: ``(t, x, theta, noise, dt) -> codes`` between-step updates in
            place, returning extra termination codes (0: none), or ``None``.
        sense: ``(obs, theta, noise, high)`` sensor noise on observations in place,
            or ``None`` (exact observations).
        rotor_forces: ``(x, commanded) -> (n, 4)`` forces the rotors produce now
            (the commanded ones without a motor model).
    """

    name: str
    state_dim: int
    noise_dim: int
    integrate: Callable
    integrate_parallel: Callable
    disturbance: Callable
    water_mass: Callable
    after_step: Callable | None = None
    sense: Callable | None = None
    rotor_forces: Callable = None  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.rotor_forces is None:
            object.__setattr__(self, "rotor_forces", _commanded)


def _commanded(x: np.ndarray, commanded: np.ndarray) -> np.ndarray:
    return commanded


PAPER = PhysicsModel(
    name="paper",
    state_dim=dynamics.STATE_DIM,
    noise_dim=dynamics.NOISE_DIM,
    integrate=dynamics.integrate,
    integrate_parallel=dynamics.integrate_parallel,
    disturbance=dynamics.lumped_disturbance,
    water_mass=lambda t, x, theta: dynamics.water_mass(t, theta),
)


def _physical_rotor_forces(x: np.ndarray, commanded: np.ndarray) -> np.ndarray:
    return x[:, physical.ROTORS].copy()


PHYSICAL = PhysicsModel(
    name="physical",
    state_dim=physical.STATE_DIM,
    noise_dim=physical.NOISE_DIM,
    integrate=physical.integrate,
    integrate_parallel=physical.integrate_parallel,
    disturbance=physical.lumped_disturbance,
    water_mass=physical.water_mass,
    after_step=physical.after_step,
    sense=physical.sense,
    rotor_forces=_physical_rotor_forces,
)
