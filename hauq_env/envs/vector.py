"""The native vector env of ``HAUQTakeoff-v0`` (:class:`HAUQTakeoffVectorEnv`):
``num_envs`` take-offs as one batched state, the same simulation as the single env."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils.seeding import np_random
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from hauq_env.envs.info import euler_of, merge_rows, record_info, state_info, step_info
from hauq_env.envs.rendering import render_env
from hauq_env.envs.simulation import check_action, make_simulation
from hauq_env.envs.spaces import env_spaces
from hauq_env.envs.takeoff import RENDER_FPS
from hauq_env.params import MAX_EPISODE_STEPS
from hauq_env.scenarios import DistributionConfig

__all__ = ["HAUQTakeoffVectorEnv", "check_count"]


def check_count(name: str, value: Any) -> None:  # also the mixed vector env's
    """Raise unless ``value`` is a whole number >= 1 (an int, or a float that is one)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}={value!r} must be a whole number >= 1")
    if not (np.isfinite(value) and float(value).is_integer() and value >= 1):
        raise ValueError(f"{name}={value!r} is outside the allowed range [1, inf) (a whole "
                         "number)")


class HAUQTakeoffVectorEnv(VectorEnv):
    """Native vector version of :class:`HAUQTakeoffEnv`: ``num_envs`` take-offs as one
    batched state, same paper. Each env has its own generator (seeded ``seed + i``
    by ``reset(seed=seed)``) for its episode draws and noise, so env ``i`` is the
    single env reset with ``seed + i``, bit for bit.

    Infos are dicts of arrays over envs with ``_key`` masks, exactly as Gymnasium's
    ``SyncVectorEnv`` builds them from single envs with the same seeds (tested): an env
    that was (auto-)reset in the call gives its reset info (state and
    ``"scenario_params"``) and no step entries; masked-out rows are zeros (``None`` for
    objects); in ``SAME_STEP`` mode ``"final_info"`` holds only the finished envs' rows.

    Args:
        num_envs: Number of envs.
        scenario: As for :class:`HAUQTakeoffEnv`.
        max_episode_steps: Truncation length (steps).
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (Gymnasium's default: the
            step after a done returns the reset observation),
            ``AutoresetMode.SAME_STEP`` (reset at once; the final observation
            and info are in ``info["final_obs"]`` and ``info["final_info"]``) or
            ``AutoresetMode.DISABLED`` (the caller resets finished envs with
            ``reset(options={"reset_mask": mask})``; stepping one before raises
            ``ResetNeeded``; TorchRL's preferred mode).
        render_mode: ``"rgb_array"`` renders env 0.
        **kwargs: As for :class:`HAUQTakeoffEnv`.
    """

    metadata = {
        "render_modes": ["rgb_array"],
        "render_fps": RENDER_FPS,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        scenario: str | DistributionConfig = "randomized",
        *,
        max_episode_steps: int = MAX_EPISODE_STEPS,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        check_count("num_envs", num_envs)
        check_count("max_episode_steps", max_episode_steps)
        modes = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED)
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
        self.metadata = {**self.metadata, "autoreset_mode": mode}  # more after the sim
        self.autoreset_mode = mode
        self.num_envs = int(num_envs)
        self.max_episode_steps = int(max_episode_steps)
        self.render_mode = render_mode
        self.sim = make_simulation(self.num_envs, scenario, **kwargs)
        self.metadata = {**self.metadata, **self.sim.metadata}
        self.single_action_space, self.single_observation_space = env_spaces(
            self.sim.termination, self.sim.history
        )
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._needs_reset = np.zeros(self.num_envs, dtype=bool)
        self._rngs: list[np.random.Generator] | None = None
        self._obs: np.ndarray | None = None  # the last observation of every env

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | None = None,
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every env, or those of ``options["reset_mask"]``.

        Args:
            seed: an int seeds env ``i`` with ``seed + i`` (as gymnasium's
                ``SyncVectorEnv`` does, so env ``i`` replays
                ``gym.make(...).reset(seed=seed + i)``); a list gives one seed (or
                ``None``) per env; ``None`` keeps the envs' generators going (they are
                created unseeded on the first reset).
            options: ``{"reset_mask": mask}`` (bool array, shape ``(num_envs,)``, at
                least one true) resets only those envs, as Gymnasium's vector envs do:
                the other envs keep their episode, observation and generator, and the
                info has rows for the reset envs only. Other options are ignored.

        Raises:
            TypeError, ValueError: a ``reset_mask`` of the wrong type, shape or dtype,
                or with no true entry (Gymnasium's checks and messages).
        """
        mask = self._reset_mask(options)
        if mask is not None:
            return self._reset_some(seed, mask)
        seeds = self._seed_list(seed)
        if self._rngs is None or any(s_ is not None for s_ in seeds):
            old = self._rngs
            self._rngs = [
                np_random(s_)[0] if (s_ is not None or old is None) else old[i]
                for i, s_ in enumerate(seeds)
            ]
        obs = self.sim.reset(self._rngs)
        self._steps[:] = 0
        self._needs_reset[:] = False
        self._obs = obs.copy()
        all_envs = np.ones(self.num_envs, dtype=bool)
        return obs, self._merged_info([(self._reset_state_info(), all_envs)], all_envs)

    def _seed_list(self, seed: int | Sequence[int | None] | None) -> list[int | None]:
        """One seed (or ``None``) per env, as :meth:`reset` documents; an int also seeds
        the vector env's own generator, as Gymnasium's vector envs do."""
        if seed is None or isinstance(seed, (int, np.integer)):
            super().reset(seed=None if seed is None else int(seed))
            return [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"seed has {len(seeds)} entries; expected num_envs="
                             f"{self.num_envs}")
        return seeds

    def _reset_mask(self, options: dict[str, Any] | None) -> np.ndarray | None:
        if not options or "reset_mask" not in options:
            return None
        mask = options["reset_mask"]
        if not isinstance(mask, np.ndarray):
            raise TypeError(f"`options['reset_mask']` must be a numpy array, got {type(mask)}")
        if mask.shape != (self.num_envs,):
            raise ValueError(f"`options['reset_mask']` must have shape `({self.num_envs},)`, "
                             f"got {mask.shape}")
        if mask.dtype != np.bool_:
            raise TypeError(f"`options['reset_mask']` must have `dtype=np.bool_`, got "
                            f"{mask.dtype}")
        if not mask.any():
            raise ValueError("`options['reset_mask']` must contain a boolean array with at "
                             f"least one True value, got reset_mask={mask}")
        return mask.copy()

    def _reset_some(self, seed: int | Sequence[int | None] | None,
                    mask: np.ndarray) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset the envs in ``mask`` (seeds as in :meth:`reset`, used for those only)."""
        if self._rngs is None or self._obs is None:
            raise gym.error.ResetNeeded("call reset() without a reset_mask first")
        seeds = self._seed_list(seed)
        for i in np.flatnonzero(mask):
            if seeds[i] is not None:
                self._rngs[i] = np_random(seeds[i])[0]
        obs = self._restart(mask, self._obs.copy())
        self._obs = obs.copy()
        return obs, self._merged_info([(self._reset_state_info(), mask)], mask)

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
        if self.autoreset_mode == AutoresetMode.DISABLED and restart.any():
            raise gym.error.ResetNeeded(
                f"envs {np.flatnonzero(restart).tolist()} have ended; with autoreset_mode="
                "DISABLED reset them first: reset(options={'reset_mask': mask})")
        res = self.sim.step(a, self._rngs, active=~restart, disturbance=with_info)
        self._steps += 1
        terminated = res.terminated
        truncated = (self._steps >= self.max_episode_steps) & ~terminated
        reward = res.reward
        obs = res.obs
        stepped = step_info(self.sim, res) if with_info else None
        parts: list[tuple[dict[str, Any], np.ndarray]] = []
        if restart.any():
            # NEXT_STEP: envs done last step ignore this action and start anew.
            obs = self._restart(restart, obs)
            if with_info:
                parts.append((self._reset_state_info(), restart))
            reward = np.where(restart, 0.0, reward)
            terminated = terminated & ~restart
            truncated = truncated & ~restart
        done = terminated | truncated
        final: tuple[Any, Any] = (None, None)
        extra: dict[str, Any] = {}
        if self.autoreset_mode == AutoresetMode.SAME_STEP and done.any():
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(done):
                final_obs[i] = obs[i].copy()
            final = (final_obs, np.where(done, res.code, 0))
            if with_info:
                extra = {"final_obs": final_obs, "_final_obs": done.copy(),
                         "final_info": merge_rows([(stepped, done)], self.num_envs),
                         "_final_info": done.copy()}
            obs = self._restart(done, obs.copy())
            if with_info:
                parts.append((self._reset_state_info(), done))
            live = ~restart & ~done
        else:
            self._needs_reset = done
            live = ~restart
        self._obs = obs.copy()
        if not with_info:
            return obs, reward, terminated, truncated, final
        info = self._merged_info([(stepped, live), *parts], ~live)
        info.update(extra)
        return obs, reward, terminated, truncated, info

    def _restart(self, mask: np.ndarray, obs: np.ndarray) -> np.ndarray:
        """Reset the envs in ``mask`` and overwrite their rows of ``obs``."""
        new_obs = self.sim.reset(self._rngs, mask)
        obs[mask] = new_obs[mask]
        self._steps[mask] = 0
        self._needs_reset[mask] = False
        return obs

    def _reset_state_info(self) -> dict[str, Any]:
        """Batched true state of every env, for the rows of the envs just reset (chosen by
        :func:`merge_rows`)."""
        return state_info(self.sim, euler_of(self.sim.state))

    def _merged_info(self, parts: list[tuple[dict[str, Any], np.ndarray]],
                     reset: np.ndarray) -> dict[str, Any]:
        """The info of ``parts`` merged, plus ``scenario_params`` of the envs in ``reset``
        (those reset by this call; absent if none)."""
        info = merge_rows(parts, self.num_envs)
        if reset.any():
            info["scenario_params"] = record_info(self.sim, reset)
            info["_scenario_params"] = reset.copy()
        return info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode")
            return None
        return render_env(self.sim, 0)
