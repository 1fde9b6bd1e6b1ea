"""The two learning backends, PyTorch and JAX: everything that differs between them.

Each row of :data:`agents.algorithms.ALGORITHMS` holds its :class:`Backend`, and the code
that trains, checks, loads, resumes or records a model asks that object rather than testing
which backend it is: how many threads the learner computes on, which devices it takes, what
its random state is beyond the generators every run has, how an activation name becomes a
function, whether a ``model.zip`` is its own, how a loaded model is made whole again, how a
hyperparameter file reads on the other backend, and which library versions a manifest
records.

- :data:`TORCH`: stable-baselines3 and sb3-contrib (the ``train`` extra);
- :data:`JAX`: sbx, stable-baselines3's algorithms in JAX with the same API (the ``jax``
  extra).

This module is the only one under :mod:`agents` that imports ``jax``, ``flax`` or ``sbx``;
it imports them, and torch, only inside the methods that need them, so reading the table
imports neither.
"""

from __future__ import annotations

import importlib.metadata
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from agents.zoo_syntax import ACTIVATION_NAMES, JAX_ACTIVATIONS, LEGACY_ACTIVATIONS

__all__ = ["Backend", "TorchBackend", "JaxBackend", "TORCH", "JAX", "BACKENDS", "JAX_ENV"]

#: What the JAX backend is given before it starts, unless the environment sets it: the CPU
#: platform only (no probing for accelerators). Its threads are XLA's: the XLA thread flags
#: do not bound them (a wide CrossQ critic still keeps two cores busy), and the one bound
#: that works, CPU affinity, is the user's (``taskset``; benchmarks/jax_threads.py and
#: docs/performance.md have what it buys and costs).
JAX_ENV: dict[str, str] = {"JAX_PLATFORMS": "cpu"}


@dataclass(frozen=True)
class Backend:
    """What a learning backend is and does (a subclass per backend).

    Attributes:
        name: ``"torch"`` or ``"jax"`` (as resume states and messages name it).
        label: what it is, for messages.
        tag: what a learned policy's description adds to its algorithm's name (``""``: the
            default backend, nothing).
        extra: the install extra that brings it (:mod:`hauq_env.extras`).
        packages: what a run's manifest records the versions of: (name in the manifest,
            distribution) pairs.
        safe_loading: whether a model of it loads without unpickling (:mod:`agents.policy`).
        zoo_native: whether rl-baselines3-zoo's own algorithm table has its algorithms
            (else :mod:`agents.zoo` adds them).
    """

    name: str
    label: str
    tag: str
    extra: str
    packages: tuple[tuple[str, str], ...]
    safe_loading: bool
    zoo_native: bool

    def prepare(self) -> None:
        """Configure the process before the backend's library is first imported."""

    def set_threads(self, n: int) -> None:
        """Let the learner compute on ``n`` threads where the library allows a bound."""
        raise NotImplementedError

    def check_device(self, device: str) -> str | None:
        """Why ``device`` cannot run this backend's learner (``None``: it can)."""
        raise NotImplementedError

    def activation(self, name: Any) -> Any:
        """The activation function a policy of this backend takes for ``name`` (written as
        for torch: ``nn.ReLU``, ``ReLU``, ``relu``).

        Raises:
            ValueError: a name this backend has no activation for.
        """
        raise NotImplementedError

    def owns_zip(self, names: set[str], data: dict[str, Any]) -> bool:
        """Whether an SB3-format ``model.zip`` with the entries ``names`` and the JSON
        ``data`` entry was written by this backend (read without unpickling)."""
        raise NotImplementedError

    def after_load(self, model: Any) -> None:
        """Make a model just loaded with ``load`` whole again (a no-op by default)."""

    def build_policy(self, policy: Any) -> None:
        """Build the networks of a policy object just constructed (a no-op by default)."""

    def rng_state(self, model: Any) -> dict[str, Any]:
        """The backend's own random state of ``model`` (beyond Python's and NumPy's), as
        plain data to pickle."""
        raise NotImplementedError

    def restore_rng(self, model: Any, state: dict[str, Any]) -> None:
        """Put :meth:`rng_state`'s state back."""
        raise NotImplementedError

    def sde_noise(self, model: Any) -> dict[str, Any]:
        """The gSDE exploration noise of the rollout being started (``model.use_sde``)."""
        raise NotImplementedError

    def restore_sde_noise(self, model: Any, noise: dict[str, Any]) -> None:
        """Put :meth:`sde_noise`'s noise back."""
        raise NotImplementedError

    def versions(self) -> dict[str, str | None]:
        """Installed versions of :attr:`packages` (``None``: absent)."""
        out: dict[str, str | None] = {}
        for name, dist in self.packages:
            try:
                out[name] = importlib.metadata.version(dist)
            except importlib.metadata.PackageNotFoundError:
                out[name] = None
        return out


