"""What a checkpoint needs beyond the model file for a resume to continue exactly.

stable-baselines3's ``model.zip`` keeps the parameters, the optimisers and the learner's
counters and last observation, but not the random generators (``load`` reseeds them with the
run's seed), the environments' state or ``VecNormalize``'s running returns; a JAX (sbx)
learner also draws from a JAX key on the model (``model.key``), which ``load`` reseeds. A checkpoint
taken at the start of a rollout (the rollout buffer empty, the last update made) plus this
state is everything that shapes the rest of the run: a run resumed from it continues as the
uninterrupted run did, bit for bit.

The state is one pickle, ``resume_state.pkl``, in the checkpoint bundle (listed with its
SHA-256 in the bundle's manifest, as the model and the replay buffer are); like them it is
loaded only from the run's own folder.
"""

from __future__ import annotations

import pickle
import random
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from agents.bundle import RESUME_STATE
from agents.vec_env import SB3VecEnvAdapter

__all__ = ["RESUME_STATE", "capture", "restore"]

_FORMAT = 1
_MONITOR = ("episode_returns", "episode_lengths", "episode_count")
_NORMALIZE = ("returns", "old_obs", "old_reward")


def _layers(venv: VecEnv) -> tuple[VecNormalize | None, VecMonitor, SB3VecEnvAdapter]:
    """The training env's wrappers as :func:`agents.training.make_vec_env` stacks them."""
    norm = venv if isinstance(venv, VecNormalize) else None
    monitor = norm.venv if norm is not None else venv
    if not isinstance(monitor, VecMonitor) or not isinstance(monitor.venv, SB3VecEnvAdapter):
        raise TypeError(f"not a hauq training env: {type(venv).__name__}")
    return norm, monitor, monitor.venv


def capture(model: Any) -> bytes:
    """The state of ``model``'s generators and training env, as bytes to store."""
    norm, monitor, adapter = _layers(model.get_env())
    state = {
        "format": _FORMAT,
        "timesteps": int(model.num_timesteps),
        "torch": torch.get_rng_state(),
        "numpy": np.random.get_state(),  # noqa: NPY002 (SB3 draws from the legacy one)
        "random": random.getstate(),
        "action_space": model.action_space.np_random.bit_generator.state,
        "env": adapter.venv,
        "env_seed": adapter._seed,
        "monitor": {k: getattr(monitor, k) for k in _MONITOR},
        "normalize": None if norm is None else {k: getattr(norm, k) for k in _NORMALIZE},
        # sbx: the model's JAX key (the policy's own keys travel in model.zip)
        "jax_key": _jax_key(model),
    }
    return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)


def restore(model: Any, data: bytes) -> None:
    """Put the state :func:`capture` took back into ``model`` (loaded with
    ``force_reset=False``) and its training env.

    Raises:
        ValueError: the state cannot be read, is of another format or timestep, or does
            not fit the env.
    """
    try:
        state = pickle.loads(data)
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError) as exc:
        raise ValueError(f"resume state cannot be read ({type(exc).__name__}: {exc})") from None
    if not isinstance(state, dict) or state.get("format") != _FORMAT:
        raise ValueError("resume state of an unknown format")
    if state["timesteps"] != model.num_timesteps:
        raise ValueError(f"resume state of timestep {state['timesteps']}, the model is at "
                         f"{model.num_timesteps}")
    norm, monitor, adapter = _layers(model.get_env())
    if state["env"].num_envs != adapter.num_envs or (norm is None) != (state["normalize"]
                                                                      is None):
        raise ValueError("resume state of another env (number of envs or normalisation)")
    if (state.get("jax_key") is None) != (_jax_key(model) is None):
        raise ValueError("resume state of another backend (a JAX key where none is, or "
                         "the reverse)")
    adapter.venv, adapter._seed = state["env"], state["env_seed"]
    for k, v in state["monitor"].items():
        setattr(monitor, k, v)
    if norm is not None:
        for k, v in state["normalize"].items():
            setattr(norm, k, v)
    torch.set_rng_state(state["torch"])
    np.random.set_state(state["numpy"])  # noqa: NPY002
    random.setstate(state["random"])
    model.action_space.np_random.bit_generator.state = state["action_space"]
    if state.get("jax_key") is not None:
        import jax.numpy as jnp

        model.key = jnp.asarray(state["jax_key"])


def _jax_key(model: Any) -> np.ndarray | None:
    """A JAX learner's key as a plain array (``None`` for a torch learner)."""
    key = getattr(model, "key", None)
    return None if key is None else np.asarray(key).copy()
