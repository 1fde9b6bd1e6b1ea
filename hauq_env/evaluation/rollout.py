"""Seeded rollouts of a policy, batched over episodes, recorded as trajectories.

Episode ``i`` of a rollout is ``reset(seed=seeds[i])`` of its own env. The policy is
called once per step on the batch of all episodes (``predict(obs (n, 22),
episode_start=...)``) and the outputs of episodes that have ended are dropped.

Two engines fly the same episodes:

- :func:`run_episodes_vector` (the fast one): one native vector env of ``n`` envs
  (``HAUQTakeoffVectorEnv``), env ``i`` seeded ``seeds[i]``; an env whose episode ended
  goes on with a new episode that is not recorded.
- :func:`run_episodes`: ``n`` single envs from ``make_env(i)``; an ended episode keeps
  feeding its last observation.

Env ``i`` of the vector env is the single env with the same seed, bit for bit, and the
policy's row ``i`` depends only on row ``i`` of its input, so both give the same
trajectories (tested through ``evaluate.py``: equal ``episodes.csv`` bytes for
controllers, a learned policy and a policy that crashes).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from hauq_env.evaluation.metrics import Trajectory
from hauq_env.params import MAX_EPISODE_STEPS

__all__ = ["Policy", "PolicyError", "run_episodes", "run_episodes_vector", "checked_actions"]


class Policy(Protocol):
    """stable-baselines3's prediction protocol (``reset``/``diagnostics`` optional)."""

    def predict(self, observation: np.ndarray, state: Any = None,
                episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]: ...


def run_episodes(
    policy: Policy,
    make_env: Callable[[int], gym.Env],
    seeds: Sequence[int],
    on_episode_end: Callable[[], None] | None = None,
) -> list[Trajectory]:
    """Run one episode per seed, the policy batched over all of them.

    Args:
        policy: anything with SB3's ``predict``; ``reset()`` and ``diagnostics()``
            are used when present.
        make_env: episode index -> env (its kwargs may depend on the episode).
        seeds: reset seed of each episode.
        on_episode_end: called once per finished episode (progress bars).

    Returns:
        One :class:`~hauq_env.evaluation.metrics.Trajectory` per seed, in order.
    """
    envs = [make_env(i) for i in range(len(seeds))]
    first = [env.reset(seed=int(s)) for env, s in zip(envs, seeds, strict=True)]
    _reset(policy)
    records, flags = _fly(policy, envs, np.stack([o for o, _ in first]), on_episode_end)
    out = [_trajectory(env, rec, info0, flag)
           for env, rec, (_, info0), flag in zip(envs, records, first, flags, strict=True)]
    for env in envs:
        env.close()
    return out


#: ``info`` entries recorded per step.
_STEP_KEYS = ("time", "position", "velocity", "attitude", "body_rates", "rotor_forces",
              "water_mass", "disturbance")


class PolicyError(ValueError):
    """A policy raised, or returned something that is not a batch of actions.

    Attributes:
        problem: what went wrong (one line, without the policy's name).
        step: the control step of the rollout (0: its ``reset``).
        row: the batch row (episode of the rollout) it concerns, or ``None`` for all.
        episode: set by the caller that knows which episode the row is.
        run: set by the caller that knows which run of the protocol this was.
    """

    def __init__(self, problem: str, step: int, row: int | None = None) -> None:
        self.problem, self.step, self.row = problem, step, row
        self.episode: int | None = row
        self.run: str | None = None
        super().__init__(problem)

    def where(self) -> str:
        """``at episode 3, step 41`` (and the run, if not the base one)."""
        at = [f"episode {self.episode}"] if self.episode is not None else []
        at.append("its reset" if self.step == 0 else f"step {self.step}")
        run = f" ({self.run} run)" if self.run not in (None, "base") else ""
        return f"at {', '.join(at)}{run}"


#: The kinds of numpy dtype accepted as actions: integers and reals.
_ACTION_KINDS = "iuf"


