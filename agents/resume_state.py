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

What differs between the backends (torch's generator or the model's JAX key, and where
gSDE keeps its noise) is the backend's to take and put back (:mod:`agents.backends`).

The state is one pickle, ``resume_state.pkl``, in the checkpoint bundle (listed with its
SHA-256 in the bundle's manifest, as the model and the replay buffer are); like them it is
loaded only from the run's own folder.
"""

from __future__ import annotations

import pickle
import random
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

from agents.backends import BACKENDS, Backend
from agents.bundle import RESUME_STATE
from agents.vec_env import SB3VecEnvAdapter

__all__ = ["RESUME_STATE", "capture", "restore"]

#: 2: the backend's own random state under ``backend_rng``, named by ``backend``
#: (format 1 kept torch's generator under ``torch`` and sbx's key under ``jax_key``).
_FORMAT = 2
_MONITOR = ("episode_returns", "episode_lengths", "episode_count")
_NORMALIZE = ("returns", "old_obs", "old_reward")


def _layers(venv: VecEnv) -> tuple[VecNormalize | None, VecMonitor, SB3VecEnvAdapter]:
    """The training env's wrappers as :func:`agents.training.make_vec_env` stacks them."""
    norm = venv if isinstance(venv, VecNormalize) else None
    monitor = norm.venv if norm is not None else venv
    if not isinstance(monitor, VecMonitor) or not isinstance(monitor.venv, SB3VecEnvAdapter):
        raise TypeError(f"not a hauq training env: {type(venv).__name__}")
    return norm, monitor, monitor.venv


def capture(model: Any, backend: Backend) -> bytes:
    """The state of ``model``'s generators (its ``backend``'s among them) and training
    env, as bytes to store."""
    norm, monitor, adapter = _layers(model.get_env())
    state = {
        "format": _FORMAT,
        "timesteps": int(model.num_timesteps),
        "backend": backend.name,
        "backend_rng": backend.rng_state(model),
        "numpy": np.random.get_state(),  # noqa: NPY002 (SB3 draws from the legacy one)
        "random": random.getstate(),
        "action_space": model.action_space.np_random.bit_generator.state,
        "env": adapter.venv,
        "env_seed": adapter._seed,
        "monitor": {k: getattr(monitor, k) for k in _MONITOR},
        "normalize": None if norm is None else {k: getattr(norm, k) for k in _NORMALIZE},
        "sde": backend.sde_noise(model) if getattr(model, "use_sde", False) else None,
    }
    return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)


def _upgraded(state: dict[str, Any]) -> dict[str, Any]:
    """A format-1 state in format 2's terms."""
    jax_key = state.get("jax_key")
    backend = "torch" if jax_key is None else "jax"
    rng = {"torch": state.get("torch")} if jax_key is None else {"jax_key": jax_key}
    return {**state, "format": _FORMAT, "backend": backend, "backend_rng": rng}


def restore(model: Any, data: bytes, backend: Backend) -> None:
    """Put the state :func:`capture` took back into ``model`` (loaded with
    ``force_reset=False``), its ``backend``'s generators and its training env.

    Raises:
        ValueError: the state cannot be read, is of another format, backend or timestep,
            or does not fit the env.
    """
    try:
        state = pickle.loads(data)
    except (pickle.UnpicklingError, EOFError, AttributeError, ImportError) as exc:
        raise ValueError(f"resume state cannot be read ({type(exc).__name__}: {exc})") from None
    if isinstance(state, dict) and state.get("format") == 1:
        state = _upgraded(state)
    if not isinstance(state, dict) or state.get("format") != _FORMAT:
        raise ValueError("resume state of an unknown format")
    if state["timesteps"] != model.num_timesteps:
        raise ValueError(f"resume state of timestep {state['timesteps']}, the model is at "
                         f"{model.num_timesteps}")
    norm, monitor, adapter = _layers(model.get_env())
    if state["env"].num_envs != adapter.num_envs or (norm is None) != (state["normalize"]
                                                                      is None):
        raise ValueError("resume state of another env (number of envs or normalisation)")
    if state.get("backend") != backend.name:
        found = BACKENDS.get(state.get("backend"))
        raise ValueError(f"resume state of another backend "
                         f"({found.label if found else state.get('backend')!r}, not "
                         f"{backend.label})")
    adapter.venv, adapter._seed = state["env"], state["env_seed"]
    for k, v in state["monitor"].items():
        setattr(monitor, k, v)
    if norm is not None:
        for k, v in state["normalize"].items():
            setattr(norm, k, v)
    backend.restore_rng(model, state["backend_rng"])
    np.random.set_state(state["numpy"])  # noqa: NPY002
    random.setstate(state["random"])
    model.action_space.np_random.bit_generator.state = state["action_space"]
    if getattr(model, "use_sde", False):
        if state.get("sde"):
            backend.restore_sde_noise(model, state["sde"])
        _skip_next_noise_draw(model.actor)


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
