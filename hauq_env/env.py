"""Gymnasium envs: ``HAUQTakeoff-v0``, single (:class:`HAUQTakeoffEnv`) and native
vector (:class:`HAUQTakeoffVectorEnv`). Both wrap the same batched
:class:`hauq_env.core.TakeoffSimulation`."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils.seeding import np_random
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from hauq_env import dynamics, task
from hauq_env.core import StepResult, TakeoffSimulation, check_action
from hauq_env.params import RewardParams, SimParams, TerminationParams, VehicleParams
from hauq_env.rendering import render_side_view
from hauq_env.rotations import euler_from_quat, quat_to_rotmat
from hauq_env.scenarios import ScenarioConfig, make_scenario

__all__ = ["HAUQTakeoffEnv", "HAUQTakeoffVectorEnv", "make_simulation"]

_RENDER_FPS = 100


def _as(cls, value):
    if value is None:
        return cls()
    if isinstance(value, cls):
        return value
    if isinstance(value, dict):
        return cls(**value)
    raise ValueError(f"expected {cls.__name__}, a dict of its fields or None; got {value!r}")


def make_simulation(
    n_envs: int,
    scenario: str | ScenarioConfig = "randomized",
    *,
    vehicle: VehicleParams | dict | None = None,
    control_dt: float = SimParams.control_dt,
    physics_dt: float = SimParams.physics_dt,
    reward: RewardParams | dict | None = None,
    termination: TerminationParams | dict | None = None,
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
        config.default_vehicle() if vehicle is None else _as(VehicleParams, vehicle),
        SimParams(control_dt=control_dt, physics_dt=physics_dt),
        _as(RewardParams, reward),
        _as(TerminationParams, termination),
    )


def _spaces(term: TerminationParams) -> tuple[spaces.Box, spaces.Box]:
    """Action and observation spaces (bounds: :func:`hauq_env.task.observation_high`)."""
    act = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
    high = task.observation_high(term)
    return act, spaces.Box(-high, high, dtype=np.float32)


def _state_info(sim: TakeoffSimulation, euler: np.ndarray) -> dict[str, np.ndarray]:
    """Batched true-state info (for logging and scoring; policies never read it)."""
    x = sim.state
    return {
        "time": sim.time.copy(),
        "position": x[:, dynamics.POS].copy(),
        "velocity": x[:, dynamics.VEL].copy(),
        "attitude": euler,
        "body_rates": x[:, dynamics.RATE].copy(),
        "water_mass": sim.water_mass(),
    }


def _step_info(sim: TakeoffSimulation, res: StepResult) -> dict[str, Any]:
    info: dict[str, Any] = _state_info(sim, res.euler)
    info["rotor_forces"] = sim.rotor_forces(res.forces)
    info["disturbance"] = res.disturbance
    info["reward_terms"] = {k: res.terms[:, j] for j, k in enumerate(task.REWARD_TERMS)}
    reasons = np.array(task.TERMINATION_REASONS, dtype=object)
    info["termination"] = reasons[res.code]
    return info


class HAUQTakeoffEnv(gym.Env[np.ndarray, np.ndarray]):
    """
    ## Description

    Water-to-air take-off of a hybrid aerial-underwater quadrotor (HAUQ): four
    rotors pull a horizontal, flooded hull out of the water from (0, 0, -0.5) m
    to a target point (0, 0, 0.5) m and hold it there, while the water drains
    (mass ``M + m0 b^t``, inertia ``J + J_Delta(t)``, arm changes
    ``L_Delta(t)``) and unknown velocity-coupling, wave, gust and noise terms
    push the vehicle. The model is the paper's eq. (3)/(12) rewritten with z up
    (see ``hauq_env.dynamics`` and the README's deviations table). The
    ``physical-*`` scenarios replace the lumped terms with a first-principles
    water exit (``hauq_env.physical``: hull strips against the wave surface,
    Torricelli-drained bays, added mass, drag, waves, Dryden gusts, rotor lag,
    sensor noise on the observation).

    ## Action Space

    ``Box(-1, 1, (4,), float32)``: one command per rotor, mapped affinely to a
    rotor force ``F_i = (a_i + 1) F_max / 2`` in ``[0, F_max]`` (``F_max =
    44.1 N`` by default, so ``a = 0`` is hover with 2 kg of water aboard).
    Rotors sit at body (x, y) = (-l, -l), (-l, +l), (+l, +l), (+l, -l).
    Finite values outside [-1, 1] are clipped; NaN/inf or a wrong shape raise
    ``ValueError``.

    ## Observation Space

    ``Box((22,), float32)``, SI units, everything a vehicle with a position
    and attitude estimate measures (bounds for the default ``TerminationParams``:
    twice the termination limits):

    | Num   | Observation                                   | Min  | Max | Unit  |
    |-------|-----------------------------------------------|------|-----|-------|
    | 0-1   | position error p - p_target (world x, y)      | -12  | 12  | m     |
    | 2     | position error p - p_target (world z)         | -12  | 12  | m     |
    | 3-5   | velocity (world x, y, z)                      | -40  | 40  | m/s   |
    | 6-14  | rotation matrix body->world, row-major        | -1   | 1   | -     |
    | 15-17 | body rates p, q, r (body frame)               | -60  | 60  | rad/s |
    | 18-21 | previous (clipped) action                     | -1   | 1   | -     |

    Only the observation of a terminating (crash) step is clipped to these
    bounds (in the physical mode, also a noisy one); ``info`` always carries the
    true state.

    ## Rewards

    Dense and bounded per step (defaults of ``RewardParams``), with ``d`` the
    distance to the target [m]; the terms are in ``info["reward_terms"]``:

    | Term          | Value                                   | Range      |
    |---------------|-----------------------------------------|------------|
    | position      | ``exp(-2.5 d)``                         | (0, 1]     |
    | precision     | ``0.5 exp(-20 d)``                      | (0, 0.5]   |
    | alive         | ``0.2`` (0 on the crash step)           | {0, 0.2}   |
    | tilt          | ``-0.1 min(tilt / max_tilt, 1)``        | [-0.1, 0]  |
    | rate          | ``-0.1 min(|omega|^2 / 5^2, 1)``        | [-0.1, 0]  |
    | action_change | ``-0.1 |a - a_prev|^2 / 16``             | [-0.1, 0]  |
    | crash         | ``-10`` on the terminating step         | {-10, 0}   |

    ## Starting State

    Drawn by the scenario at every ``reset`` from ``self.np_random``: start
    position (paper: (0, 0, -0.5) m), attitude (paper: level), zero velocity and
    rates, and the episode's model parameters (``info["scenario_params"]``).

    ## Episode End

    - Termination: tilt above ``max_tilt`` (1 rad, ``"tilt"``), |x| or |y|
      above ``xy_bound`` (3 m) or z above ``z_max`` (4 m) (``"out_of_bounds"``),
      z below ``z_min`` (-2 m, ``"too_deep"``), speed above ``max_speed``
      (20 m/s) or body rate above ``max_body_rate`` (30 rad/s) (``"overspeed"``),
      or a non-finite state (``"non_finite"``; the last finite state is
      reported); in the physical mode also a rotor under the water for more than
      0.1 s (``"rotor_immersed"``). The reason is in ``info["termination"]``
      (``None`` otherwise).
    - Truncation: 500 steps (5 s at the default 100 Hz), through the registered
      ``max_episode_steps``.

    ## Arguments

    | Parameter   | Type                          | Default      | Description              |
    |-------------|-------------------------------|--------------|--------------------------|
    | scenario    | str or ScenarioConfig         | "randomized" | see `hauq_env.SCENARIOS` |
    | vehicle     | VehicleParams or dict         | paper values | nominal vehicle          |
    | control_dt  | float                         | 0.01         | control period [s]       |
    | physics_dt  | float                         | 0.002        | RK4 sub-step [s]         |
    | reward      | RewardParams or dict          | defaults     | reward weights           |
    | termination | TerminationParams or dict     | defaults     | crash limits             |
    | render_mode | str or None                   | None         | "rgb_array"              |
    | **overrides | float, (low, high), ...       |              | any ScenarioConfig field |

    ```python
    import gymnasium as gym, hauq_env
    env = gym.make("HAUQTakeoff-v0", scenario="randomized", drain_base=(0.001, 0.1))
    ```

    ## Version History

    - v0: initial release (the paper's lumped model; the physical mode's scenarios
      added without changing the paper scenarios' dynamics beyond the 2 ms RK4
      sub-step, < 3e-8 m of trajectory difference).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": _RENDER_FPS}

    def __init__(
        self,
        scenario: str | ScenarioConfig = "randomized",
        *,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode={render_mode!r} is not supported; valid: "
                f"{self.metadata['render_modes'] + [None]}"
            )
        self.render_mode = render_mode
        self.sim = make_simulation(1, scenario, **kwargs)
        self.action_space, self.observation_space = _spaces(self.sim.termination)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        obs = self.sim.reset([self.np_random])
        info = self._state_info(_euler_of(self.sim.state)[0])
        info["scenario_params"] = {k: float(v[0]) for k, v in self.sim.record.items()}
        return obs[0], info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = check_action(action, None)
        res = self.sim.step(a, [self.np_random])
        info = self._state_info(res.euler[0])
        info["rotor_forces"] = self.sim.rotor_forces(res.forces)[0]
        info["disturbance"] = res.disturbance[0]
        info["reward_terms"] = dict(zip(task.REWARD_TERMS, res.terms[0].tolist(), strict=True))
        info["termination"] = task.TERMINATION_REASONS[res.code[0]]
        return res.obs[0], float(res.reward[0]), bool(res.terminated[0]), False, info

    def _state_info(self, euler: np.ndarray) -> dict[str, Any]:
        """True state for logging and scoring (the scalar form of ``_state_info``)."""
        x = self.sim.state[0]
        return {
            "time": float(self.sim.time[0]),
            "position": x[dynamics.POS].copy(),
            "velocity": x[dynamics.VEL].copy(),
            "attitude": euler,
            "body_rates": x[dynamics.RATE].copy(),
            "water_mass": float(self.sim.water_mass()[0]),
        }

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                'render() was called without a render_mode; use gym.make("HAUQTakeoff-v0", '
                'render_mode="rgb_array")'
            )
            return None
        return _frame(self.sim, 0)


