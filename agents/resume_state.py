"""What a checkpoint needs beyond the model file for a resume to continue exactly.

stable-baselines3's ``model.zip`` keeps the parameters, the optimisers and the learner's
counters and last observation, but not the random generators (``load`` reseeds them with the
run's seed), the environments' state or ``VecNormalize``'s running returns; a JAX (sbx)
learner also draws from a JAX key on the model (``model.key``), which ``load`` reseeds. A checkpoint
taken at the start of a rollout (the rollout buffer empty, the last update made) plus this
state is everything that shapes the rest of the run: a run resumed from it continues as the
uninterrupted run did, bit for bit.

With gSDE (``use_sde``), SB3 draws the exploration noise (torch: a matrix from torch's
generator; sbx: a new noise key from the policy's key) at the start of every rollout, just
*before* the callbacks' rollout start at which the checkpoint is taken, and ``load`` draws
once more. The checkpoint therefore keeps the noise of the rollout about to be collected
(torch: the matrices; sbx: the policy's two keys), :func:`restore` puts it back over
``load``'s draw and makes the resumed run's first draw a no-op, so that the same rollout is
collected with the same noise.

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
        "sde": _sde_noise(model),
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
    if getattr(model, "use_sde", False):
        noise = state.get("sde")
        if noise and _jax_key(model) is not None:  # sbx: the policy's keys
            import jax.numpy as jnp

            for k, v in noise.items():
                setattr(model.policy, k, jnp.asarray(v))
        elif noise:  # torch: the rollout's exploration matrices
            dist = model.actor.action_dist
            for k, v in noise.items():
                setattr(dist, k, v.clone())
        _skip_next_noise_draw(model.actor)


#: Where the gSDE noise of the coming rollout is: sbx's policy keys, torch's matrices.
_SBX_NOISE = ("key", "noise_key")
_TORCH_NOISE = ("exploration_mat", "exploration_matrices")


def _sde_noise(model: Any) -> dict[str, Any] | None:
    """The gSDE noise of the rollout being started (``None`` without gSDE)."""
    if not getattr(model, "use_sde", False):
        return None
    if _jax_key(model) is not None:
        return {k: np.asarray(getattr(model.policy, k)).copy() for k in _SBX_NOISE}
    dist = model.actor.action_dist
    return {k: getattr(dist, k).detach().clone() for k in _TORCH_NOISE}


def _skip_next_noise_draw(actor: Any) -> None:
    """Make ``actor.reset_noise`` do nothing once, then be itself again.

    The instance attribute is set and removed with ``object`` methods: the actor is a
    torch module or (sbx) a frozen flax module, and sbx pickles it with the policy, so the
    stand-in must be gone before the next save (it is: the first draw comes before any
    callback of the resumed run)."""
    own = actor.__dict__.get("reset_noise", _MISSING)

    def once(*args: Any, **kwargs: Any) -> None:
        if own is _MISSING:
            object.__delattr__(actor, "reset_noise")
        else:
            object.__setattr__(actor, "reset_noise", own)

    object.__setattr__(actor, "reset_noise", once)


_MISSING = object()


def _jax_key(model: Any) -> np.ndarray | None:
    """A JAX learner's key as a plain array (``None`` for a torch learner)."""
    key = getattr(model, "key", None)
    return None if key is None else np.asarray(key).copy()
