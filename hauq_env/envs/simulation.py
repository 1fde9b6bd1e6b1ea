"""The batched take-off simulation shared by the single and the vector env.

:class:`TakeoffSimulation` owns the batched state, time and episode draws and
steps them with :mod:`hauq_env.sim.paper` and :mod:`hauq_env.envs.task`. It is not a
gym class: the envs wrap it (``n_envs = 1`` for the single env) and pass their
own ``np_random`` to every call that draws, so no generator is ever cached.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from hauq_env.envs import task
from hauq_env.envs.fused import NOISE_BLOCK, action_to_force_kernel, step_kernel
from hauq_env.envs.history import FrameHistory, check_history
from hauq_env.params import (
    RewardParams,
    SimParams,
    TerminationParams,
    VehicleParams,
    params_from,
)
from hauq_env.scenarios import (
    DistributionConfig,
    PerEnv,
    UniformVector,
    make_scenario,
    sample_episodes,
)
from hauq_env.sim.jit import JIT_OPTIONS
from hauq_env.sim.state import QUAT0

__all__ = ["TakeoffSimulation", "StepResult", "check_action", "make_simulation",
           "PARALLEL_MIN_ENVS", "NOISE_BLOCK", "nominal_metadata", "scenario_metadata"]

#: Batches at least this large step on numba's thread pool (set its size with the
#: ``NUMBA_NUM_THREADS`` environment variable). Training alternates env steps and torch,
#: so the env may use both cores while torch waits.
PARALLEL_MIN_ENVS = 32


def check_action(action: np.ndarray, n_envs: int | None) -> np.ndarray:
    """Validate an action batch and clip it to ``[-1, 1]``.

    Args:
        action: ``(n_envs, 4)`` (vector env) or ``(4,)`` (``n_envs=None``).
        n_envs: Expected batch size, or ``None`` for a single action.

    Returns:
        ``(n, 4)`` float64 actions clipped to ``[-1, 1]``.

    Raises:
        TypeError: entries that are not real numbers (strings, complex, bools, objects).
        ValueError: wrong shape, or NaN/inf entries.
    """
    raw = np.asarray(action)
    if raw.dtype.kind not in "iuf":
        raise TypeError(f"action={action!r} has dtype {raw.dtype}; expected real numbers in "
                        "[-1, 1]")
    a = raw.astype(np.float64, copy=False)
    expected = (4,) if n_envs is None else (n_envs, 4)
    if a.shape != expected:
        raise ValueError(f"action has shape {a.shape}; expected {expected} (values in [-1, 1])")
    clipped = _finite_clipped(a.reshape(-1, 4))
    if clipped is None:
        raise ValueError(f"action={action!r} contains NaN or inf; allowed range [-1, 1]")
    return clipped


@njit(**JIT_OPTIONS)
def _finite_clipped(a: np.ndarray) -> np.ndarray | None:
    """``a`` clipped to ``[-1, 1]`` (a new array), or ``None`` if an entry is NaN or inf:
    ``np.isfinite`` and ``np.clip`` in one pass, without their per-call cost."""
    out = np.empty(a.shape)
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            v = a[i, j]
            if not np.isfinite(v):
                return None
            out[i, j] = -1.0 if v < -1.0 else (1.0 if v > 1.0 else v)
    return out


@njit(**JIT_OPTIONS)
def _any_noise_due(pos: np.ndarray, active: np.ndarray | None) -> bool:
    """Whether an env (an active one, if ``active`` is given) has used up its noise block."""
    for i in range(pos.shape[0]):
        if pos[i] >= NOISE_BLOCK and (active is None or active[i]):
            return True
    return False


def _check_inside(scenario: DistributionConfig, termination: TerminationParams) -> None:
    """Raise ``ValueError`` if a start or target could lie outside the allowed box."""
    for name in ("start_position", "target"):
        value = getattr(scenario, name)
        corners = ((value.low, value.high) if isinstance(value, UniformVector)
                   else value.values if isinstance(value, PerEnv) else (value,))
        for c in corners:
            if not termination.contains(np.asarray(c)):
                t = termination
                raise ValueError(
                    f"{name}={value!r} must lie inside the termination box |x|, |y| < "
                    f"{t.xy_bound:g}, {t.z_min:g} < z < {t.z_max:g}"
                )


@dataclass
class StepResult:
    """Outputs of one batched step (arrays over envs)."""

    obs: np.ndarray
    reward: np.ndarray
    terminated: np.ndarray
    terms: np.ndarray
    code: np.ndarray
    euler: np.ndarray
    forces: np.ndarray
    disturbance: np.ndarray | None


class TakeoffSimulation:
    """Batched simulation of ``n_envs`` independent take-offs.

    Args:
        n_envs: Batch size.
        scenario: The per-episode distribution.
        vehicle: Nominal vehicle parameters.
        timing: Time stepping (control and physics steps).
        reward: Reward weights.
        termination: Crash limits.
        history: Observation frames (:mod:`hauq_env.envs.history`; 1: the plain
            ``(n_envs, OBS_DIM)`` observation).
    """

    def __init__(
        self,
        n_envs: int,
        scenario: DistributionConfig,
        vehicle: VehicleParams,
        timing: SimParams,
        reward: RewardParams,
        termination: TerminationParams,
        history: int = 1,
    ) -> None:
        scenario.check_vehicle(vehicle)
        self.history = check_history(history)
        self._frames = (FrameHistory(n_envs, self.history, task.OBS_DIM)
                        if self.history > 1 else None)
        self.model = scenario.model
        self.n_envs = n_envs
        self.scenario = scenario
        self.vehicle = vehicle
        self.timing = timing
        #: What the envs publish in their ``metadata`` (:func:`nominal_metadata`).
        self.metadata = nominal_metadata(vehicle, timing)
        self.reward_params = reward
        self.termination = termination
        self._reward_w = task.reward_vector(reward)
        self._limits = task.limit_vector(termination)
        self._obs_high = task.observation_high(termination)
        _check_inside(scenario, termination)
        self._n_sub = timing.n_substeps
        self._h = timing.control_dt / self._n_sub
        # Same code either way (bit-for-bit equal); threads pay off for large batches.
        model = self.model
        self._step = step_kernel(model, parallel=n_envs >= PARALLEL_MIN_ENVS)
        self.state = np.zeros((n_envs, model.state_dim))
        self.state[:, QUAT0] = 1.0
        self.time = np.zeros(n_envs)
        self.theta = np.zeros((n_envs, 0))
        self.target = np.zeros((n_envs, 3))
        self.prev_action = np.zeros((n_envs, 4))
        #: Names of the episode record's entries (the scenario's drawn parameters).
        self.record_names: tuple[str, ...] = ()
        #: ``(len(record_names), n_envs)`` every env's record, one row per name.
        self.record_block = np.zeros((0, n_envs))
        self._noise = np.zeros((n_envs, NOISE_BLOCK, model.noise_dim))
        self._noise_pos = np.zeros(n_envs, dtype=np.int64)

    def __getstate__(self) -> dict[str, Any]:
        # The fused step is compiled code: numba pickles a kernel by value, and an unpickled
        # one compiles afresh, past numba's on-disk cache (about 20 CPU s for the paper
        # model's serial step); it is taken from the model instead. (A checkpoint's resume
        # state pickles the training env.)
        state = self.__dict__.copy()
        del state["_step"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._step = step_kernel(self.model, parallel=self.n_envs >= PARALLEL_MIN_ENVS)

    def reset(
        self, rngs: Sequence[np.random.Generator], mask: np.ndarray | None = None
    ) -> np.ndarray:
        """Draw new episodes for the envs in ``mask`` (all if ``None``).

        Env ``i`` draws only from ``rngs[i]`` (the env's own generator, passed at every
        call): first its episode (:func:`~hauq_env.scenarios.sample_episodes`), then
        its first block of noise. Env ``i`` of a batch therefore gets exactly what a
        single env with the same generator state gets.

        Returns:
            ``(n_envs, history * OBS_DIM)`` float32 observations of all envs (the rows
            outside ``mask`` are not the envs' observations when ``history`` is 1).
        """
        idx = np.arange(self.n_envs) if mask is None else np.flatnonzero(mask)
        if idx.size == 0:
            if self._frames is not None:
                return self._frames.frames.copy()
            return task.observe(self.state, self.target, self.prev_action)
        config = self.scenario if mask is None else self.scenario.for_envs(idx)
        draw = sample_episodes(config, self.vehicle, [rngs[i] for i in idx])
        if self.theta.shape[1] != draw.theta.shape[1]:
            self.theta = np.zeros((self.n_envs, draw.theta.shape[1]))
        self.state[idx] = draw.state
        self.theta[idx] = draw.theta
        self.target[idx] = draw.target
        self.time[idx] = 0.0
        self.prev_action[idx] = 0.0
        if not self.record_names:
            self.record_names = tuple(draw.record)
            self.record_block = np.zeros((len(self.record_names), self.n_envs))
        self.record_block[:, idx] = [draw.record[k] for k in self.record_names]
        for i in idx:
            self._refill_noise(i, rngs[i])
        obs = task.observe(self.state, self.target, self.prev_action)
        if self.model.noisy_observation:
            # A reset observation's sensor noise is the first row of the env's fresh block
            # (only the reset rows: the others keep their blocks; exact rows are discarded).
            sensed = obs[idx]
            self.model.sense(sensed, self.theta[idx], self._noise[idx, 0], self._obs_high)
            obs[idx] = sensed
            self._noise_pos[idx] = 1
        if self._frames is None:
            return obs
        reset = np.zeros(self.n_envs, dtype=bool)
        reset[idx] = True
        return self._frames.reset(obs, reset)

    def _refill_noise(self, i: int, rng: np.random.Generator) -> None:
        self._noise[i] = rng.standard_normal((NOISE_BLOCK, self.model.noise_dim))
        self._noise_pos[i] = 0

    def forces_from_action(self, action: np.ndarray) -> np.ndarray:
        """Affine map of clipped actions ``[-1, 1]`` to rotor forces ``[0, F_max]`` [N]."""
        return action_to_force_kernel(action, self.vehicle.max_rotor_force)

    def step(self, action: np.ndarray, rngs: Sequence[np.random.Generator],
             active: np.ndarray | None = None, disturbance: bool = True) -> StepResult:
        """Advance all envs by one control period.

        The noise of a step is the next row of the env's noise block (standard normal
        draws, held over the step); a used-up block is refilled from ``rngs[i]``, so
        each env draws ``NOISE_BLOCK`` steps of noise at once (one generator call per
        64 steps instead of one per step; same values either way per env).

        Args:
            action: ``(n_envs, 4)`` actions, already validated and clipped.
            rngs: the envs' generators.
            active: envs whose step counts (default all); the others (about to be reset,
                their step discarded) draw nothing, so their generators stay in step
                with a single env's.
            disturbance: compute the true lumped disturbance (for ``info``); without it
                ``StepResult.disturbance`` is ``None``.
        """
        if _any_noise_due(self._noise_pos, active):  # one step in 64
            due = self._noise_pos >= NOISE_BLOCK
            if active is not None:
                due &= active
            for i in np.flatnonzero(due):
                self._refill_noise(i, rngs[i])
        time, new, obs, reward, terms, code, euler, forces, dist = self._step(
            self.time, self.state, action, self.theta, self._noise, self._noise_pos, self._h,
            self._n_sub, self.timing.control_dt, self.vehicle.max_rotor_force, self.target,
            self.prev_action, self._reward_w, self._limits, self._obs_high, disturbance)
        self.state = new
        self.time = time
        self.prev_action = action
        if self._frames is not None:
            obs = self._frames.push(obs)
        return StepResult(obs, reward, code != 0, terms, code, euler, forces,
                          dist if disturbance else None)

    def water_mass(self) -> np.ndarray:
        """Water aboard now, ``(n_envs,)`` [kg]."""
        return self.model.water_mass(self.time, self.state, self.theta)

    def rotor_forces(self, commanded: np.ndarray) -> np.ndarray:
        """Forces the rotors produce now, ``(n_envs, 4)`` [N] (with the motor lag
        of the physical mode; the commanded ones otherwise)."""
        return self.model.rotor_forces(self.state, commanded)


def nominal_metadata(vehicle: VehicleParams, timing: SimParams) -> dict[str, Any]:
    """What an env publishes in its ``metadata`` for the tools that fly it (controllers'
    nominal models, rollouts' metrics): the nominal ``vehicle`` (:class:`VehicleParams`,
    not the episode's draw), the control period ``control_dt`` [s] and ``max_rotor_force``
    [N], the force of a rotor command of 1."""
    return {"vehicle": vehicle, "control_dt": timing.control_dt,
            "max_rotor_force": vehicle.max_rotor_force}


def scenario_metadata(scenario: str | DistributionConfig) -> dict[str, Any]:
    """:func:`nominal_metadata` of an env made with ``scenario`` and otherwise default
    arguments, without building it."""
    return nominal_metadata(make_scenario(scenario).default_vehicle(), SimParams())


def make_simulation(
    n_envs: int,
    scenario: str | DistributionConfig = "randomized",
    *,
    vehicle: VehicleParams | dict | None = None,
    control_dt: float = SimParams.control_dt,
    physics_dt: float = SimParams.physics_dt,
    reward: RewardParams | dict | None = None,
    termination: TerminationParams | dict | None = None,
    history: int = 1,
    **scenario_overrides: Any,
) -> TakeoffSimulation:
    """Build the batched simulation from the env's keyword arguments.

    Without a ``vehicle`` the scenario's own nominal vehicle is used (the paper's;
    the physical mode's has g = 9.81 and a realistic yaw coefficient).
    """
    config = make_scenario(scenario, **scenario_overrides)
    return TakeoffSimulation(
        n_envs,
        config,
        config.default_vehicle() if vehicle is None else params_from(VehicleParams, vehicle,
                                                                      "vehicle"),
        SimParams(control_dt=control_dt, physics_dt=physics_dt),
        params_from(RewardParams, reward, "reward"),
        params_from(TerminationParams, termination, "termination"),
        history,
    )