def _short_name(name: Any) -> str:
    """``ReLU`` for ``nn.ReLU``, ``torch.nn.ReLU``, ``relu`` or the class itself."""
    text = name.__name__ if isinstance(name, type) else str(name)
    for prefix in ("torch.nn.", "th.nn.", "nn."):
        text = text.removeprefix(prefix)
    return LEGACY_ACTIVATIONS.get(text, text)


@dataclass(frozen=True)
class TorchBackend(Backend):
    """PyTorch: stable-baselines3 and sb3-contrib."""

    def set_threads(self, n: int) -> None:
        import torch

        torch.set_num_threads(n)

    def check_device(self, device: str) -> str | None:
        import torch

        try:
            dev = torch.device(device)
        except (RuntimeError, TypeError) as exc:
            return f"is not a torch device ({exc})"
        if dev.type == "cuda" and not torch.cuda.is_available():
            return "CUDA is not available here; use cpu"
        if dev.type not in ("cpu", "cuda"):
            return "only cpu and cuda are supported"
        return None

    def activation(self, name: Any) -> Any:
        from torch import nn

        if isinstance(name, type) and issubclass(name, nn.Module):
            return name
        short = _short_name(name)
        if not isinstance(name, str) or short not in ACTIVATION_NAMES:
            raise ValueError(f"activation_fn={name!r} is unknown; valid: nn.<Name> for Name in "
                             f"{', '.join(ACTIVATION_NAMES)} (or {', '.join(LEGACY_ACTIVATIONS)})")
        return getattr(nn, short)

    def owns_zip(self, names: set[str], data: dict[str, Any]) -> bool:
        return "policy.pth" in names and not JAX.owns_zip(names, data)

    def rng_state(self, model: Any) -> dict[str, Any]:
        import torch

        return {"torch": torch.get_rng_state()}

    def restore_rng(self, model: Any, state: dict[str, Any]) -> None:
        import torch

        torch.set_rng_state(state["torch"])

    #: Where the coming rollout's gSDE noise is: the actor's exploration matrices.
    _NOISE = ("exploration_mat", "exploration_matrices")

    def sde_noise(self, model: Any) -> dict[str, Any]:
        dist = model.actor.action_dist
        return {k: getattr(dist, k).detach().clone() for k in self._NOISE}

    def restore_sde_noise(self, model: Any, noise: dict[str, Any]) -> None:
        dist = model.actor.action_dist
        for k, v in noise.items():
            setattr(dist, k, v.clone())