def checked_actions(output: Any, n: int, step: int,
                    active: np.ndarray | None = None) -> np.ndarray:
    """The ``(n, 4)`` actions of a ``predict`` output ``(actions, state)``; the rows of
    episodes that have ended (not ``active``) are not looked at, and zero if not finite.

    Raises:
        PolicyError: not a pair, actions that are not a real ``(n, 4)`` array (a
            transposed or flattened batch is refused, not reshaped), or a non-finite one.
    """
    if not isinstance(output, tuple) or len(output) != 2:
        kind = (f"a {len(output)}-tuple" if isinstance(output, tuple)
                else type(output).__name__)
        raise PolicyError(f"returned {kind} from predict, not (actions, state)", step)
    try:
        actions = np.asarray(output[0])
    except (ValueError, TypeError) as exc:
        raise PolicyError(f"returned actions that are not an array ({exc})", step) from None
    if actions.dtype.kind not in _ACTION_KINDS:
        raise PolicyError(f"returned actions of dtype {actions.dtype}; expected real numbers",
                          step)
    if actions.shape != (n, 4):
        raise PolicyError(f"returned actions of shape {actions.shape} for a batch of {n} "
                          f"observations; expected ({n}, 4)", step)
    bad = ~np.isfinite(actions).all(axis=1)
    if bad.any():
        live = bad if active is None else bad & active
        if live.any():
            row = int(np.flatnonzero(live)[0])
            raise PolicyError(f"returned a non-finite action {actions[row].tolist()}", step,
                              row)
        actions = np.where(bad[:, None], 0, actions).astype(actions.dtype)
    return actions


def _reset(policy: Policy) -> None:
    """``policy.reset()`` if it has one (a new rollout)."""
    if hasattr(policy, "reset"):
        try:
            policy.reset()
        except SystemExit as exc:  # a user's exit() is no result; Ctrl-C still stops
            raise PolicyError(f"called exit({exc.code!r}) in reset", 0) from exc
        except Exception as exc:
            raise PolicyError(f"raised {type(exc).__name__} in reset: {exc}", 0) from exc


