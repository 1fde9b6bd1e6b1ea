"""The interface every physics model implements.

:class:`~hauq_env.envs.simulation.TakeoffSimulation` (and with it the single env, the
vector env and the SB3 adapter) runs any :class:`PhysicsModel` without a branch on
which one it is. A scenario config names its model (its ``model`` property). The
interface holds what the simulation calls: the per-env kernels of its compiled control
step (:class:`StepKernels`), the reset observation's sensor noise and the readouts
``info`` reports. A model module also exports the batched kernels those loop bodies come
from (``integrate``, ``lumped_disturbance``), which its tests and benchmarks call
directly.

All arrays are batched over envs (leading axis ``n``).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

__all__ = ["PhysicsModel", "StepKernels"]


@dataclass(frozen=True)
class StepKernels:
    """A model's per-env kernels (numba, inlined), from which the env compiles its whole
    control step as one kernel (:mod:`hauq_env.envs.fused`). Each is the loop body of
    the batched member of :class:`PhysicsModel` it names, so both give the same bits.

    Attributes:
        advance_into: ``(t, x, forces, th, nz, h, n_steps, st, r, wr, sc)``, the control
            step's preparation and its ``n_steps`` RK4 sub-steps of one env in place
            (``st``: (5, state_dim), ``r``: (3, 3), ``wr``: (4,), ``sc``:
            ``(scratch_dim,)`` scratch).
        disturbance_into: ``(t, x, forces, th, nz, r, wr, sc, dx, out)``, the true lumped
            disturbance (6,) at ``(t, x)`` into ``out`` (``dx``: (state_dim,) scratch).
        after_step_into: ``(t, x, th, nz, dt, r) -> int``, the between-step update in place
            and the termination code it raises (0: none).
        sense_into: ``(obs, th, nz, high, rm)``, sensor noise on one observation (clipped
            to ``[-high, high]``) in place (``rm``: (3, 3) scratch).
        scratch_dim: length of ``sc``.
    """

    advance_into: Callable
    disturbance_into: Callable
    after_step_into: Callable
    sense_into: Callable
    scratch_dim: int


class PhysicsModel(ABC):
    """Kernels of one model.

    Class attributes:
        name: registry name (``"paper"``, ``"physical"``).
        state_dim: columns of the state; the first 13 are
            :data:`hauq_env.sim.state.RIGID_BODY` in every model.
        noise_dim: standard normal draws per env and control step.
        noisy_observation: whether :meth:`sense` adds sensor noise (the reset
            observation then uses the first row of the env's fresh noise block).
        global_name: the instance's name in its module (instances pickle by reference).
        step_kernels: the per-env kernels of a fused control step.
    """

    name: ClassVar[str]
    state_dim: ClassVar[int]
    noise_dim: ClassVar[int]
    noisy_observation: ClassVar[bool]
    global_name: ClassVar[str]
    step_kernels: ClassVar[StepKernels]

    @abstractmethod
    def water_mass(self, t: np.ndarray, x: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """``(n,)`` water aboard [kg]."""

    @abstractmethod
    def sense(self, obs: np.ndarray, theta: np.ndarray, noise: np.ndarray,
              high: np.ndarray) -> None:
        """Sensor noise on ``(n, OBS_DIM)`` observations in place (clipped to
        ``[-high, high]``); a no-op for a model with exact observations."""

    @abstractmethod
    def rotor_forces(self, x: np.ndarray, commanded: np.ndarray) -> np.ndarray:
        """``(n, 4)`` forces the rotors produce now [N]."""

    def __reduce__(self) -> str:
        return self.global_name

    def __repr__(self) -> str:
        return f"<PhysicsModel {self.name!r}>"