@dataclass(frozen=True)
class JaxBackend(Backend):
    """JAX: sbx."""

    #: Policy options that are the algorithm's own arguments on PyTorch (sb3-contrib's TQC).
    _TORCH_ALGORITHM_ARGS = ("top_quantiles_to_drop_per_net",)
    #: Policy options only sbx has (critics with layer normalisation or dropout).
    JAX_ONLY = ("layer_norm", "dropout_rate")
    #: Where the coming rollout's gSDE noise is: the policy's two keys.
    _NOISE = ("key", "noise_key")

    def prepare(self) -> None:
        for key, value in JAX_ENV.items():
            os.environ.setdefault(key, value)

    def set_threads(self, n: int) -> None:
        """XLA's threads take no bound from the process (see :data:`JAX_ENV`): nothing to
        set; CPU affinity (``taskset``) is the bound that works."""

    def check_device(self, device: str) -> str | None:
        if device not in ("cpu", "auto"):
            return (f"the JAX learner runs on the platform JAX_PLATFORMS names "
                    f"({os.environ.get('JAX_PLATFORMS', JAX_ENV['JAX_PLATFORMS'])}); "
                    "use cpu")
        return None

    def activation(self, name: Any) -> Any:
        import flax.linen

        if callable(name) and not isinstance(name, type):
            return name  # already a function
        short = _short_name(name)
        if short not in JAX_ACTIVATIONS:
            raise ValueError(f"activation_fn={name!r} has no JAX (flax) form; valid: nn.<Name> "
                             f"for Name in {', '.join(JAX_ACTIVATIONS)}")
        return getattr(flax.linen, JAX_ACTIVATIONS[short])

    def owns_zip(self, names: set[str], data: dict[str, Any]) -> bool:
        policy = data.get("policy")
        return isinstance(policy, dict) and str(policy.get(":type:", "")).startswith(
            "<class 'sbx.")

    def after_load(self, model: Any) -> None:
        """Make the loaded model's ``actor`` / ``qf`` / ``vf`` the policy's own again.

        sbx sets them to ``model.policy.actor`` etc. when it builds a model, but ``save``
        stores each attribute on its own, so after ``load`` they are copies: the learner's
        ``self.actor.reset_noise()`` (gSDE's noise draw at every rollout start) would then
        renew the noise key of a copy, and the loaded policy would explore with one fixed
        noise key for the rest of the run.
        """
        policy = getattr(model, "policy", None)
        if policy is None:
            return
        for name in ("actor", "qf", "vf"):
            if hasattr(model, name) and hasattr(policy, name):
                setattr(model, name, getattr(policy, name))

    def build_policy(self, policy: Any) -> None:
        import jax

        policy.build(jax.random.PRNGKey(0), lambda _: 1e-3, 1e-3)

    def rng_state(self, model: Any) -> dict[str, Any]:
        return {"jax_key": np.asarray(model.key).copy()}

    def restore_rng(self, model: Any, state: dict[str, Any]) -> None:
        import jax.numpy as jnp

        model.key = jnp.asarray(state["jax_key"])

    def sde_noise(self, model: Any) -> dict[str, Any]:
        return {k: np.asarray(getattr(model.policy, k)).copy() for k in self._NOISE}

    def restore_sde_noise(self, model: Any, noise: dict[str, Any]) -> None:
        import jax.numpy as jnp

        for k, v in noise.items():
            setattr(model.policy, k, jnp.asarray(v))

    def torch_twin_hyperparams(self, name: str, twin: str, hyper: dict[str, Any]
                               ) -> dict[str, Any]:
        """``hyper`` of the JAX learner ``name`` in the terms of its PyTorch twin ``twin``: TQC's
        quantiles to drop move from the policy options to the algorithm's arguments;
        CrossQ's batch-renormalisation momentum is the weight of the old running average in
        sbx (flax's rule, default 0.99) and the weight of the new batch in sb3-contrib
        (PyTorch's rule, default 0.01), so it becomes ``1 - momentum``; everything else
        reads the same in SB3 and sb3-contrib.

        Raises:
            ValueError: an option with no PyTorch form (critics with layer normalisation
                or dropout: sbx's only).
        """
        from agents.zoo_syntax import policy_kwargs_of

        out = dict(hyper)
        pk = policy_kwargs_of(out)
        for key in self.JAX_ONLY:
            if pk.get(key):
                raise ValueError(f"{name}'s {key}={pk[key]!r} has no {twin} (PyTorch) form")
            pk.pop(key, None)
        for key in self._TORCH_ALGORITHM_ARGS:
            if key in pk:
                out[key] = pk.pop(key)
        if "batch_norm_momentum" in pk:
            pk["batch_norm_momentum"] = round(1.0 - float(pk["batch_norm_momentum"]), 12)
        out["policy_kwargs"] = pk
        return out


TORCH = TorchBackend("torch", "PyTorch (stable-baselines3 / sb3-contrib)", "", "train",
                     (("torch", "torch"), ("stable_baselines3", "stable-baselines3"),
                      ("sb3_contrib", "sb3-contrib")), safe_loading=True,
                     zoo_native=True)
JAX = JaxBackend("jax", "JAX (sbx)", "JAX", "jax",
                 (("sbx", "sbx-rl"), ("jax", "jax"), ("jaxlib", "jaxlib"), ("flax", "flax"),
                  ("optax", "optax"), ("stable_baselines3", "stable-baselines3")),
                 safe_loading=False, zoo_native=False)
#: Backend name -> backend.
BACKENDS: dict[str, Backend] = {b.name: b for b in (TORCH, JAX)}
