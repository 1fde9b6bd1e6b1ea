"""stable-baselines3 ``VecEnv`` over the project's native vector env: one batched env,
no Python loop over copies.

SB3's conventions are kept exactly (see ``DummyVecEnv``): ``reset()`` returns only
observations; ``step_wait()`` returns ``dones = terminated | truncated``, resets a
finished env at once and puts its last observation in
``info["terminal_observation"]`` and ``info["TimeLimit.truncated"]`` (true for a
time-limit end that was not also a crash). ``seed(s)`` seeds env ``i`` with
``s + i`` at the next reset, as ``DummyVecEnv`` does, and the native vector env
seeds its envs the same way, so both give the same episodes for the same seeds.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from hauq_env import MAX_EPISODE_STEPS
from hauq_env.envs.mixed import make_vector_env

__all__ = ["SB3VecEnvAdapter"]


class SB3VecEnvAdapter(VecEnv):
    """SB3 ``VecEnv`` of ``num_envs`` take-offs.

    Args:
        num_envs: number of envs.
        max_episode_steps: time limit (steps); the registered MAX_EPISODE_STEPS by default.
        **env_kwargs: arguments of ``HAUQTakeoffVectorEnv`` (scenario, overrides, ...); a
            mixture of scenarios (``scenario="randomized+physical"``) makes the mixed
            vector env (:mod:`hauq_env.envs.mixed`).
    """

    def __init__(self, num_envs: int, max_episode_steps: int = MAX_EPISODE_STEPS,
                 **env_kwargs: Any) -> None:
        self.venv = make_vector_env(num_envs, max_episode_steps=max_episode_steps,
                                    autoreset_mode=AutoresetMode.SAME_STEP, **env_kwargs)
        super().__init__(num_envs, self.venv.single_observation_space,
                         self.venv.single_action_space)
        self._seed: int | None = None
        self._actions: np.ndarray | None = None
        self.render_mode = self.venv.render_mode

    def reset(self) -> np.ndarray:
        obs, _ = self.venv.reset(seed=self._seed)
        self._seed = None
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions).reshape(self.num_envs, -1)

    def step_wait(self):
        # The fast path: no per-step info dicts, only what SB3 reads.
        obs, rew, term, trunc, (final_obs, codes) = self.venv.advance(self._actions,
                                                                       with_info=False)
        dones = term | trunc
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = final_obs[i]
            infos[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
            if codes[i]:
                infos[i]["termination"] = int(codes[i])  # a code of TERMINATION_REASONS
        return obs, rew.astype(np.float32), dones, infos

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        self._seed = seed
        return [None if seed is None else seed + i for i in range(self.num_envs)]

    def close(self) -> None:
        self.venv.close()

    def render(self, mode: str | None = None) -> np.ndarray | None:
        return self.venv.render()

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [self.venv.render()]

    # One batched env: attributes are shared by all indices.
    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.venv, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None,
                   **method_kwargs) -> list[Any]:
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
