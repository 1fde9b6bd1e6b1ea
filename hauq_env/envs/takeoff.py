"""The single env ``HAUQTakeoff-v0`` (:class:`HAUQTakeoffEnv`): one take-off, wrapping
the batched :class:`~hauq_env.envs.simulation.TakeoffSimulation` with ``n_envs = 1``."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from hauq_env.envs.info import euler_of, state_info, step_info
from hauq_env.envs.rendering import render_env
from hauq_env.envs.simulation import check_action, make_simulation
from hauq_env.envs.spaces import env_spaces
from hauq_env.scenarios import DistributionConfig

__all__ = ["HAUQTakeoffEnv", "RENDER_FPS"]

#: Frames per second of the rendered view (one frame per control step).
RENDER_FPS = 100


class HAUQTakeoffEnv(gym.Env[np.ndarray, np.ndarray]):
    """
    ## Description

    Water-to-air take-off of a hybrid aerial-underwater quadrotor (HAUQ): four
    rotors pull a horizontal, flooded hull out of the water from (0, 0, -0.5) m
    to a target point (0, 0, 0.5) m and hold it there, while the water drains
    (mass ``M + m0 b^t``, inertia ``J + J_Delta(t)``, arm changes
    ``L_Delta(t)``) and unknown velocity-coupling, wave, gust and noise terms
    push the vehicle. The model is the paper's eq. (3)/(12) rewritten with z up
    (see ``hauq_env.sim.paper`` and ``docs/paper-model.md``). The
    ``physical-*`` scenarios replace the lumped terms with a first-principles
    water exit (``hauq_env.sim.physical``: hull strips against the wave surface,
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

    With ``history=k`` the observation is ``Box((22 k,), float32)``: the last ``k``
    observations above side by side, oldest first (columns ``22 j`` to ``22 j + 21``
    are frame ``j``, frame ``k - 1`` the current one), zeros before the episode's
    first step; stable-baselines3's ``VecFrameStack`` layout
    (``hauq_env.envs.history``). The frames' previous actions make it a history of
    actions too.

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
      0.1 s (``"rotor_immersed"``). ``info["termination"]`` is the reason's code,
      an int (0, ``"none"``, otherwise): its name is
      ``hauq_env.TERMINATION_REASONS[code]``.
    - Truncation: 500 steps (5 s at the default 100 Hz), through the registered
      ``max_episode_steps``.

    ## Arguments

    | Parameter   | Type                      | Default      | Description                       |
    |-------------|---------------------------|--------------|-----------------------------------|
    | scenario    | str or DistributionConfig | "randomized" | `hauq_env.SCENARIOS` name, config |
    | vehicle     | VehicleParams or dict     | scenario's   | nominal vehicle                   |
    | control_dt  | float                     | 0.01         | control period [s]                |
    | physics_dt  | float                     | 0.002        | RK4 sub-step [s]                  |
    | reward      | RewardParams or dict      | defaults     | reward weights                    |
    | termination | TerminationParams or dict | defaults     | crash limits                      |
    | history     | int                       | 1            | observation frames                |
    | render_mode | str or None               | None         | "rgb_array"                       |
    | **overrides | float, (low, high), ...   |              | a scenario field                  |

    ```python
    import gymnasium as gym, hauq_env
    env = gym.make("HAUQTakeoff-v0", scenario="randomized", drain_base=(0.001, 0.1))
    ```

    ## Version History

    - v0: initial release (the paper's lumped model; the physical mode's scenarios
      added without changing the paper scenarios' dynamics beyond the 2 ms RK4
      sub-step, < 3e-8 m of trajectory difference).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS}

    def __init__(
        self,
        scenario: str | DistributionConfig = "randomized",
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
        self.metadata = {**type(self).metadata, **self.sim.metadata}
        self.action_space, self.observation_space = env_spaces(self.sim.termination,
                                                               self.sim.history)
        self._needs_reset = True

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        obs = self.sim.reset([self.np_random])
        self._needs_reset = False
        info = state_info(self.sim, euler_of(self.sim.state), 0)
        info["scenario_params"] = dict(zip(self.sim.record_names,
                                           self.sim.record_block[:, 0].tolist(), strict=True))
        return obs[0], info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._needs_reset:
            raise gym.error.ResetNeeded("call reset() before step(): the episode has ended "
                                        "(terminated) or was never started")
        a = check_action(action, None)
        res = self.sim.step(a, [self.np_random])
        self._needs_reset = bool(res.terminated[0])
        info = step_info(self.sim, res, 0)
        return res.obs[0], float(res.reward[0]), bool(res.terminated[0]), False, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn(
                'render() was called without a render_mode; use gym.make("HAUQTakeoff-v0", '
                'render_mode="rgb_array")'
            )
            return None
        return render_env(self.sim, 0)