def _euler_of(state: np.ndarray) -> np.ndarray:
    return euler_from_quat(state[:, dynamics.QUAT])


def _frame(sim: TakeoffSimulation, i: int) -> np.ndarray:
    x = sim.state[i : i + 1]
    rot = quat_to_rotmat(x[:, dynamics.QUAT])[0]
    max_w = sim.vehicle.max_water_mass
    frac = float(sim.water_mass()[i] / max_w) if max_w > 0 else 0.0
    return render_side_view(
        x[0, dynamics.POS], rot, sim.target[i], sim.vehicle.arm_length, frac
    )


class HAUQTakeoffVectorEnv(VectorEnv):
    """Native vector version of :class:`HAUQTakeoffEnv`: ``num_envs`` take-offs as one
    batched state, same dynamics. Each env has its own generator (seeded ``seed + i``
    by ``reset(seed=seed)``) for its episode draws and noise, so env ``i`` is the
    single env reset with ``seed + i``, bit for bit.

    Infos are dicts of arrays over envs (with ``_key`` masks, Gymnasium's
    convention); ``"scenario_params"`` appears for the envs that were (auto-)
    reset in that call.

    Args:
        num_envs: Number of envs.
        scenario: As for :class:`HAUQTakeoffEnv`.
        max_episode_steps: Truncation length (steps).
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (Gymnasium's default: the
            step after a done returns the reset observation) or
            ``AutoresetMode.SAME_STEP`` (reset at once; the final observation
            and info are in ``info["final_obs"]`` and ``info["final_info"]``).
        render_mode: ``"rgb_array"`` renders env 0.
        **kwargs: As for :class:`HAUQTakeoffEnv`.
    """

    metadata = {
        "render_modes": ["rgb_array"],
        "render_fps": _RENDER_FPS,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        scenario: str | ScenarioConfig = "randomized",
        *,
        max_episode_steps: int = 500,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        if int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs={num_envs!r} is outside the allowed range [1, inf)")
        if int(max_episode_steps) != max_episode_steps or max_episode_steps < 1:
            raise ValueError(
                f"max_episode_steps={max_episode_steps!r} is outside the allowed range [1, inf)"
            )
        modes = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            mode = None
        if mode not in modes:
            raise ValueError(
                f"autoreset_mode={autoreset_mode!r} is not supported; valid: "
                f"{[m.value for m in modes]}"
            )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode={render_mode!r} is not supported; valid: "
                f"{self.metadata['render_modes'] + [None]}"
            )
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.autoreset_mode = mode
        self.num_envs = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        self.sim = make_simulation(self.num_envs, scenario, **kwargs)
        self.single_action_space, self.single_observation_space = _spaces(
            self.sim.termination
        )
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        self._rngs: list[np.random.Generator] | None = None

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every env.

        Args:
            seed: an int seeds env ``i`` with ``seed + i`` (as gymnasium's
                ``SyncVectorEnv`` does, so env ``i`` replays
                ``gym.make(...).reset(seed=seed + i)``); a list gives one seed (or
                ``None``) per env; ``None`` keeps the envs' generators going (they are
                created unseeded on the first reset).
            options: unused.
        """
        if seed is None or isinstance(seed, (int, np.integer)):
            super().reset(seed=None if seed is None else int(seed))
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed has {len(seeds)} entries; expected num_envs="
                                 f"{self.num_envs}")
        if self._rngs is None or any(s_ is not None for s_ in seeds):
            old = self._rngs
            self._rngs = [
                np_random(s_)[0] if (s_ is not None or old is None) else old[i]
                for i, s_ in enumerate(seeds)
            ]
        obs = self.sim.reset(self._rngs)
        self._steps[:] = 0
        self._needs_reset[:] = False
        info = _state_info(self.sim, _euler_of(self.sim.state))
        all_envs = np.ones(self.num_envs, dtype=bool)
        _mask_all(info, all_envs)
        info["scenario_params"] = _masked_record(self.sim, all_envs)
        info["_scenario_params"] = all_envs.copy()
        return obs, info

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.advance(actions, with_info=True)
        return obs, reward, terminated, truncated, info

    def advance(self, actions: np.ndarray, with_info: bool = True):
        """:meth:`step`, optionally without building the info dicts.

        With ``with_info=False`` (the SB3 adapter's fast path) the fifth element is
        ``(final_obs, final_codes)``: for the envs that ended this step (SAME_STEP mode)
        their last observation and termination code, else ``(None, None)``.
        """
        if self._rngs is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        a = check_action(actions, self.num_envs)
        restart = self._needs_reset.copy()
        res = self.sim.step(a, self._rngs, active=~restart, disturbance=with_info)
        self._steps += 1
        terminated = res.terminated
        truncated = (self._steps >= self.max_episode_steps) & ~terminated
        reward = res.reward
        obs = res.obs
        info = _step_info(self.sim, res) if with_info else None
        if restart.any():
            # NEXT_STEP: envs done last step ignore this action and start anew.
            obs = self._restart(restart, obs, info)
            reward = np.where(restart, 0.0, reward)
            terminated = terminated & ~restart
            truncated = truncated & ~restart
        done = terminated | truncated
        final: tuple[Any, Any] = (None, None)
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(done):
                final_obs[i] = obs[i].copy()
            final = (final_obs, np.where(done, res.code, 0))
            if info is not None:
                final_info = {k: dict(v) if isinstance(v, dict) else v for k, v in info.items()}
                _mask_all(final_info, done)
                info["final_obs"], info["_final_obs"] = final_obs, done.copy()
                info["final_info"], info["_final_info"] = final_info, done.copy()
            obs = self._restart(done, obs.copy(), info)
        else:
            self._needs_reset = done
        if info is None:
            return obs, reward, terminated, truncated, final
        _mask_all(info, np.ones(self.num_envs, dtype=bool))
        return obs, reward, terminated, truncated, info

    def _restart(self, mask: np.ndarray, obs: np.ndarray,
                 info: dict[str, Any] | None) -> np.ndarray:
        """Reset the envs in ``mask`` and overwrite their rows of ``obs`` and ``info``."""
        new_obs = self.sim.reset(self._rngs, mask)
        obs[mask] = new_obs[mask]
        self._steps[mask] = 0
        self._needs_reset[mask] = False
        if info is None:
            return obs
        fresh = _state_info(self.sim, _euler_of(self.sim.state))
        for k, v in fresh.items():
            info[k] = info[k].copy()
            info[k][mask] = v[mask]
        for k in _STEP_ONLY_KEYS:
            info["_" + k] = ~mask
        info["scenario_params"] = _masked_record(self.sim, mask)
        info["_scenario_params"] = mask.copy()
        return obs

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode")
            return None
        return _frame(self.sim, 0)


#: Info keys that describe a step taken, absent for envs that were just reset.
_STEP_ONLY_KEYS = ("rotor_forces", "disturbance", "reward_terms", "termination")


def _masked_record(sim: TakeoffSimulation, mask: np.ndarray) -> dict[str, np.ndarray]:
    rec = {k: np.where(mask, v, 0.0) for k, v in sim.record.items()}
    for k in list(rec):
        rec["_" + k] = mask.copy()
    return rec


def _mask_all(info: dict[str, Any], mask: np.ndarray) -> None:
    """Add Gymnasium's ``_key`` masks for every key that has none yet."""
    for k in [k for k in info if not k.startswith("_")]:
        if "_" + k not in info:
            info["_" + k] = mask.copy()
        if isinstance(info[k], dict) and k not in ("final_info",):
            _mask_all(info[k], mask)
