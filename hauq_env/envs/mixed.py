"""Training across scenarios and physics models: a vector env whose envs fly different
scenarios (:class:`HAUQTakeoffMixedVectorEnv`).

A mixture is a list of scenarios (:mod:`hauq_env.scenarios.mixtures`: ``"a+b"`` or a
registered name such as ``"both-models"``). Env ``i`` of a mixed vector env flies scenario
``i mod m`` of the ``m`` in the list, every episode, so the envs of a batch cover the
mixture evenly (give ``num_envs`` a multiple of ``m`` for equal shares). Both physics
models read the same observation (:data:`hauq_env.envs.task.OBSERVATION`, the physical
mode's with sensor noise) and the same action (rotor force commands ``[-1, 1]`` mapped onto
``[0, F_max]``), so one policy can fly all of them.

The mixed env is a composition: one :class:`~hauq_env.envs.vector.HAUQTakeoffVectorEnv`
per scenario, each stepping its own envs. Seeding, autoreset and ``info`` are the plain
vector env's: ``reset(seed=s)`` seeds env ``i`` with ``s + i``, so env ``i`` is the single
env of its scenario reset with ``seed=s + i``, bit for bit (tested), and its ``info`` rows
are that env's, with the ``_key`` masks of Gymnasium's ``SyncVectorEnv`` (a key that only
one model gives, such as a scenario parameter of one model, is masked out on the other's
rows). ``info["scenario_params"]["scenario"]`` names the scenario of every env that
reset, which with the episode's parameters replays it
(:func:`hauq_env.scenarios.overrides_from_record`, the config class of that scenario).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from hauq_env.envs.takeoff import RENDER_FPS
from hauq_env.envs.vector import HAUQTakeoffVectorEnv, check_count
from hauq_env.scenarios import mixture_of

__all__ = ["HAUQTakeoffMixedVectorEnv", "make_vector_env", "scatter_infos"]


def make_vector_env(num_envs: int, scenario: Any = "randomized", **kwargs: Any) -> VectorEnv:
    """The native vector env of ``scenario``: a :class:`HAUQTakeoffMixedVectorEnv` for a
    mixture, else a :class:`~hauq_env.envs.vector.HAUQTakeoffVectorEnv`."""
    scenarios = mixture_of(scenario)
    if scenarios is None:
        return HAUQTakeoffVectorEnv(num_envs, scenario, **kwargs)
    return HAUQTakeoffMixedVectorEnv(num_envs, scenarios, **kwargs)


class HAUQTakeoffMixedVectorEnv(VectorEnv):
    """``num_envs`` take-offs, env ``i`` flying ``scenarios[i % len(scenarios)]``.

    Args:
        num_envs: number of envs (at least one per scenario).
        scenarios: the scenarios (names or config objects), in slot order.
        **kwargs: as for :class:`~hauq_env.envs.vector.HAUQTakeoffVectorEnv` (the same
            for every scenario: ``autoreset_mode``, ``max_episode_steps``, ``history``,
            scenario field overrides, ...).

    Raises:
        ValueError: fewer envs than scenarios, or no scenario.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS,
                "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, scenarios: Sequence[Any], **kwargs: Any) -> None:
        check_count("num_envs", num_envs)
        self.scenarios = tuple(scenarios)
        m = len(self.scenarios)
        if m == 0:
            raise ValueError("scenarios=() must name at least one scenario")
        if num_envs < m:
            raise ValueError(f"num_envs={num_envs} must be at least the {m} scenarios of the "
                             "mixture (one env each)")
        self.num_envs = int(num_envs)
        #: Slot of every env: the index of its scenario.
        self.slot = np.arange(self.num_envs) % m
        self._index = [np.flatnonzero(self.slot == j) for j in range(m)]
        self.parts = [HAUQTakeoffVectorEnv(len(idx), s, **kwargs)
                      for s, idx in zip(self.scenarios, self._index, strict=True)]
        first = self.parts[0]
        for part in self.parts[1:]:
            if part.single_observation_space != first.single_observation_space:
                raise ValueError("the mixture's scenarios have different observation "
                                 "spaces (termination limits or history)")
        self.autoreset_mode = first.autoreset_mode
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self.max_episode_steps = first.max_episode_steps
        self.render_mode = first.render_mode
        self.single_observation_space = first.single_observation_space
        self.single_action_space = first.single_action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._names = [s if isinstance(s, str) else type(s).__name__ for s in self.scenarios]

    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """As :meth:`HAUQTakeoffVectorEnv.reset`: an int seeds env ``i`` with
        ``seed + i`` (its global index), a list gives one seed per env, and
        ``options={"reset_mask": mask}`` resets only those envs."""
        if seed is None or isinstance(seed, (int, np.integer)):
            super().reset(seed=None if seed is None else int(seed))
            seeds: list[int | None] = [None if seed is None else int(seed) + i
                                       for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed has {len(seeds)} entries; expected num_envs="
                                 f"{self.num_envs}")
        mask = (options or {}).get("reset_mask")
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (self.num_envs,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"`options['reset_mask']` must be a bool array of shape "
                                 f"({self.num_envs},) with a True entry, got {mask!r}")
        obs = np.zeros(self.observation_space.shape, dtype=np.float32)
        infos: list[tuple[dict[str, Any], np.ndarray]] = []
        for part, idx in zip(self.parts, self._index, strict=True):
            if mask is not None and not mask[idx].any():
                continue
            part_options = None if mask is None else {**options, "reset_mask": mask[idx]}
            o, info = part.reset(seed=[seeds[i] for i in idx], options=part_options)
            obs[idx] = o
            infos.append((info, idx))
        if mask is not None:  # the others keep their observation
            keep = ~mask
            obs[keep] = self._last_obs[keep]
        self._last_obs = obs.copy()
        return obs, self._named(scatter_infos(infos, self.num_envs))

    def step(self, actions: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        return self.advance(actions, with_info=True)

    def advance(self, actions: np.ndarray, with_info: bool = True):
        """:meth:`HAUQTakeoffVectorEnv.advance` over the parts (the SB3 adapter's fast
        path with ``with_info=False``)."""
        a = np.asarray(actions)
        if a.shape != (self.num_envs, 4):  # each part checks its rows' values
            raise ValueError(f"action has shape {a.shape}; expected ({self.num_envs}, 4) "
                             "(values in [-1, 1])")
        n = self.num_envs
        obs = np.zeros(self.observation_space.shape, dtype=np.float32)
        reward = np.zeros(n)
        term = np.zeros(n, dtype=bool)
        trunc = np.zeros(n, dtype=bool)
        final_obs = np.full(n, None, dtype=object)
        codes = np.zeros(n, dtype=np.int64)
        any_final = False
        infos: list[tuple[dict[str, Any], np.ndarray]] = []
        for part, idx in zip(self.parts, self._index, strict=True):
            o, r, t, u, extra = part.advance(a[idx], with_info=with_info)
            obs[idx], reward[idx], term[idx], trunc[idx] = o, r, t, u
            if with_info:
                infos.append((extra, idx))
            elif extra[0] is not None:
                final_obs[idx], codes[idx] = extra
                any_final = True
        self._last_obs = obs.copy()
        if not with_info:
            return obs, reward, term, trunc, ((final_obs, codes) if any_final else (None, None))
        return obs, reward, term, trunc, self._named(scatter_infos(infos, n))

    def _named(self, info: dict[str, Any]) -> dict[str, Any]:
        """``info`` with ``scenario_params["scenario"]``: the scenario name of every env
        that reset (``None`` elsewhere)."""
        params = info.get("scenario_params")
        if params is not None:
            reset = np.logical_or.reduce([v for k, v in params.items() if k.startswith("_")])
            names = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(reset):
                names[i] = self._names[self.slot[i]]
            params["scenario"], params["_scenario"] = names, reset.copy()
        return info

    def render(self) -> np.ndarray | None:
        """The view of env 0 (scenario 0's first env)."""
        if self.render_mode is None:
            gym.logger.warn("render() was called without a render_mode")
            return None
        return self.parts[0].render()

    def close(self, **kwargs: Any) -> None:
        for part in self.parts:
            part.close(**kwargs)


def scatter_infos(parts: list[tuple[dict[str, Any], np.ndarray]], n: int) -> dict[str, Any]:
    """One vector-env info of ``n`` envs from the infos of parts that each own the rows
    ``index`` (disjoint): every key's rows where its part gives them, the ``_key`` masks
    scattered likewise; rows (and masks) of a part without the key are zeros (``None``
    for objects, ``False``). Nested dicts scatter the same way.

    Raises:
        ValueError: a key whose per-env shape differs between the parts.
    """
    out: dict[str, Any] = {}
    for info, index in parts:
        _scatter(out, info, index, n)
    return out


def _scatter(out: dict[str, Any], info: dict[str, Any], index: np.ndarray, n: int) -> None:
    for key, value in info.items():
        if key.startswith("_"):
            continue
        if isinstance(value, dict):
            _scatter(out.setdefault(key, {}), value, index, n)
        else:
            value = np.asarray(value)
            if key not in out:
                empty = None if value.dtype == object else 0
                out[key] = np.full((n, *value.shape[1:]), empty, dtype=value.dtype)
            elif out[key].shape[1:] != value.shape[1:]:
                raise ValueError(f"info[{key!r}] has per-env shape {value.shape[1:]} in one "
                                 f"scenario and {out[key].shape[1:]} in another")
            out[key][index] = value
        masks = out.setdefault("_" + key, np.zeros(n, dtype=bool))
        mask = info.get("_" + key)
        if mask is not None:
            masks[index] = mask