def _act(policy: Policy, obs: np.ndarray, start: np.ndarray, step: int, active: np.ndarray
         ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The policy's ``(n, 4)`` actions for a batch and its diagnostics (if it has any).

    Raises:
        PolicyError: the policy raised, or its output is not a batch of actions.
    """
    try:
        output = policy.predict(obs, episode_start=start, deterministic=True)
        diag = policy.diagnostics() if hasattr(policy, "diagnostics") else {}
    except SystemExit as exc:  # a user's exit() is no result; Ctrl-C still stops
        raise PolicyError(f"called exit({exc.code!r}) in predict", step) from exc
    except Exception as exc:
        raise PolicyError(f"raised {type(exc).__name__} in predict: {exc}", step) from exc
    return checked_actions(output, len(obs), step, active), diag


def _fly(policy: Policy, envs: list[gym.Env], obs: np.ndarray,
         on_episode_end: Callable[[], None] | None
         ) -> tuple[list[dict[str, list]], list[tuple[bool, bool]]]:
    """Step every env until each has ended, the policy called once per step on the whole
    batch; returns the per-step records and the (terminated, truncated) flags."""
    n = len(envs)
    rec: list[dict[str, list]] = [{k: [] for k in (*_STEP_KEYS, "actions", "estimate",
                                                   "command")} for _ in range(n)]
    active = np.ones(n, dtype=bool)
    flags = [(False, False)] * n
    start = np.ones(n, dtype=bool)
    step = 0
    while active.any():
        step += 1
        actions, diag = _act(policy, obs, start, step, active)
        start = np.zeros(n, dtype=bool)
        for i in np.flatnonzero(active):
            o, _, term, trunc, info = envs[i].step(actions[i])
            obs[i] = o
            r = rec[i]
            for k in _STEP_KEYS:
                r[k].append(info[k])
            r["actions"].append(actions[i])
            if "disturbance_estimate" in diag:
                r["estimate"].append(diag["disturbance_estimate"][i])
            if "attitude_command" in diag:
                r["command"].append(diag["attitude_command"][i])
            if term or trunc:
                active[i] = False
                flags[i] = (bool(term), bool(trunc))
                if on_episode_end is not None:
                    on_episode_end()
    return rec, flags


def run_episodes_vector(
    policy: Policy,
    seeds: Sequence[int],
    scenario: Any = "randomized",
    env_kwargs: dict[str, Any] | None = None,
    max_episode_steps: int = MAX_EPISODE_STEPS,
    on_episode_end: Callable[[], None] | None = None,
) -> list[Trajectory]:
    """Run one episode per seed on one native vector env, the policy batched.

    Args:
        policy: anything with SB3's ``predict``; ``reset()`` and ``diagnostics()``
            are used when present.
        seeds: reset seed of each episode.
        scenario: the env's scenario (a name or a config object).
        env_kwargs: the env's other keyword arguments, the same for every episode; a
            :class:`~hauq_env.scenarios.PerEnv` value gives each episode its own.
        max_episode_steps: the time limit (the registered MAX_EPISODE_STEPS by default).
        on_episode_end: called once per finished episode (progress bars).

    Returns:
        One :class:`~hauq_env.evaluation.metrics.Trajectory` per seed, in order.
    """
    from hauq_env.envs.vector import HAUQTakeoffVectorEnv

    n = len(seeds)
    env = HAUQTakeoffVectorEnv(n, scenario, max_episode_steps=max_episode_steps,
                               **(env_kwargs or {}))
    try:
        obs, info0 = env.reset(seed=[int(s) for s in seeds])
        _reset(policy)
        steps: list[dict[str, np.ndarray]] = []
        length = np.zeros(n, dtype=np.int64)
        flags: list[tuple[bool, bool]] = [(False, False)] * n
        active = np.ones(n, dtype=bool)
        start = np.ones(n, dtype=bool)
        while active.any():
            actions, diag = _act(policy, obs, start, len(steps) + 1, active)
            start = np.zeros(n, dtype=bool)
            obs, _, term, trunc, info = env.step(actions)
            row = {k: np.array(info[k]) for k in _STEP_KEYS}
            row["actions"] = actions.copy()
            for key, name in (("disturbance_estimate", "estimate"),
                              ("attitude_command", "command")):
                if key in diag:
                    row[name] = np.array(diag[key])
            steps.append(row)
            length[active] += 1
            ended = active & (term | trunc)
            for i in np.flatnonzero(ended):
                # truncated as Gymnasium's TimeLimit sets it (also on a crash at the limit)
                flags[i] = (bool(term[i]), bool(length[i] >= max_episode_steps))
                if on_episode_end is not None:
                    on_episode_end()
            active &= ~ended
    finally:
        env.close()
    stacked = {k: np.stack([s[k] for s in steps]) for k in steps[0]}
    meta = env.metadata
    params = info0["scenario_params"]
    out = []
    for i in range(n):
        r = {k: v[: length[i], i] for k, v in stacked.items()}
        record = {k: float(v[i]) for k, v in params.items() if not k.startswith("_")}
        out.append(_make_trajectory(r, np.asarray(info0["position"][i], dtype=float), record,
                                    flags[i], meta["control_dt"], meta["max_rotor_force"]))
    return out


def _trajectory(env: gym.Env, r: dict[str, list], info0: dict[str, Any],
                flags: tuple[bool, bool]) -> Trajectory:
    """The :class:`Trajectory` of one recorded episode of a single env."""
    rec = {k: np.asarray(v) for k, v in r.items() if v}
    return _make_trajectory(rec, np.asarray(info0["position"], dtype=float),
                            info0["scenario_params"], flags,
                            env.metadata["control_dt"], env.metadata["max_rotor_force"])


def _make_trajectory(r: dict[str, np.ndarray], start: np.ndarray, p: dict[str, float],
                     flags: tuple[bool, bool], dt: float, max_force: float) -> Trajectory:
    """A :class:`Trajectory` from per-step arrays (``estimate``/``command`` optional)."""
    return Trajectory(
        time=np.asarray(r["time"]),
        position=np.asarray(r["position"]),
        velocity=np.asarray(r["velocity"]),
        attitude=np.asarray(r["attitude"]),
        body_rates=np.asarray(r["body_rates"]),
        rotor_forces=np.asarray(r["rotor_forces"]),
        water_mass=np.asarray(r["water_mass"]),
        disturbance=np.asarray(r["disturbance"]),
        start=start,
        target=np.array([p["target_x"], p["target_y"], p["target_z"]]),
        terminated=flags[0],
        truncated=flags[1],
        dt=dt,
        max_rotor_force=max_force,
        disturbance_estimate=np.asarray(r["estimate"]) if "estimate" in r else None,
        attitude_command=np.asarray(r["command"]) if "command" in r else None,
        actions=np.asarray(r["actions"]),
        scenario_params=dict(p),
    )
